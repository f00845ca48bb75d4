//! The Python route: the PD example of `python/examples` (a separate process on the official
//! iceoryx2 bindings) as the sim set's motion controller, started by the set file; SIGKILLed,
//! the built-in stage takes over within one budget and keeps station. In lock-step campaigns
//! the same Python stage gives identical recordings twice, and dying mid-run stops the run with
//! a named error and a readable partial recording.

mod common;

use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use controller::dp::alarm;
use shared_types::ipc::{self, CONTROLLER_TELEMETRY, VESSEL_STATE};

/// Telemetry codes of `algorithm.motion_controller` (positions in its choice list).
const PID: u32 = 0;
const EXTERNAL: u32 = 1;

fn pd_example() -> String {
    repo("python/examples/pd_controller.py")
        .display()
        .to_string()
}

#[test]
fn external_python_pd_keeps_station_and_a_kill_hands_over_within_one_budget() {
    shared_types::test_peers::require("iceoryx2", "iceoryx2");
    let dir = temp_dir("ext_py");
    let set = dir.join("set.toml");
    std::fs::write(
        &set,
        format!(
            r#"name = "external-python"
vessel = "{}"
plant_config = "{}"
controller_params = "{}"
environment = "{}"
[[process]]
name = "plant-sim"
program = "plant-sim"
rate_hz = 20.0
lock_memory = false
[[process]]
name = "controller"
program = "controller"
rate_hz = 10.0
lock_memory = false
[[process]]
name = "pd"
program = "external"
command = ["{}", "{}"]
"#,
            repo("config/vessels/shuttle_tanker.toml").display(),
            repo("config/plant/shuttle_tanker.toml").display(),
            repo("config/controller/shuttle_tanker.toml").display(),
            repo("config/environments/env1_45deg.toml").display(),
            shared_types::test_peers::python(),
            pd_example(),
        ),
    )
    .unwrap();
    let prefix = unique_prefix("ext_py");
    let mut cmd = Command::new(holdfast());
    cmd.args(["sim", "--set"])
        .arg(&set)
        .arg("--ipc-prefix")
        .arg(&prefix)
        .process_group(0);
    let mut w = Watched::spawn(cmd);
    let started = w
        .wait_for_line("started pd", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", w.output()));
    let pd_pid = pid_in(&started);
    let node = ipc::create_node("ext-py-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();

    // Selectable once its heartbeats arrive (the interpreter takes a moment to start).
    let end = Instant::now() + Duration::from_secs(20);
    loop {
        let (ok, out) = holdfast_outcome(&[
            "param",
            "--ipc-prefix",
            &prefix,
            "set",
            "algorithm.motion_controller",
            "external",
        ]);
        if ok {
            break;
        }
        // Refused while the interpreter starts (not alive), or the controller is not up yet.
        assert!(
            Instant::now() < end,
            "the Python stage never came alive: {out}\n{}",
            w.output()
        );
        std::thread::sleep(Duration::from_millis(100));
    }

    // 60 s of vessel time under the Python stage in Env.1 from 45°: within 3 m of the held
    // position, every cycle served by it, no alarm.
    let mut hold = None::<[f64; 2]>;
    let mut worst = 0.0f64;
    let mut from = None::<f64>;
    let mut last_cycle = 0;
    let end = Instant::now() + Duration::from_secs(90);
    loop {
        let mut done = false;
        telemetry
            .drain(|t| {
                if t.motion_controller != EXTERNAL {
                    return;
                }
                assert_eq!(t.alarms, 0, "{}", alarm::describe(t.alarms));
                hold.get_or_insert([t.setpoint[0], t.setpoint[1]]);
                let start = *from.get_or_insert(t.header.vessel_time_s);
                last_cycle = t.cycle;
                done |= t.header.vessel_time_s - start >= 60.0;
            })
            .unwrap();
        states
            .drain(|s| {
                if let (Some(h), Some(_)) = (hold, from) {
                    worst = worst.max((s.eta[0] - h[0]).hypot(s.eta[1] - h[1]));
                }
            })
            .unwrap();
        if done {
            break;
        }
        assert!(
            Instant::now() < end,
            "60 s of vessel time did not pass\n{}",
            w.output()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    println!("Python PD over 60 s of vessel time: max offset {worst:.2} m");
    assert!(worst < 3.0, "max offset {worst:.2} m under the Python PD");

    // SIGKILL: the first cycle without a reply is served by the built-in PID, within one
    // budget (20 ms) of its start, and alarms.
    // SAFETY: plain kill(2) of the external stage the launcher started for us.
    unsafe { libc::kill(pd_pid, libc::SIGKILL) };
    let killed = Instant::now();
    let mut takeover = None;
    let mut after = Vec::new();
    while Instant::now() < killed + Duration::from_secs(25) {
        telemetry.drain(|t| after.push(*t)).unwrap();
        states
            .drain(|s| {
                if takeover.is_some() {
                    let h = hold.unwrap();
                    worst = worst.max((s.eta[0] - h[0]).hypot(s.eta[1] - h[1]));
                }
            })
            .unwrap();
        if takeover.is_none() {
            takeover = after.iter().find(|t| t.motion_controller == PID).copied();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let t = takeover.unwrap_or_else(|| panic!("no take-over after the kill\n{}", w.output()));
    assert_ne!(
        t.alarms & alarm::EXTERNAL_STAGE_FAILED,
        0,
        "{}",
        alarm::describe(t.alarms)
    );
    let cycles: Vec<u64> = after.iter().map(|t| t.cycle).collect();
    assert!(
        cycles.windows(2).all(|p| p[1] == p[0] + 1),
        "cycles lost around the take-over: {cycles:?}"
    );
    let compute_ms = t.compute_time_ns as f64 * 1e-6;
    println!(
        "take-over at cycle {} ({} cycles after the last external one seen): that cycle took {compute_ms:.1} ms (budget 20 ms)",
        t.cycle,
        t.cycle - last_cycle
    );
    assert!(
        compute_ms < 20.0 + 10.0,
        "the take-over cycle took {compute_ms} ms"
    );
    assert!(
        after
            .iter()
            .filter(|x| x.cycle > t.cycle)
            .all(|x| x.motion_controller == PID),
        "no return to the external stage without the operator"
    );
    println!("station after the take-over: max offset {worst:.2} m");
    assert!(
        worst < 3.0,
        "station lost after the take-over: {worst:.2} m"
    );
    let out = w.wait_for_line("external stage pd", Duration::from_secs(5));
    assert!(
        out.is_some_and(|l| l.contains("built-in stage serves")),
        "{}",
        w.output()
    );
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    assert!(
        w.wait_exit(Duration::from_secs(10)).unwrap().success(),
        "{}",
        w.output()
    );
}

/// The Python PD serving a lock-step campaign on `prefix` until killed.
fn start_pd(prefix: &str) -> std::process::Child {
    let mut child = Command::new(shared_types::test_peers::python())
        .arg(pd_example())
        .env(ipc::PREFIX_ENV, prefix)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    // Ready when its first heartbeat is out: wait for one on the reply topic.
    let node = ipc::create_node("ext-ready", &ipc::config_for_prefix(prefix).unwrap()).unwrap();
    let mut replies = ipc::MOTION_STAGE_REPLY.subscriber(&node).unwrap();
    let end = Instant::now() + Duration::from_secs(20);
    loop {
        let _ = replies.wait(Duration::from_millis(100));
        if replies.drain(|_| {}).unwrap() > 0 {
            return child;
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the Python stage exited: {status}");
        }
        assert!(Instant::now() < end, "no heartbeat from the Python stage");
    }
}

fn campaign_file(dir: &std::path::Path, duration_s: f64) -> std::path::PathBuf {
    std::fs::write(
        dir.join("s.toml"),
        format!(
            "name = \"python\"\nduration_s = {duration_s}\ntransient_s = 30.0\n\
             [environment.wind]\nspeed_m_s = 5.0\ndirection_deg = 30.0\n\
             [environment.current]\nspeed_m_s = 0.5\ndirection_deg = 30.0\n"
        ),
    )
    .unwrap();
    let c = dir.join("c.toml");
    std::fs::write(
        &c,
        format!(
            "name = \"python\"\nscenario = \"s.toml\"\ncontroller_params = \"{}\"\n\
             [directions]\nfrom_deg = 0.0\nto_deg = 90.0\nstep_deg = 90.0\n\
             [[variant]]\nname = \"python pd\"\n\
             [variant.controller]\n\"algorithm.motion_controller\" = \"external\"\n",
            repo("config/controller/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    c
}

fn mcaps(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    // The campaign makes its folder when it starts.
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(mcaps(&p));
        } else if p.to_string_lossy().contains(".mcap") {
            out.push(p);
        }
    }
    out.sort();
    out
}

#[test]
fn external_python_lock_step_campaign_gives_identical_recordings_twice() {
    shared_types::test_peers::require("iceoryx2", "iceoryx2");
    let dir = temp_dir("ext_camp");
    let prefix = unique_prefix("ext_camp");
    let campaign = campaign_file(&dir, 120.0);
    let mut pd = start_pd(&prefix);
    let mut runs = Vec::new();
    for run in ["a", "b"] {
        let out = dir.join(run);
        let o = Command::new(holdfast())
            .current_dir(repo(""))
            .args([
                "campaign",
                campaign.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .env(ipc::PREFIX_ENV, &prefix)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let files = mcaps(&out);
        assert_eq!(files.len(), 2, "{files:?}");
        for f in &files {
            let r = recorder::Recording::read(f).unwrap();
            assert!(r
                .telemetry
                .iter()
                .all(|t| t.motion_controller == EXTERNAL && t.alarms == 0));
        }
        runs.push(
            files
                .iter()
                .map(|f| std::fs::read(f).unwrap())
                .collect::<Vec<_>>(),
        );
    }
    let _ = pd.kill();
    let _ = pd.wait();
    assert!(runs[0] == runs[1], "the two lock-step campaigns differ");
    // Its replies are not recorded: a replay says so instead of diverging.
    let file = mcaps(&dir.join("a")).remove(0);
    let (ok, out) = holdfast_outcome(&["replay", file.to_str().unwrap()]);
    assert!(
        !ok && out.contains("recorded with an external stage"),
        "{out}"
    );
}

#[test]
fn external_python_stage_dying_mid_campaign_stops_it_with_a_named_error_and_a_partial_recording() {
    shared_types::test_peers::require("iceoryx2", "iceoryx2");
    let dir = temp_dir("ext_die");
    let prefix = unique_prefix("ext_die");
    let campaign = campaign_file(&dir, 36000.0);
    let mut pd = start_pd(&prefix);
    let out = dir.join("out");
    let c = Command::new(holdfast())
        .current_dir(repo(""))
        .args([
            "campaign",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env(ipc::PREFIX_ENV, &prefix)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Kill the stage once the run is under way: its partial recording exists.
    let end = Instant::now() + Duration::from_secs(30);
    while mcaps(&out).is_empty() {
        assert!(Instant::now() < end, "the campaign did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(500));
    let _ = pd.kill();
    let _ = pd.wait();
    let o = c.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("the external stage did not reply to controller cycle"),
        "{err}"
    );
    let partial: Vec<_> = mcaps(&out)
        .into_iter()
        .filter(|p| p.to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(!partial.is_empty(), "{err}");
    // The run under way when the stage died keeps what it made; a run that started after it
    // (runs take the stage in no fixed order) fails at its first cycle with an almost empty one.
    let states = partial
        .iter()
        .map(|p| recorder::Recording::read(p).unwrap().states.len())
        .max()
        .unwrap();
    assert!(states > 10, "the partial recording holds the run so far");
}
