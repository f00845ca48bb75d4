//! `holdfast console` against a real Foxglove WebSocket client: foxglove's own
//! `@foxglove/ws-protocol` (pinned, run by Node.js) connects to the console of a running sim set,
//! receives decoded states, lists parameters, sets one, is refused an invalid one, publishes a
//! setpoint and sees the vessel's setpoint change, sees a refused setpoint's alarm come and go
//! with `alarms/reset`, and calls a thruster service.

mod common;

use std::collections::HashMap;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use shared_types::ipc::{self, CONTROLLER_TELEMETRY, VESSEL_STATE};

#[test]
fn a_foxglove_client_sees_topics_tunes_and_steers_through_the_console() {
    let peer = repo("scripts/peers/foxglove-client");
    shared_types::test_peers::require_node_peer(&peer, "@foxglove/ws-protocol");
    let dir = temp_dir("console");
    let set = write_sim_set(&dir, 20.0, 10.0);
    let prefix = unique_prefix("console");
    let launcher = launch_sim_set(&set, &prefix);

    // The test's own view of the run, straight from shared memory.
    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("console-test", &config).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node).unwrap();

    let (mut console, port) = start_console(&prefix);

    let spec = serde_json::json!({
        "param": {"name": "pid.kp_x", "value": 456000.0},
        "bad_param": {"name": "pid.kp_x", "value": -5.0},
        "setpoint": {"x_m": 3.0, "y_m": -2.0, "psi_deg": 10.0},
        "far_setpoint": {"x_m": 1.0e6, "y_m": 0.0, "psi_deg": 0.0},
    });
    let client = Command::new(shared_types::test_peers::node())
        .arg(peer.join("client.mjs"))
        .arg(format!("ws://127.0.0.1:{port}"))
        .arg(spec.to_string())
        .current_dir(&peer)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let client_pid = client.id();
    let waiter = std::thread::spawn(move || client.wait_with_output().unwrap());
    let mut truth: HashMap<u64, [f64; 6]> = HashMap::new();
    let mut pose_at_time: HashMap<u64, [f64; 6]> = HashMap::new();
    let mut last_setpoint = [f64::NAN; 3];
    let end = Instant::now() + Duration::from_secs(60);
    while !waiter.is_finished() {
        assert!(
            Instant::now() < end,
            "the client (pid {client_pid}) did not finish\n{}",
            console.output()
        );
        states
            .drain(|s| {
                truth.insert(s.header.seq, s.eta);
                pose_at_time.insert(s.header.vessel_time_s.to_bits(), s.eta);
            })
            .unwrap();
        telemetry.drain(|t| last_setpoint = t.setpoint).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = waiter.join().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let seen: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "client output is not JSON ({e}): {stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let context = || format!("client saw {seen:#}\nconsole:\n{}", console.output());
    assert_eq!(seen["outcome"], "done", "{}", context());
    assert_eq!(seen["errors"].as_array().unwrap().len(), 0, "{}", context());
    assert_eq!(seen["subprotocol"], "foxglove.sdk.v1", "{}", context());
    assert_eq!(seen["server_name"], "holdfast console");
    for cap in ["clientPublish", "parameters", "services"] {
        assert!(
            seen["capabilities"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c == cap),
            "capability {cap} missing: {}",
            context()
        );
    }

    // Every topic of the sim set is a decodable channel, and what the viewer draws (the
    // recorder's views: Foxglove's own protobuf types, the station-keeping error).
    for (topic, schema, encoding) in [
        ("vessel_state", "holdfast.VesselState", "json"),
        ("thrust_command", "holdfast.ThrustCommand", "json"),
        (
            "controller_telemetry",
            "holdfast.ControllerTelemetry",
            "json",
        ),
        ("state_estimate", "holdfast.StateEstimate", "json"),
        ("environment_truth", "holdfast.EnvironmentTruth", "json"),
        ("thruster_feedback", "holdfast.ThrusterFeedback", "json"),
        ("loop_health", "holdfast.LoopHealth", "json"),
        (
            "station_keeping_error",
            "holdfast.StationKeepingError",
            "json",
        ),
        ("tf", "foxglove.FrameTransform", "protobuf"),
        ("scene", "foxglove.SceneUpdate", "protobuf"),
        ("alarms", "foxglove.Log", "protobuf"),
    ] {
        let c = &seen["channels"][topic];
        assert_eq!(c["encoding"], encoding, "{topic}: {}", context());
        let schema_encoding = if encoding == "json" {
            "jsonschema"
        } else {
            "protobuf"
        };
        assert_eq!(c["schemaEncoding"], schema_encoding, "{topic}");
        assert_eq!(c["schemaName"], schema, "{topic}");
    }

    // Decoded states are the run's states: same sequence number, same pose to the last bit.
    let decoded = seen["states"].as_array().unwrap();
    assert!(decoded.len() >= 3, "{}", context());
    for s in decoded {
        let seq = s["header"]["seq"].as_u64().unwrap();
        let eta: Vec<f64> = s["eta"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let run = truth
            .get(&seq)
            .unwrap_or_else(|| panic!("state {seq} not seen in shared memory"));
        assert_eq!(eta.as_slice(), run.as_slice(), "state {seq}");
        assert!(s["header"]["vessel_time_s"].as_f64().unwrap() > 0.0);
        assert!(s["nu"].as_array().unwrap().len() == 6);
    }

    // Parameters: the whole table listed; a good value applied, a bad one refused with the
    // controller's reason and the value in force shown again.
    let listed = seen["parameters"].as_array().unwrap();
    let cli_list = Command::new(holdfast())
        .args(["param", "list", "--ipc-prefix", &prefix])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&cli_list.stdout).lines().count();
    assert!(table > 50, "param list: {table} lines");
    assert_eq!(listed.len(), table, "{}", context());
    assert_eq!(seen["after_set"][0]["value"], 456000.0, "{}", context());
    assert_eq!(seen["after_bad_set"][0]["value"], 456000.0, "{}", context());
    // A viewer subscribed to the parameter hears of the applied change (from the controller's
    // parameter_change topic, as it would of a change made by the CLI).
    let updates = seen["parameter_updates"].as_array().unwrap();
    assert!(
        updates
            .iter()
            .any(|p| p["name"] == "pid.kp_x" && p["value"] == 456000.0),
        "{}",
        context()
    );
    let statuses = seen["statuses"].as_array().unwrap();
    let status = |level: u64, starts: &str| {
        statuses
            .iter()
            .any(|s| s["level"] == level && s["message"].as_str().unwrap().starts_with(starts))
    };
    assert!(
        status(
            2,
            "parameter pid.kp_x refused: rejected: -5 is out of range"
        ),
        "{}",
        context()
    );
    let cli = Command::new(holdfast())
        .args(["param", "get", "pid.kp_x", "--ipc-prefix", &prefix])
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&cli.stdout).contains("456000"),
        "the CLI does not see the console's value: {}",
        String::from_utf8_lossy(&cli.stdout)
    );

    // The setpoint published from the viewer is the vessel's setpoint; a malformed one is
    // refused by name.
    assert!(
        status(0, "setpoint x 3 m, y -2 m, heading 10°"),
        "{}",
        context()
    );
    assert!(status(2, "setpoint not understood"), "{}", context());
    assert_eq!(last_setpoint[0], 3.0);
    assert_eq!(last_setpoint[1], -2.0);
    assert!((last_setpoint[2] - 10f64.to_radians()).abs() < 1e-12);

    // A setpoint the controller refuses: the refusal by name, its alarm as a status (with the
    // vessel time it latched at) until alarms/reset removes it.
    assert!(
        status(
            2,
            "setpoint: the controller refused the setpoint: it is farther"
        ),
        "{}",
        context()
    );
    assert!(
        status(2, "ALARM setpoint refused latched at vessel time"),
        "{}",
        context()
    );
    assert_eq!(
        seen["service_responses"]["alarms/reset"],
        r#"{"state":"alarms cleared"}"#,
        "{}",
        context()
    );
    assert_eq!(seen["removed_status_ids"][0], "alarm-2", "{}", context());
    assert_eq!(
        last_setpoint[0], 3.0,
        "the refused setpoint must not be in force"
    );

    // The derived station-keeping error is the state against the setpoint in force.
    let derived = seen["station_keeping"].as_array().unwrap();
    assert!(!derived.is_empty(), "{}", context());
    for d in derived {
        let t = d["vessel_time_s"].as_f64().unwrap();
        let eta = pose_at_time
            .get(&t.to_bits())
            .unwrap_or_else(|| panic!("no state at vessel time {t}"));
        let (dn, de) = (eta[0] - 3.0, eta[1] + 2.0);
        assert_eq!(d["north_error_m"].as_f64().unwrap(), dn, "{d}");
        assert_eq!(d["east_error_m"].as_f64().unwrap(), de, "{d}");
        assert_eq!(d["offset_m"].as_f64().unwrap(), dn.hypot(de), "{d}");
        let dpsi = shared_types::frames::angle_difference(eta[5], 10f64.to_radians());
        assert!((d["heading_error_deg"].as_f64().unwrap() - dpsi.to_degrees()).abs() < 1e-9);
    }

    // Thruster services follow the CLI's rules: in a sim set there is no gateway to answer.
    let failure = seen["service_failures"]["thrusters/enable"]
        .as_str()
        .unwrap_or_else(|| panic!("no answer to thrusters/enable: {}", context()));
    assert!(failure.contains("is the basin set running?"), "{failure}");

    // Ctrl-C ends the console cleanly, and the set keeps running.
    unsafe { libc::kill(console.child.id() as i32, libc::SIGINT) };
    let status = console.wait_exit(Duration::from_secs(10));
    assert!(
        status.is_some_and(|s| s.success()),
        "console exit {status:?}\n{}",
        console.output()
    );
    assert!(
        console.output().contains("operator actions"),
        "{}",
        console.output()
    );
    drop(launcher);
}

/// A console (a tool, not a set) attached to a prefix does not keep a set from starting there:
/// the set stops, starts again beside the console, says which tools it found attached, and the
/// console serves the new set's messages.
#[test]
fn a_console_attached_across_a_set_restart_does_not_block_it() {
    let dir = temp_dir("console_restart");
    let set = write_sim_set(&dir, 20.0, 10.0);
    let prefix = unique_prefix("console_restart");
    let mut first = launch_sim_set(&set, &prefix);
    let (mut console, port) = start_console(&prefix);
    // The set's loops are running (their stop handlers installed) once both publish.
    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node(&ipc::tool_node_name("console-restart-test"), &config).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node).unwrap();
    let (mut state_seen, mut telemetry_seen) = (false, false);
    let end = Instant::now() + Duration::from_secs(20);
    while !(state_seen && telemetry_seen) {
        assert!(
            Instant::now() < end,
            "the set did not run\n{}",
            first.output()
        );
        states.drain(|_| state_seen = true).unwrap();
        telemetry.drain(|_| telemetry_seen = true).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    drop((states, telemetry, node));
    // SAFETY: signalling our own child, as Ctrl-C would.
    unsafe { libc::kill(first.child.id() as i32, libc::SIGINT) };
    assert!(
        first
            .wait_exit(Duration::from_secs(10))
            .is_some_and(|s| s.success()),
        "{}",
        first.output()
    );

    let mut second = launch_sim_set(&set, &prefix);
    assert!(
        second.output().contains("attached tools on prefix")
            && second.output().contains("holdfast-tool-console-"),
        "{}",
        second.output()
    );
    // The console, still attached, decodes the new set's states for a viewer.
    let peer = repo("scripts/peers/viewer-check");
    shared_types::test_peers::require_node_peer(&peer, "@mcap/core");
    let out = Command::new(shared_types::test_peers::node())
        .arg(peer.join("check.mjs"))
        .args([
            "--ws",
            &format!("ws://127.0.0.1:{port}"),
            "--allow-silent",
            "alarms",
            "--timeout-s",
            "20",
        ])
        .current_dir(&peer)
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["ok"], true, "{:#}", report["failures"]);
    let states = report["sources"][0]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == "vessel_state")
        .map(|c| c["decoded"].as_u64().unwrap())
        .unwrap_or(0);
    assert!(states > 0, "no state after the restart: {report:#}");
    unsafe { libc::kill(console.child.id() as i32, libc::SIGINT) };
    assert!(console.wait_exit(Duration::from_secs(10)).is_some());
    unsafe { libc::kill(second.child.id() as i32, libc::SIGINT) };
    assert!(second.wait_exit(Duration::from_secs(10)).is_some());
}
