//! Live tuning and switching against a running set, through the real `holdfast param` and
//! `holdfast setpoint` commands.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;
use shared_types::config::VesselConfig;
use shared_types::ipc::{self, CONTROLLER_TELEMETRY, THRUST_COMMAND};

fn holdfast_cmd(prefix: &str, args: &[&str]) -> std::process::Output {
    Command::new(holdfast())
        .args(args)
        .arg("--ipc-prefix")
        .arg(prefix)
        .output()
        .unwrap()
}

#[test]
fn param_set_is_applied_within_two_cycles_and_bad_values_are_refused() {
    let dir = temp_dir("tune");
    let set = write_sim_set(&dir, 50.0, 20.0);
    let prefix = unique_prefix("tune");
    let mut launcher = launch_sim_set(&set, &prefix);

    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("tune-test", &config).unwrap();
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node).unwrap();
    let mut commands = THRUST_COMMAND.subscriber(&node).unwrap();
    // Wait for the controller to be cycling.
    let end = Instant::now() + Duration::from_secs(10);
    while telemetry.latest().unwrap().is_none() {
        assert!(Instant::now() < end, "no telemetry\n{}", launcher.output());
        std::thread::sleep(Duration::from_millis(20));
    }

    // A move, so that the thrusters work during the switches below.
    let out = holdfast_cmd(&prefix, &["setpoint", "15", "-10", "5"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let out = holdfast_cmd(&prefix, &["param", "set", "pid.kp_x", "555000"]);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let applied: u64 = stdout
        .split("applied at controller cycle ")
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let revision: u64 = stdout
        .split("parameter revision ")
        .nth(1)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert_eq!(revision, 1);
    // Telemetry shows the new revision no later than two cycles after the one it was applied in.
    let mut shown_at = None;
    let end = Instant::now() + Duration::from_secs(5);
    while shown_at.is_none() && Instant::now() < end {
        telemetry
            .drain(|t| {
                if shown_at.is_none() && t.parameter_revision >= revision {
                    shown_at = Some(t.cycle);
                }
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    let shown_at = shown_at.expect("telemetry shows the change");
    assert!(
        shown_at <= applied + 2,
        "applied at {applied}, shown at {shown_at}"
    );
    let out = holdfast_cmd(&prefix, &["param", "get", "pid.kp_x"]);
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("555000"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );

    // Invalid values are refused with their reason, and nothing changes.
    for (name, value, reason) in [
        ("pid.kp_x", "-3", "out of range for `pid.kp_x`"),
        ("pid.kq_x", "1", "unknown parameter `pid.kq_x`"),
        (
            "algorithm.allocator",
            "simplex",
            "must be one of qp, power-cone, pseudo-inverse",
        ),
        ("thruster.2.max_thrust_n", "1e9", "out of range"),
    ] {
        let out = holdfast_cmd(&prefix, &["param", "set", name, value]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name} {value}: {err}");
        assert!(err.contains(reason), "{name} {value}: {err}");
    }
    let out = holdfast_cmd(&prefix, &["param", "get", "pid.kp_x"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("555000"));

    // Switch allocators while running: every command stays finite and within bounds.
    let vessel = VesselConfig::load(&repo("config/vessels/shuttle_tanker.toml")).unwrap();
    commands.drain(|_| {}).unwrap();
    let mut seen_allocators = Vec::new();
    let mut checked = 0;
    for alloc in ["pseudo-inverse", "qp", "power-cone", "qp"] {
        let out = holdfast_cmd(&prefix, &["param", "set", "algorithm.allocator", alloc]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // At least 0.7 s per allocator, and on until it has made 11 commands (a loaded machine).
        let (until, give_up, before) = (
            Instant::now() + Duration::from_millis(700),
            Instant::now() + Duration::from_secs(30),
            checked,
        );
        while (Instant::now() < until || checked - before <= 10) && Instant::now() < give_up {
            commands
                .drain(|c| {
                    for (i, t) in vessel.thrusters.iter().enumerate() {
                        let (u, a) = (c.thrust_n[i], c.azimuth_rad[i]);
                        assert!(u.is_finite() && a.is_finite(), "{alloc}: {c:?}");
                        assert!(
                            u <= t.max_thrust_n + 1e-6 && u >= -t.max_astern_thrust_n - 1e-6,
                            "{alloc}: {c:?}"
                        );
                    }
                    checked += 1;
                })
                .unwrap();
            telemetry
                .drain(|t| seen_allocators.push(t.allocator))
                .unwrap();
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    assert!(checked > 40, "only {checked} commands checked");
    for id in [0u32, 1, 2] {
        assert!(
            seen_allocators.contains(&id),
            "allocator {id} never active: {seen_allocators:?}"
        );
    }
    assert_eq!(commands.sequence_gaps(), 0);

    // SAFETY: stopping our own child.
    unsafe { libc::kill(launcher.child.id() as i32, libc::SIGTERM) };
    let status = launcher.wait_exit(Duration::from_secs(5)).unwrap();
    assert!(status.success(), "{}", launcher.output());
    assert!(
        launcher.output().contains("0 fallback"),
        "{}",
        launcher.output()
    );
}
