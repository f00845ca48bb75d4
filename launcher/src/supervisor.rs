//! Starting, watching and stopping a process set.
//!
//! Each process of the set runs as a child `holdfast proc <program> …` with its loop options
//! from the set file and the run's iceoryx2 prefix in its environment. The children die with
//! the launcher (PR_SET_PDEATHSIG), so no process of a set outlives it. When a child exits
//! before a stop was asked for, the launcher names it and how it ended, stops the rest and
//! exits non-zero. On SIGINT/SIGTERM it stops every child within one second (SIGTERM, then
//! SIGKILL for any straggler) and removes the iceoryx2 files of dead nodes of the run.

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use fixed_rate::{signals, LoopArgs};
use shared_types::config::{ConfigError, ProcessSetConfig, Program, Trigger};
use shared_types::ipc;

/// How long children get to stop after SIGTERM before they are killed.
pub const STOP_GRACE: Duration = Duration::from_millis(800);
const POLL: Duration = Duration::from_millis(10);

struct Running {
    name: String,
    child: Child,
    status: Option<ExitStatus>,
    /// An external stage: its exit is reported, the set goes on (the controller falls back).
    external: bool,
}

/// How a set run ended.
#[derive(Debug, PartialEq)]
pub enum Outcome {
    /// Stopped on request; every child exited cleanly.
    Stopped,
    /// A child exited on its own (named), or a child did not stop cleanly.
    Failed(String),
}

pub fn describe_status(status: &ExitStatus) -> String {
    if let Some(code) = status.code() {
        format!("exit code {code}")
    } else if let Some(sig) = status.signal() {
        format!("killed by signal {sig} ({})", signal_name(sig))
    } else {
        format!("{status}")
    }
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGHUP => "SIGHUP",
        _ => "signal",
    }
}

/// Checks what the schema cannot: that pinned cores exist on this machine.
/// Everything a set's children will read, read now: a missing or bad file, or a controller rate
/// that does not match its step, is refused before any child starts, naming the file and key.
pub fn check_before_start(set: &ProcessSetConfig) -> anyhow::Result<()> {
    let exists = |key: &str, path: &Option<PathBuf>| -> Result<(), ConfigError> {
        match path {
            Some(p) if !p.is_file() => Err(ConfigError::new(
                &set.source,
                key,
                format!("no such file: {}", p.display()),
            )),
            _ => Ok(()),
        }
    };
    exists("vessel", &Some(set.vessel.clone()))?;
    exists("controller_params", &set.controller_params)?;
    exists("plant_config", &set.plant_config)?;
    exists("environment", &set.environment)?;
    exists("gateway_config", &set.gateway_config)?;
    let vessel = shared_types::config::VesselConfig::load(&set.vessel)?;
    if let Some(p) = &set.environment {
        plant_sim::environment::EnvironmentConfig::load(p)?;
    }
    let gateway = match &set.gateway_config {
        Some(g) => Some(hw_gateway::config::GatewayConfig::load(g)?),
        None => None,
    };
    let lambda = gateway.as_ref().map(|g| g.scale.lambda);
    if let Some(plant) = &set.plant_config {
        let model = controller::process::observer_model(&vessel, plant)?;
        if let Some(params) = &set.controller_params {
            let g = controller::allocation::ThrusterGeometry::from_vessel(&vessel)?;
            let mut p = controller::params::ControllerParams::defaults(&g);
            controller::params::ParamTable::new(&g, model.inertia).load_file(&mut p, params)?;
        }
    }
    // The controller steps h of vessel time per cycle: its wall rate is 1/h in the sim and
    // √λ/h in the basin (vessel time runs √λ faster than the model's).
    let has_plant = set.processes.iter().any(|p| p.program == Program::PlantSim);
    for (i, p) in set.processes.iter().enumerate() {
        if p.program != Program::Controller {
            continue;
        }
        let h = p.controller_step_s();
        let (want, why) = match (has_plant, lambda) {
            (true, _) => (1.0 / h, "1/h in the sim".to_string()),
            (false, Some(l)) => (l.sqrt() / h, format!("√λ/h in the basin (λ = {l})")),
            (false, None) => continue,
        };
        // A state-triggered basin controller keeps h exact only if h is a whole number of QTM
        // frames (the gateway publishes one state per frame, at QTM's timestamps × √λ).
        if let (Trigger::State, false, Some(g)) = (p.trigger, has_plant, &gateway) {
            let frames = h * g.qtm.rate_hz as f64 / g.scale.lambda.sqrt();
            if (frames - frames.round()).abs() > 1e-6 || frames.round() < 1.0 {
                return Err(ConfigError::new(
                    &set.source,
                    format!("process[{i}].args"),
                    format!(
                        "trigger = \"state\" needs the step h to be a whole number of QTM frames: h = {h} s of vessel time is {frames:.4} frames at {} Hz and λ = {} (one frame is --step-s {})",
                        g.qtm.rate_hz,
                        g.scale.lambda,
                        g.scale.lambda.sqrt() / g.qtm.rate_hz as f64
                    ),
                )
                .into());
            }
        }
        if (p.rate_hz - want).abs() > 0.01 * want {
            return Err(ConfigError::new(
                &set.source,
                format!("process[{i}].rate_hz"),
                format!(
                    "{} Hz does not match the controller's step h = {h} s of vessel time: it must be {want:.4} Hz ({why})",
                    p.rate_hz
                ),
            )
            .into());
        }
    }
    let mut cores = std::collections::BTreeMap::new();
    for p in &set.processes {
        if let Some(c) = p.core {
            if let Some(other) = cores.insert(c, &p.name) {
                eprintln!(
                    "[holdfast] warning: {} and {other} are both pinned to core {c}: they will delay each other",
                    p.name
                );
            }
        }
    }
    Ok(())
}

pub fn check_for_this_machine(set: &ProcessSetConfig) -> Result<(), ConfigError> {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    for (i, p) in set.processes.iter().enumerate() {
        if let Some(core) = p.core {
            if core >= cores {
                return Err(ConfigError::new(
                    &set.source,
                    format!("process[{i}].core"),
                    format!(
                        "core {core} does not exist on this machine ({cores} cores: 0..={})",
                        cores - 1
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// How a set is run, beyond its file.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// iceoryx2 file prefix of the run.
    pub prefix: String,
    /// Extra arguments for hw-gateway processes (the dry run points them at emulators).
    pub extra_gateway_args: Vec<String>,
    /// Folder for the recorder process's files; without it the set's recorder is not started.
    pub record: Option<PathBuf>,
    /// The gateway talks to emulators whose body ignores thrust (said in the summary).
    pub dry_run: bool,
}

fn spawn(
    exe: &PathBuf,
    set: &ProcessSetConfig,
    index: usize,
    run: &RunOptions,
) -> anyhow::Result<Child> {
    let p = &set.processes[index];
    if p.program == Program::External {
        return spawn_external(set, index, run);
    }
    let mut cmd = Command::new(exe);
    cmd.arg("proc")
        .arg(p.program.as_str())
        .args(LoopArgs::from_process(p).to_args());
    if p.program != Program::Recorder {
        // The recorder reads the set file itself (for its metadata).
        cmd.arg("--vessel").arg(&set.vessel);
    }
    if let (Program::Controller, Some(params)) = (p.program, &set.controller_params) {
        cmd.arg("--params").arg(params);
    }
    if let (Program::Controller, Some(plant)) = (p.program, &set.plant_config) {
        cmd.arg("--plant-config").arg(plant);
    }
    if p.program == Program::HwGateway {
        if let Some(g) = &set.gateway_config {
            cmd.arg("--gateway-config").arg(g);
        }
        cmd.args(&run.extra_gateway_args);
    }
    if let (Program::Recorder, Some(dir)) = (p.program, &run.record) {
        cmd.arg("--record")
            .arg(dir)
            .arg("--set-file")
            .arg(&set.source);
    }
    if p.program == Program::PlantSim {
        if let Some(plant) = &set.plant_config {
            cmd.arg("--plant-config").arg(plant);
        }
        if let Some(env) = &set.environment {
            cmd.arg("--environment").arg(env);
        }
    }
    cmd.args(&p.args)
        .env(ipc::PREFIX_ENV, &run.prefix)
        .stdin(Stdio::null());
    dies_with_launcher(&mut cmd);
    let ready = ReadyPipe::new().context("making the readiness pipe")?;
    ready.pass_to(&mut cmd);
    let mut child = cmd
        .spawn()
        .with_context(|| format!("starting {} ({})", p.name, exe.display()))?;
    if let Err(e) = ready.wait(&p.name, &mut child) {
        let _ = child.kill();
        let _ = child.wait();
        return Err(e);
    }
    Ok(child)
}

/// How long a process may take from its start to its first loop: the first start of a fresh
/// build on a loaded machine takes seconds.
const READY_TIMEOUT: Duration = Duration::from_secs(60);

/// A pipe whose write end a child inherits (its number in [`signals::READY_FD_ENV`]): the
/// child writes one byte once its first loop started, with its stop handlers installed and its
/// ports open (`fixed_rate::signals::announce_ready`). Until then the launcher does not report
/// it started, and does not start the next process.
struct ReadyPipe {
    read: std::os::fd::OwnedFd,
    write: std::os::fd::OwnedFd,
}

impl ReadyPipe {
    fn new() -> std::io::Result<Self> {
        use std::os::fd::FromRawFd;
        let mut fds = [0 as libc::c_int; 2];
        // SAFETY: pipe2 writes two descriptors into the array, which this struct then owns.
        if unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) } != 0 {
            return Err(std::io::Error::last_os_error());
        }
        // SAFETY: both descriptors were just opened and are owned by nothing else.
        Ok(unsafe {
            Self {
                read: std::os::fd::OwnedFd::from_raw_fd(fds[0]),
                write: std::os::fd::OwnedFd::from_raw_fd(fds[1]),
            }
        })
    }

    /// The child keeps the write end across exec and is told its number.
    fn pass_to(&self, cmd: &mut Command) {
        use std::os::fd::AsRawFd;
        let fd = self.write.as_raw_fd();
        cmd.env(signals::READY_FD_ENV, fd.to_string());
        // SAFETY: fcntl is async-signal-safe; it only clears close-on-exec on that descriptor.
        unsafe {
            cmd.pre_exec(move || {
                if libc::fcntl(fd, libc::F_SETFD, 0) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }

    /// Waits for the ready byte of `child` (called `name`); an error names why it did not come.
    fn wait(self, name: &str, child: &mut Child) -> anyhow::Result<()> {
        use std::os::fd::AsRawFd;
        // Only the child holds the write end now: its exit ends the pipe.
        drop(self.write);
        let fd = self.read.as_raw_fd();
        let end = Instant::now() + READY_TIMEOUT;
        loop {
            if signals::stop_requested() {
                bail!("stopped while {name} was starting");
            }
            let mut pfd = libc::pollfd {
                fd,
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd.
            let rc = unsafe { libc::poll(&mut pfd, 1, 100) };
            if rc > 0 {
                let mut byte = 0u8;
                // SAFETY: reading one byte into a valid buffer.
                let n = unsafe { libc::read(fd, (&mut byte as *mut u8).cast(), 1) };
                if n == 1 {
                    return Ok(());
                }
                let status = child
                    .wait()
                    .map(|s| describe_status(&s))
                    .unwrap_or_else(|e| e.to_string());
                bail!("{name} exited before it was ready: {status}");
            }
            if Instant::now() >= end {
                bail!(
                    "{name} (pid {}) was not ready within {} s",
                    child.id(),
                    READY_TIMEOUT.as_secs()
                );
            }
        }
    }
}

/// The child gets SIGTERM when the launcher dies, however it dies.
fn dies_with_launcher(cmd: &mut Command) {
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

/// Starts an external stage's own program in the set file's folder, on the set's prefix.
fn spawn_external(set: &ProcessSetConfig, index: usize, run: &RunOptions) -> anyhow::Result<Child> {
    let p = &set.processes[index];
    let folder = match set.source.parent() {
        Some(f) if !f.as_os_str().is_empty() => f,
        _ => std::path::Path::new("."),
    };
    let mut cmd = Command::new(&p.command[0]);
    cmd.args(&p.command[1..])
        .current_dir(folder)
        .env(ipc::PREFIX_ENV, &run.prefix)
        .stdin(Stdio::null());
    dies_with_launcher(&mut cmd);
    cmd.spawn().with_context(|| {
        format!(
            "starting external stage {} (`{}` in {})",
            p.name,
            p.command.join(" "),
            folder.display()
        )
    })
}

/// Runs `set` until a stop is requested or a child exits. The caller has installed the stop
/// handlers (so that a Ctrl-C during start-up is not lost).
pub fn run_set(set: &ProcessSetConfig, run: &RunOptions) -> anyhow::Result<Outcome> {
    let prefix = run.prefix.as_str();
    check_for_this_machine(set)?;
    check_before_start(set)?;
    let exe = std::env::current_exe().context("locating the holdfast executable")?;
    let ipc_config = ipc::config_for_prefix(prefix)?;
    // A previous run that was killed may have left files behind.
    let census = ipc::remove_dead_nodes(&ipc_config)?;
    if !census.set_nodes.is_empty() {
        bail!(
            "a process set is already running on iceoryx2 prefix `{prefix}` (live node(s): {}): \
             stop it first (Ctrl-C where it runs), or start this one on another prefix \
             (--ipc-prefix or {})",
            census.set_nodes.join(", "),
            ipc::PREFIX_ENV
        );
    }
    if census.cleaned > 0 {
        println!(
            "[holdfast] removed the resources of {} dead node(s) of an earlier run",
            census.cleaned
        );
    }
    if !census.tools.is_empty() {
        // Consoles and CLIs attach to whichever set runs on the prefix: they stay attached.
        println!(
            "[holdfast] attached tools on prefix `{prefix}` (not a set, left running): {}",
            census.tools.join(", ")
        );
    }
    println!(
        "[holdfast] starting set `{}` from {} (iceoryx2 prefix {prefix})",
        set.name,
        set.source.display()
    );
    let mut running: Vec<Running> = Vec::new();
    for i in 0..set.processes.len() {
        if set.processes[i].program == Program::Recorder && run.record.is_none() {
            println!(
                "[holdfast] {} not started: nothing is recorded without --record DIR",
                set.processes[i].name
            );
            continue;
        }
        match spawn(&exe, set, i, run) {
            Ok(child) => {
                println!(
                    "[holdfast] started {} (pid {})",
                    set.processes[i].name,
                    child.id()
                );
                running.push(Running {
                    name: set.processes[i].name.clone(),
                    child,
                    status: None,
                    external: set.processes[i].program == Program::External,
                });
            }
            Err(e) => {
                stop_all(&mut running);
                ipc::remove_run_leftovers(&ipc_config)?;
                return Err(e);
            }
        }
    }

    // Alarms as they latch and clear, one line each (the controller's loop does no I/O).
    let watch_node = ipc::create_node(
        &format!("holdfast-launcher-{}", std::process::id()),
        &ipc_config,
    )?;
    let mut telemetry = ipc::CONTROLLER_TELEMETRY.subscriber(&watch_node)?;
    let mut states = ipc::VESSEL_STATE.subscriber(&watch_node)?;
    let mut commands = ipc::THRUST_COMMAND.subscriber(&watch_node)?;
    let mut station = crate::station_keeping::StationKeeping::default();
    let attach = if prefix == ipc::DEFAULT_PREFIX {
        String::new()
    } else {
        format!(" --ipc-prefix {prefix}")
    };
    let console_vessel = if set.vessel.ends_with("config/vessels/shuttle_tanker.toml") {
        String::new()
    } else {
        format!(" --vessel {}", set.vessel.display())
    };
    println!(
        "[holdfast] running; Ctrl-C stops it. In another terminal: `holdfast status{attach} --watch` (position, thrust, alarms), \
         `holdfast setpoint{attach} X Y PSI`, `holdfast param{attach} list|set`, `holdfast alarms{attach} list`, `holdfast console{attach}{console_vessel}` (Foxglove or Lichtblick: ws://localhost:8765), `holdfast bench live{attach}`"
    );
    let mut alarms = 0u32;
    let mut outcome = None;
    while outcome.is_none() {
        if signals::stop_requested() {
            break;
        }
        let mut newest = None;
        let _ = telemetry.drain(|t| {
            station.telemetry(t);
            newest = Some(*t);
        });
        let _ = states.drain(|s| station.state(s));
        let _ = commands.drain(|c| station.command(c));
        if let Some(t) = newest {
            if t.alarms != alarms {
                let (latched, cleared) = (t.alarms & !alarms, alarms & !t.alarms);
                if latched != 0 {
                    println!(
                        "[holdfast] ALARM latched at vessel time {:.1} s: {}",
                        t.header.vessel_time_s,
                        controller::dp::alarm::describe(latched)
                    );
                }
                if cleared != 0 {
                    println!(
                        "[holdfast] alarm cleared at vessel time {:.1} s: {}",
                        t.header.vessel_time_s,
                        controller::dp::alarm::describe(cleared)
                    );
                }
                alarms = t.alarms;
            }
        }
        for r in running.iter_mut() {
            if r.status.is_some() {
                continue;
            }
            if let Some(status) = r.child.try_wait()? {
                r.status = Some(status);
                if r.external {
                    // The controller supervises the stage itself: it has fallen back to its
                    // built-in stage (alarm "external stage failed"); the set keeps station.
                    eprintln!(
                        "[holdfast] external stage {} (pid {}) exited: {}; the controller's built-in stage serves",
                        r.name,
                        r.child.id(),
                        describe_status(&status)
                    );
                    continue;
                }
                let msg = format!(
                    "{} (pid {}) exited unexpectedly: {}",
                    r.name,
                    r.child.id(),
                    describe_status(&status)
                );
                eprintln!("[holdfast] {msg}; stopping the set");
                outcome = Some(Outcome::Failed(msg));
                break;
            }
        }
        std::thread::sleep(POLL);
    }
    let clean = stop_all(&mut running);
    drop((telemetry, states, commands, watch_node));
    let cleaned = ipc::remove_run_leftovers(&ipc_config)?;
    if cleaned > 0 {
        println!("[holdfast] removed the resources of {cleaned} dead node(s)");
    }
    for r in &running {
        if let Some(s) = &r.status {
            println!("[holdfast] {}: {}", r.name, describe_status(s));
        }
    }
    println!(
        "[holdfast] {}{}",
        station.summary(),
        if run.dry_run {
            " (dry run: the emulated body is the plant moved by the emulated drives; compare with its simulated twin: `holdfast twin RECORDING`)"
        } else {
            ""
        }
    );
    Ok(match outcome {
        Some(o) => o,
        None if clean => Outcome::Stopped,
        None => Outcome::Failed("a process did not stop cleanly".into()),
    })
}

/// SIGTERM to every live child, SIGKILL after [`STOP_GRACE`]. Returns true when every child that
/// was still running exited with code 0.
fn stop_all(running: &mut [Running]) -> bool {
    for r in running.iter_mut().filter(|r| r.status.is_none()) {
        // SAFETY: plain kill(2) on our own child's pid.
        unsafe { libc::kill(r.child.id() as i32, libc::SIGTERM) };
    }
    let deadline = Instant::now() + STOP_GRACE;
    let mut clean = true;
    loop {
        let mut alive = 0;
        for r in running.iter_mut().filter(|r| r.status.is_none()) {
            match r.child.try_wait() {
                Ok(Some(s)) => {
                    // Any program may serve an external stage: ended by our SIGTERM is a
                    // clean stop for it (Holdfast's own processes exit 0 on it).
                    use std::os::unix::process::ExitStatusExt;
                    clean &= s.success() || (r.external && s.signal() == Some(libc::SIGTERM));
                    r.status = Some(s);
                }
                Ok(None) => alive += 1,
                Err(_) => alive += 1,
            }
        }
        if alive == 0 {
            return clean;
        }
        if Instant::now() >= deadline {
            for r in running.iter_mut().filter(|r| r.status.is_none()) {
                eprintln!(
                    "[holdfast] {} did not stop within {STOP_GRACE:?}: killing it",
                    r.name
                );
                let _ = r.child.kill();
                r.status = r.child.wait().ok();
            }
            return false;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The set file for `name` (`config/sets/<name>.toml`), found as [`bundled_file`] finds it.
pub fn default_set_file(name: &str) -> PathBuf {
    bundled_file(&format!("config/sets/{name}.toml"))
}

/// A bundled file (`rel` under the project root): relative to the working directory if there,
/// else in the source tree this binary was built from — said on stderr, since that checkout's
/// files may not be the ones the user is looking at.
pub fn bundled_file(rel: &str) -> PathBuf {
    let local = PathBuf::from(rel);
    if local.exists() {
        return local;
    }
    let built = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel);
    let built = built.canonicalize().unwrap_or(built);
    eprintln!(
        "note: no {rel} under the working directory; using the build checkout's {}",
        built.display()
    );
    built
}

/// Loads and runs a set; the process exit code follows the outcome.
pub fn launch(set_file: &std::path::Path, run: &RunOptions) -> anyhow::Result<Outcome> {
    signals::install_stop_handlers();
    let set = ProcessSetConfig::load(set_file)?;
    if set.processes.is_empty() {
        bail!("{}: no processes", set_file.display());
    }
    run_set(&set, run)
}
