//! The controller process fed by this test through real shared memory: bad states, lock-step.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;
use shared_types::ipc::{self, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE};
use shared_types::{validity, StateSource, ThrustCommand, VesselState};

fn start_controller(prefix: &str, extra: &[&str]) -> Watched {
    let plant = bundled_plant();
    let mut args = vec!["--plant-config", plant.as_str()];
    args.extend_from_slice(extra);
    Watched::spawn(proc_command("controller", prefix, &args))
}

/// A state as a live source sends it: each one a little later in vessel time (the controller
/// treats states whose vessel time stops moving as a frozen source).
fn state(eta: [f64; 6], flags: u32) -> VesselState {
    static T: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    let mut s = VesselState {
        eta,
        validity: flags,
        source: StateSource::Basin as u32,
        ..Default::default()
    };
    s.header.vessel_time_s = T.fetch_add(1, std::sync::atomic::Ordering::SeqCst) as f64 * 0.01;
    s
}

fn finite(c: &ThrustCommand) -> bool {
    let n = c.thruster_count as usize;
    c.thrust_n[..n]
        .iter()
        .chain(&c.azimuth_rad[..n])
        .all(|v| v.is_finite())
}

#[test]
fn nan_and_invalid_states_never_give_a_nan_command() {
    let prefix = unique_prefix("nan");
    let mut ctrl = start_controller(&prefix, &[]);
    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("nan-test", &config).unwrap();
    let mut states = VESSEL_STATE.publisher(&node).unwrap();
    let mut commands = THRUST_COMMAND.subscriber(&node).unwrap();
    let bad = [
        state([f64::NAN; 6], validity::ALL),
        state([f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0], validity::ALL),
        state([0.0, 0.0, 0.0, 0.0, 0.0, f64::NAN], validity::ALL),
        state([1.0; 6], 0),
        state([1.0; 6], validity::ALL | validity::STALE),
    ];
    let mut seen = 0;
    // At least 1.5 s, and on until enough commands came (a loaded machine starts slowly).
    let (end, give_up) = (
        Instant::now() + Duration::from_millis(1500),
        Instant::now() + Duration::from_secs(30),
    );
    let mut k = 0;
    while (Instant::now() < end || seen <= 20) && Instant::now() < give_up {
        states.publish(bad[k % bad.len()]).unwrap();
        k += 1;
        commands
            .drain(|c| {
                assert!(finite(c), "{c:?}");
                // Nothing usable has arrived: no thrust at all.
                assert!(c.thrust_n.iter().all(|u| *u == 0.0), "{c:?}");
                seen += 1;
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(seen > 20, "{seen} commands\n{}", ctrl.output());
    // Then good states 40 m from the held position (the first good one is held): thrust appears.
    states.publish(state([0.0; 6], validity::ALL)).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    let mut max_thrust: f64 = 0.0;
    let (end, give_up) = (
        Instant::now() + Duration::from_millis(1500),
        Instant::now() + Duration::from_secs(30),
    );
    while (Instant::now() < end || max_thrust <= 1e3) && Instant::now() < give_up {
        states
            .publish(state([40.0, 0.0, 0.0, 0.0, 0.0, 0.0], validity::ALL))
            .unwrap();
        commands
            .drain(|c| {
                assert!(finite(c));
                max_thrust = max_thrust.max(c.thrust_n.iter().map(|u| u.abs()).fold(0.0, f64::max));
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        max_thrust > 1e3,
        "control acts on good states: {max_thrust}"
    );
    // SAFETY: stopping our own child.
    unsafe { libc::kill(ctrl.child.id() as i32, libc::SIGTERM) };
    assert!(
        ctrl.wait_exit(Duration::from_secs(3)).unwrap().success(),
        "{}",
        ctrl.output()
    );
}

#[test]
fn lock_step_runs_one_cycle_per_state() {
    let prefix = unique_prefix("lockstep");
    let mut ctrl = start_controller(&prefix, &["--lock-step"]);
    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("lockstep-test", &config).unwrap();
    let mut states = VESSEL_STATE.publisher(&node).unwrap();
    let mut commands = THRUST_COMMAND.subscriber(&node).unwrap();
    ctrl.wait_for_line("lock-step", Duration::from_secs(10))
        .expect("controller up");
    // Give the controller's subscriber time to connect.
    std::thread::sleep(Duration::from_millis(300));
    let mut cycles = Vec::new();
    for k in 0..50 {
        let mut s = state([k as f64 * 0.01, 0.0, 0.0, 0.0, 0.0, 0.0], validity::ALL);
        s.header.vessel_time_s = k as f64 * 0.1;
        states.publish(s).unwrap();
        // Wait for exactly the answer to this state.
        let end = Instant::now() + Duration::from_secs(2);
        let mut got = None;
        while got.is_none() && Instant::now() < end {
            commands.wait(Duration::from_millis(50)).unwrap();
            commands.drain(|c| got = Some(*c)).unwrap();
        }
        let c = got.unwrap_or_else(|| panic!("no command for state {k}\n{}", ctrl.output()));
        assert!(
            (c.header.vessel_time_s - k as f64 * 0.1).abs() < 1e-12,
            "answers the state it was given"
        );
        cycles.push(c.controller_cycle);
    }
    assert_eq!(
        cycles,
        (1..=50).collect::<Vec<u64>>(),
        "one cycle per state"
    );
    std::thread::sleep(Duration::from_millis(200));
    assert!(
        commands.latest().unwrap().is_none(),
        "no cycles without states"
    );
    // SAFETY: stopping our own child.
    unsafe { libc::kill(ctrl.child.id() as i32, libc::SIGTERM) };
    assert!(
        ctrl.wait_exit(Duration::from_secs(3)).unwrap().success(),
        "{}",
        ctrl.output()
    );
    assert!(
        ctrl.output()
            .contains("[controller] loop summary: 50 cycles"),
        "{}",
        ctrl.output()
    );
}

/// `holdfast status` run while `feed` keeps publishing (status waits for fresh messages).
fn status_while(prefix: &str, feed: impl FnMut()) -> String {
    let vessel = repo("config/vessels/shuttle_tanker.toml");
    let out = cli_while(
        &[
            "status",
            "--ipc-prefix",
            prefix,
            "--vessel",
            vessel.to_str().unwrap(),
        ],
        feed,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A `holdfast` operator command run while `feed` keeps publishing.
fn cli_while(args: &[&str], mut feed: impl FnMut()) -> std::process::Output {
    let child = Command::new(holdfast())
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let waiter = std::thread::spawn(move || child.wait_with_output().unwrap());
    let end = Instant::now() + Duration::from_secs(8);
    while !waiter.is_finished() && Instant::now() < end {
        feed();
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = pid;
    waiter.join().unwrap()
}

#[test]
fn status_tells_live_from_invalid_and_names_alarms_and_thrusters() {
    let prefix = unique_prefix("status");
    let mut ctrl = start_controller(&prefix, &[]);
    ctrl.wait_for_line("step h", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", ctrl.output()));
    let node = ipc::create_node("status-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut states = VESSEL_STATE.publisher(&node).unwrap();
    // A lost position: flagged invalid, with zeros in it.
    let lost = status_while(&prefix, || {
        states.publish(state([0.0; 6], 0)).unwrap();
    });
    assert!(lost.contains("INVALID: no position"), "{lost}");
    assert!(
        !lost.contains(" x ") && !lost.contains("offset"),
        "a lost position shows no numbers: {lost}"
    );
    let end = Instant::now() + Duration::from_millis(1500);
    while Instant::now() < end {
        states
            .publish(state([3.0, 4.0, 0.0, 0.0, 0.0, 0.1], validity::ALL))
            .unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    let live = status_while(&prefix, || {
        states
            .publish(state([3.0, 4.0, 0.0, 0.0, 0.0, 0.1], validity::ALL))
            .unwrap();
    });
    assert!(
        live.contains("state live") && live.contains("x     3.00 m"),
        "{live}"
    );
    assert!(
        live.contains("controller on: measured") && live.contains("heading error"),
        "{live}"
    );
    assert!(
        live.contains("T1 bow tunnel") && live.contains("T4 main propeller"),
        "{live}"
    );
    assert!(live.contains("alarms: none"), "{live}");
    // A setpoint 10 km away is refused and latches an alarm; `alarms list` says when.
    let live_state = || state([3.0, 4.0, 0.0, 0.0, 0.0, 0.1], validity::ALL);
    let out = cli_while(
        &["setpoint", "--ipc-prefix", &prefix, "10000", "0", "0"],
        || {
            states.publish(live_state()).unwrap();
        },
    );
    assert!(!out.status.success(), "a far setpoint must be refused");
    let list = |states: &mut ipc::TopicPublisher<VesselState>| {
        let out = cli_while(&["alarms", "--ipc-prefix", &prefix, "list"], || {
            states.publish(live_state()).unwrap();
        });
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let alarms = list(&mut states);
    assert!(
        alarms.contains("ALARM setpoint refused") && alarms.contains("latched at vessel time "),
        "{alarms}"
    );
    assert!(!alarms.contains("unknown"), "{alarms}");
    let out = cli_while(&["alarms", "--ipc-prefix", &prefix, "reset"], || {
        states.publish(live_state()).unwrap();
    });
    assert!(out.status.success());
    let said = String::from_utf8_lossy(&out.stdout);
    assert_eq!(said.trim(), "alarms cleared");
    let alarms = list(&mut states);
    assert!(alarms.starts_with("no alarms"), "{alarms}");
    unsafe { libc::kill(ctrl.child.id() as i32, libc::SIGTERM) };
    assert!(ctrl.wait_exit(Duration::from_secs(5)).unwrap().success());
}

/// A thruster the feedback reports failed: the running controller deselects it, `status`
/// marks it and `alarms list` names the alarm; a reset while it is still failed keeps it out.
#[test]
fn a_thruster_reported_failed_is_deselected_and_status_says_so() {
    let prefix = unique_prefix("deselect");
    let mut ctrl = start_controller(&prefix, &[]);
    ctrl.wait_for_line("step h", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", ctrl.output()));
    let node =
        ipc::create_node("deselect-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut states = VESSEL_STATE.publisher(&node).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.publisher(&node).unwrap();
    let mut feed = || {
        states
            .publish(state([3.0, 4.0, 0.0, 0.0, 0.0, 0.1], validity::ALL))
            .unwrap();
        feedback
            .publish(shared_types::ThrusterFeedback {
                thruster_count: 4,
                flags: shared_types::feedback_flags::ENABLED
                    | shared_types::feedback_flags::THRUSTER_FAULT
                    | shared_types::feedback_flags::thruster_fault(1),
                ..Default::default()
            })
            .unwrap();
    };
    let status = status_while(&prefix, &mut feed);
    assert!(
        status.contains("T2 fwd azimuth 0 kN") && status.contains("DESELECTED (failed)"),
        "{status}"
    );
    assert_eq!(
        status.matches("DESELECTED").count(),
        1,
        "only T2 is out: {status}"
    );
    assert!(
        status.contains("thruster failed and deselected"),
        "{status}"
    );
    let out = cli_while(&["alarms", "--ipc-prefix", &prefix, "reset"], &mut feed);
    assert!(out.status.success());
    // Still failed: the reset says so instead of "cleared".
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        said.contains("latched again at once") && said.contains("thruster failed and deselected"),
        "{said}"
    );
    let out = cli_while(&["alarms", "--ipc-prefix", &prefix, "list"], &mut feed);
    let list = String::from_utf8_lossy(&out.stdout);
    assert!(
        list.contains("ALARM thruster failed and deselected"),
        "{list}"
    );
    unsafe { libc::kill(ctrl.child.id() as i32, libc::SIGTERM) };
    assert!(ctrl.wait_exit(Duration::from_secs(5)).unwrap().success());
}

#[test]
fn state_triggered_cycles_answer_each_step_and_the_backup_runs_the_stale_policy() {
    let dir = temp_dir("trigger");
    // A short stale policy, so that the pause below runs all of it: stale after 0.3 s, no dead
    // reckoning, hold 0.4 s, ramp to zero over 0.4 s.
    let params = dir.join("stale.toml");
    std::fs::write(
        &params,
        "[stale]\nafter_s = 0.3\ndead_reckoning_s = 0.0\nhold_s = 0.4\nramp_down_s = 0.4\n",
    )
    .unwrap();
    let prefix = unique_prefix("trigger");
    // Period 0.5 s (backup after 0.75 s); the states below come every 0.1 s of wall time, so
    // every cycle while they come is started by a state.
    let mut cmd = Command::new(holdfast());
    cmd.args([
        "proc",
        "controller",
        "--name",
        "controller",
        "--rate-hz",
        "2",
    ])
    .args(["--trigger", "state", "--plant-config", &bundled_plant()])
    .arg("--vessel")
    .arg(repo("config/vessels/shuttle_tanker.toml"))
    .arg("--params")
    .arg(&params)
    .env(ipc::PREFIX_ENV, &prefix);
    let mut ctrl = Watched::spawn(cmd);
    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("trigger-test", &config).unwrap();
    let mut states = VESSEL_STATE.publisher(&node).unwrap();
    let mut commands = THRUST_COMMAND.subscriber(&node).unwrap();
    let mut telemetry = ipc::CONTROLLER_TELEMETRY.subscriber(&node).unwrap();
    ctrl.wait_for_line("cycles start on each state", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("controller up\n{}", ctrl.output()));
    std::thread::sleep(Duration::from_millis(300));
    commands.drain(|_| {}).unwrap();

    // States one step h = 0.1 s apart in vessel time, each followed by one half a step later:
    // only the full steps start cycles, and each cycle answers the state that started it.
    let mut answered = Vec::new();
    for k in 1..=20u32 {
        let x = if k == 1 { 0.0 } else { 40.0 }; // hold the first, then stand 40 m off
        let mut s = state([x, 0.0, 0.0, 0.0, 0.0, 0.0], validity::ALL);
        s.header.vessel_time_s = f64::from(k) * 0.1;
        let sent = states.publish(s).unwrap();
        let end = Instant::now() + Duration::from_secs(2);
        let mut got = None;
        while got.is_none() && Instant::now() < end {
            commands.wait(Duration::from_millis(20)).unwrap();
            commands.drain(|c| got = Some(*c)).unwrap();
        }
        let c = got.unwrap_or_else(|| panic!("no command for state {k}\n{}", ctrl.output()));
        // The command carries the time of the measurement it answers.
        assert_eq!(c.header.source_time_ns, sent.source_time_ns, "state {k}");
        answered.push((c.controller_cycle, c.header.vessel_time_s));
        let mut half = state([x, 0.0, 0.0, 0.0, 0.0, 0.0], validity::ALL);
        half.header.vessel_time_s = f64::from(k) * 0.1 + 0.05;
        states.publish(half).unwrap();
        std::thread::sleep(Duration::from_millis(100));
    }
    let first_cycle = answered[0].0;
    for (i, (cycle, vt)) in answered.iter().enumerate() {
        assert_eq!(
            *cycle,
            first_cycle + i as u64,
            "one cycle per full step: {answered:?}"
        );
        // The command carries the vessel time of its state plus the step it regulates over.
        let due = (i + 1) as f64 * 0.1;
        assert!(
            (*vt - due).abs() < 0.06,
            "cycle {cycle} answers the state at {due} s, not the half step: {answered:?}"
        );
    }
    let moving = commands.latest().unwrap();
    assert!(
        moving.is_none(),
        "the half steps started no cycle: {moving:?}"
    );

    // The source pauses: the backup deadline runs cycles on the stale state, and the stale
    // policy holds, ramps to zero and latches "position reference lost", as on the clock.
    let mut paused = Vec::new();
    // First backup 0.75 s after the last state, then one every 0.5 s: stale (0.3 s), hold four
    // cycles (0.4 s of steps), ramp four, zero.
    let end = Instant::now() + Duration::from_secs(7);
    while Instant::now() < end {
        commands.wait(Duration::from_millis(50)).unwrap();
        commands.drain(|c| paused.push(*c)).unwrap();
    }
    assert!(
        paused.len() >= 10,
        "backup cycles: {}\n{}",
        paused.len(),
        ctrl.output()
    );
    assert!(
        paused
            .iter()
            .any(|c| c.flags & shared_types::command_flags::HOLDING != 0),
        "held: {paused:?}"
    );
    assert!(
        paused
            .iter()
            .any(|c| c.flags & shared_types::command_flags::RAMPING_DOWN != 0),
        "ramped: {paused:?}"
    );
    let last = paused.last().unwrap();
    assert!(
        last.thrust_n.iter().all(|u| *u == 0.0),
        "ends at zero thrust: {last:?}"
    );
    let t = telemetry.latest().unwrap().expect("telemetry");
    assert_ne!(
        t.alarms & controller::dp::alarm::POSITION_REFERENCE_LOST,
        0,
        "alarm latched: {t:?}"
    );
    assert!(
        t.deadline_misses >= 10,
        "backup cycles count as misses: {t:?}"
    );
    // The backup keeps the period while the state stays away (not 1.5 periods each).
    let gaps: Vec<u64> = paused
        .windows(2)
        .map(|w| w[1].header.host_time_ns - w[0].header.host_time_ns)
        .collect();
    let mean = gaps.iter().sum::<u64>() as f64 / gaps.len() as f64 / 1e9;
    assert!(
        (mean - 0.5).abs() < 0.1,
        "mean backup spacing {mean} s: {gaps:?}"
    );

    // SAFETY: stopping our own child.
    unsafe { libc::kill(ctrl.child.id() as i32, libc::SIGTERM) };
    assert!(
        ctrl.wait_exit(Duration::from_secs(3)).unwrap().success(),
        "{}",
        ctrl.output()
    );
    assert!(
        ctrl.output().contains("cycles start on their input"),
        "{}",
        ctrl.output()
    );
}
