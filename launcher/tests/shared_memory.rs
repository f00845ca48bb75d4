//! Messages cross real process boundaries through iceoryx2 shared memory intact, with their
//! sequence numbers and timestamps.

mod common;

use std::time::{Duration, Instant};

use common::*;
use shared_types::ipc::{self, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE};
use shared_types::time::monotonic_ns;
use shared_types::{validity, StateSource, ThrustCommand};

#[test]
fn state_and_command_cross_between_processes() {
    let prefix = unique_prefix("shm");
    let mut plant = Watched::spawn(proc_command(
        "plant-sim",
        &prefix,
        &["--plant-config", &bundled_plant()],
    ));

    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("test", &config).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();

    // Collect states from the other process for a while.
    let mut got = Vec::new();
    let end = Instant::now() + Duration::from_secs(10);
    while got.len() < 20 && Instant::now() < end {
        states.wait(Duration::from_millis(100)).unwrap();
        states.drain(|s| got.push((*s, monotonic_ns()))).unwrap();
    }
    assert!(
        got.len() >= 20,
        "only {} states\n{}",
        got.len(),
        plant.output()
    );
    for w in got.windows(2) {
        let ((a, _), (b, _)) = (w[0], w[1]);
        assert_eq!(
            b.header.seq,
            a.header.seq + 1,
            "sequence numbers are consecutive"
        );
        assert!(b.header.host_time_ns > a.header.host_time_ns);
        assert!(
            (b.header.vessel_time_s - a.header.vessel_time_s - 0.02).abs() < 1e-9,
            "vessel time advances by the step"
        );
    }
    for (s, received_ns) in &got {
        assert_eq!(s.source(), StateSource::Simulator);
        assert!(s.is_usable(validity::ALL));
        // Produced before it was received, and not long before.
        assert!(s.header.host_time_ns <= *received_ns);
        assert!(*received_ns - s.header.host_time_ns < 1_000_000_000);
        assert!((s.header.vessel_time_s - s.header.seq as f64 * 0.02).abs() < 1e-9);
    }
    assert_eq!(states.sequence_gaps(), 0);

    // The other direction: a command from this process shows up in the plant's feedback.
    let mut c = ThrustCommand {
        thruster_count: 4,
        controller_cycle: 7,
        ..Default::default()
    };
    c.thrust_n[..4].copy_from_slice(&[12_345.0, 23_456.0, -0.0, 34_567.0]);
    c.azimuth_rad[..4].copy_from_slice(&[std::f64::consts::FRAC_PI_2, 0.25, -1.5, 0.0]);
    let sent = commands.publish(c).unwrap();
    assert_eq!(sent.seq, 1);
    let end = Instant::now() + Duration::from_secs(5);
    let mut echoed = None;
    while echoed.is_none() && Instant::now() < end {
        feedback.wait(Duration::from_millis(100)).unwrap();
        feedback
            .drain(|f| {
                if f.commanded_thrust_n[0] == 12_345.0 {
                    echoed = Some(*f);
                }
            })
            .unwrap();
    }
    let f = echoed.expect("plant echoed the command");
    assert_eq!(&f.commanded_thrust_n[..4], &c.thrust_n[..4]);
    assert_eq!(&f.commanded_azimuth_rad[..4], &c.azimuth_rad[..4]);
    assert_eq!(f.thruster_count, 4);

    // SAFETY: stopping our own child.
    unsafe { libc::kill(plant.child.id() as i32, libc::SIGTERM) };
    let status = plant
        .wait_exit(Duration::from_secs(3))
        .expect("plant exits");
    assert!(status.success(), "{}", plant.output());
    assert!(plant.output().contains("rejected thrust commands: 0"));
}

/// A plant-sim process at 50 Hz whose command timeout is 300 ms.
fn plant_with_command_timeout(prefix: &str) -> Watched {
    Watched::spawn(proc_command(
        "plant-sim",
        prefix,
        &[
            "--plant-config",
            &bundled_plant(),
            "--command-timeout-ms",
            "300",
        ],
    ))
}

#[test]
fn plant_sim_gives_zero_thrust_when_commands_stop_like_the_basin() {
    let prefix = unique_prefix("shmto");
    let mut plant = plant_with_command_timeout(&prefix);
    let node = ipc::create_node("test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    let mut c = ThrustCommand {
        thruster_count: 4,
        ..Default::default()
    };
    c.thrust_n[..4].copy_from_slice(&[200e3; 4]);
    let latest = |feedback: &mut shared_types::ipc::TopicSubscriber<_>| {
        let mut last: Option<shared_types::ThrusterFeedback> = None;
        feedback.drain(|f| last = Some(*f)).unwrap();
        last
    };
    // Commands flowing: thrust builds up (lag 1.5 s, rate 24.6 kN/s: 4 s reaches ~100 kN).
    let end = Instant::now() + Duration::from_secs(4);
    while Instant::now() < end {
        c.controller_cycle += 1;
        commands.publish(c).unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    let running = latest(&mut feedback).expect("feedback");
    assert!(
        running.thrust_n[0] > 50e3 && running.commanded_thrust_n[0] == 200e3,
        "{running:?}"
    );
    // Commands stop: after the timeout the plant commands zero and the thrust decays.
    std::thread::sleep(Duration::from_millis(3000));
    let stopped = latest(&mut feedback).expect("feedback");
    assert_eq!(stopped.commanded_thrust_n[0], 0.0, "{stopped:?}");
    assert!(
        stopped.thrust_n[0] < 0.5 * running.thrust_n[0],
        "{stopped:?}"
    );
    unsafe { libc::kill(plant.child.id() as i32, libc::SIGTERM) };
    assert!(plant.wait_exit(Duration::from_secs(3)).unwrap().success());
    assert!(
        plant.output().contains("thrust commands stopped or froze"),
        "{}",
        plant.output()
    );
}

#[test]
fn plant_sim_treats_a_frozen_controller_like_a_dead_one() {
    // Commands keep arriving (fresh host times) but the controller cycle stopped moving.
    let prefix = unique_prefix("shmfz");
    let mut plant = plant_with_command_timeout(&prefix);
    let node = ipc::create_node("test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    let mut c = ThrustCommand {
        thruster_count: 4,
        controller_cycle: 42,
        ..Default::default()
    };
    c.thrust_n[..4].copy_from_slice(&[200e3; 4]);
    let end = Instant::now() + Duration::from_secs(2);
    while Instant::now() < end {
        commands.publish(c).unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut last = None;
    feedback.drain(|f| last = Some(*f)).unwrap();
    let f = last.expect("feedback");
    assert_eq!(f.commanded_thrust_n[0], 0.0, "{f:?}");
    unsafe { libc::kill(plant.child.id() as i32, libc::SIGTERM) };
    assert!(plant.wait_exit(Duration::from_secs(3)).unwrap().success());
    assert!(
        plant.output().contains("stopped or froze"),
        "{}",
        plant.output()
    );
}
