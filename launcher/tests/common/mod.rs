//! Helpers for tests that start real Holdfast processes.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

pub fn holdfast() -> &'static str {
    env!("CARGO_BIN_EXE_holdfast")
}

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

/// A prefix no other test (or run) uses, so tests can run in parallel.
pub fn unique_prefix(tag: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "hft_{tag}_{}_{}_",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    )
}

/// Files under the iceoryx2 locations whose names carry `prefix`.
pub fn leftover_files(prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![
        PathBuf::from("/dev/shm"),
        std::env::temp_dir().join("iceoryx2"),
    ];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            if e.file_name().to_string_lossy().contains(prefix) {
                found.push(p);
            }
        }
    }
    found
}

/// Writes a set file (plant + controller, SCHED_OTHER, unpinned) into a temp dir and returns
/// its path.
pub fn write_sim_set(dir: &Path, plant_rate_hz: f64, controller_rate_hz: f64) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let vessel = repo("config/vessels/shuttle_tanker.toml");
    let text = format!(
        r#"name = "test-sim"
vessel = "{}"
plant_config = "{}"
[[process]]
name = "plant-sim"
program = "plant-sim"
rate_hz = {plant_rate_hz}
lock_memory = false
[[process]]
name = "controller"
program = "controller"
rate_hz = {controller_rate_hz}
lock_memory = false
args = ["--step-s", "{step}"]
"#,
        vessel.display(),
        repo("config/plant/shuttle_tanker.toml").display(),
        step = 1.0 / controller_rate_hz,
    );
    let file = dir.join("set.toml");
    std::fs::write(&file, text).unwrap();
    file
}

/// One `holdfast proc <program>` at 50 Hz with the bundled vessel, on `prefix`; `extra`
/// follows (e.g. `--plant-config …`).
pub fn proc_command(program: &str, prefix: &str, extra: &[&str]) -> Command {
    let mut cmd = Command::new(holdfast());
    cmd.args([
        "proc",
        program,
        "--name",
        program,
        "--rate-hz",
        "50",
        "--vessel",
    ])
    .arg(repo("config/vessels/shuttle_tanker.toml"))
    .args(extra)
    .env(shared_types::ipc::PREFIX_ENV, prefix);
    cmd
}

/// The bundled plant file, as an argument.
pub fn bundled_plant() -> String {
    repo("config/plant/shuttle_tanker.toml")
        .display()
        .to_string()
}

pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(unique_prefix(tag));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A child whose stdout and stderr lines are collected by background threads.
pub struct Watched {
    pub child: Child,
    lines: mpsc::Receiver<String>,
    pub seen: Vec<String>,
}

impl Watched {
    pub fn spawn(mut cmd: Command) -> Self {
        cmd.stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .stdin(Stdio::null());
        let mut child = cmd.spawn().expect("spawn");
        let (tx, rx) = mpsc::channel();
        for stream in [
            Box::new(child.stdout.take().unwrap()) as Box<dyn std::io::Read + Send>,
            Box::new(child.stderr.take().unwrap()),
        ] {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines().map_while(Result::ok) {
                    let _ = tx.send(line);
                }
            });
        }
        Self {
            child,
            lines: rx,
            seen: Vec::new(),
        }
    }

    /// Waits for a line containing `needle`; returns it.
    pub fn wait_for_line(&mut self, needle: &str, timeout: Duration) -> Option<String> {
        if let Some(l) = self.seen.iter().find(|l| l.contains(needle)) {
            return Some(l.clone());
        }
        let end = Instant::now() + timeout;
        while let Some(left) = end.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    let hit = l.contains(needle);
                    self.seen.push(l.clone());
                    if hit {
                        return Some(l);
                    }
                }
                Err(_) => return None,
            }
        }
        None
    }

    /// Waits for exit (killing after `timeout`), then drains the remaining output.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<std::process::ExitStatus> {
        let end = Instant::now() + timeout;
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break Some(s);
            }
            if Instant::now() > end {
                let _ = self.child.kill();
                let _ = self.child.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        while let Ok(l) = self.lines.recv_timeout(Duration::from_millis(200)) {
            self.seen.push(l);
        }
        status
    }

    pub fn output(&self) -> String {
        self.seen.join("\n")
    }
}

impl Drop for Watched {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `holdfast sim --set <set>` with `prefix` and waits until its controller started.
pub fn launch_sim_set(set: &Path, prefix: &str) -> Watched {
    let mut cmd = Command::new(holdfast());
    cmd.args(["sim", "--set"])
        .arg(set)
        .arg("--ipc-prefix")
        .arg(prefix);
    let mut launcher = Watched::spawn(cmd);
    if launcher
        .wait_for_line("started controller", Duration::from_secs(10))
        .is_none()
    {
        panic!("the set did not start\n{}", launcher.output());
    }
    launcher
}

/// Starts `holdfast sim` on a test set (plant 20 Hz, controller 10 Hz) with a recorder,
/// recording into `dir/rec`, in its own process group (so a test can press Ctrl-C on it);
/// waits until the recorder started. Returns the launcher and the recording folder.
#[allow(dead_code)]
pub fn launch_recorded_sim_set(dir: &Path, prefix: &str) -> (Watched, PathBuf) {
    use std::os::unix::process::CommandExt;
    let set = write_sim_set(dir, 20.0, 10.0);
    let mut text = std::fs::read_to_string(&set).unwrap();
    text += "[[process]]\nname = \"recorder\"\nprogram = \"recorder\"\nrate_hz = 10.0\nlock_memory = false\n";
    std::fs::write(&set, text).unwrap();
    let record = dir.join("rec");
    let mut cmd = Command::new(holdfast());
    cmd.arg("sim")
        .arg("--set")
        .arg(&set)
        .arg("--ipc-prefix")
        .arg(prefix)
        .arg("--record")
        .arg(&record)
        .process_group(0);
    let mut w = Watched::spawn(cmd);
    w.wait_for_line("started recorder", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", w.output()));
    (w, record)
}

/// The MCAP recording in `folder`.
#[allow(dead_code)]
pub fn recording_in(folder: &Path) -> PathBuf {
    std::fs::read_dir(folder)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .expect("a recording")
}

/// Parses "(pid N)" out of a launcher line.
pub fn pid_in(line: &str) -> i32 {
    let start = line.find("(pid ").expect("pid in line") + 5;
    line[start..].split(')').next().unwrap().parse().unwrap()
}

pub fn process_alive(pid: i32) -> bool {
    // A zombie is not alive for our purposes: look at /proc state.
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(s) => !s
            .rsplit(')')
            .next()
            .unwrap_or("")
            .trim_start()
            .starts_with('Z'),
        Err(_) => false,
    }
}

/// Runs `holdfast ARGS` in the repository and returns its stdout; fails the test with both
/// outputs when it does not succeed.
pub fn holdfast_ok(args: &[&str]) -> String {
    let out = Command::new(holdfast())
        .current_dir(repo(""))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "holdfast {args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `holdfast ARGS` in the repository; whether it succeeded, and stdout then stderr.
pub fn holdfast_outcome<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (bool, String) {
    let out = Command::new(holdfast())
        .current_dir(repo(""))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    )
}

/// Waits until the set on `prefix` publishes states and controller telemetry: its loops run,
/// their stop handlers installed.
#[allow(dead_code)]
pub fn wait_until_running(prefix: &str, set: &Watched) {
    wait_for_cycles(prefix, set, 1);
}

/// Waits until the set on `prefix` has published `n` states with controller telemetry (its
/// loops ran that many cycles).
#[allow(dead_code)]
pub fn wait_for_cycles(prefix: &str, set: &Watched, n: usize) {
    let config = shared_types::ipc::config_for_prefix(prefix).unwrap();
    let node = shared_types::ipc::create_node(&shared_types::ipc::tool_node_name("test"), &config)
        .unwrap();
    let mut states = shared_types::ipc::VESSEL_STATE.subscriber(&node).unwrap();
    let mut telemetry = shared_types::ipc::CONTROLLER_TELEMETRY
        .subscriber(&node)
        .unwrap();
    let (mut states_seen, mut telemetry_seen) = (0, false);
    let end = Instant::now() + Duration::from_secs(30);
    while !(states_seen >= n && telemetry_seen) {
        assert!(
            Instant::now() < end,
            "the set did not run\n{}",
            set.output()
        );
        states.drain(|_| states_seen += 1).unwrap();
        telemetry.drain(|_| telemetry_seen = true).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Starts `holdfast console` on `prefix` on a free port; waits until it serves. Returns it and
/// its port.
#[allow(dead_code)]
pub fn start_console(prefix: &str) -> (Watched, u16) {
    let mut console = Watched::spawn({
        let mut c = Command::new(holdfast());
        c.args(["console", "--port", "0", "--ipc-prefix", prefix]);
        c
    });
    let line = console
        .wait_for_line("Foxglove WebSocket server on", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("the console did not start\n{}", console.output()));
    let port = line
        .split("ws://127.0.0.1:")
        .nth(1)
        .and_then(|a| a.split('/').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no port in {line}"));
    (console, port)
}
