//! The controller process fed by this test through real shared memory: bad states, lock-step.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;
use shared_types::ipc::{self, THRUST_COMMAND, VESSEL_STATE};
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
    let end = Instant::now() + Duration::from_millis(1500);
    let mut k = 0;
    while Instant::now() < end {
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
    let end = Instant::now() + Duration::from_millis(1500);
    while Instant::now() < end {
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
    let alarms = list(&mut states);
    assert!(alarms.starts_with("no alarms"), "{alarms}");
    unsafe { libc::kill(ctrl.child.id() as i32, libc::SIGTERM) };
    assert!(ctrl.wait_exit(Duration::from_secs(5)).unwrap().success());
}
