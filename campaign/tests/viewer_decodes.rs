//! A campaign recording decoded as a viewer would: the Python `mcap` reader, `jsonschema` and
//! `mcap-protobuf-support` (independent of the Rust code) decode and validate every message of
//! every channel, and the field names and values match what the run recorded. (The viewers' own
//! parsing code checks the same recordings in launcher/tests/viewer.rs.)

use std::path::{Path, PathBuf};
use std::process::Command;

use campaign::runner::Models;
use campaign::scenario::Scenario;
use recorder::Recording;
use shared_types::test_peers;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

#[test]
fn every_channel_decodes_and_validates_in_python_with_the_runs_values() {
    test_peers::require("mcap", "mcap");
    test_peers::require("jsonschema", "jsonschema");
    let models = Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        Some(&repo("config/controller/shuttle_tanker.toml")),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("hf_viewer_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("s.toml");
    std::fs::write(
        &f,
        "name = \"viewer\"\nduration_s = 30.0\ntransient_s = 0.0\n\
         [environment.waves]\nhs_m = 1.5\ntp_s = 8.0\ngamma = 3.3\ndirection_deg = 45.0\nseed = 3\ncomponents = 50\n[environment.wind]\nspeed_m_s = 5.0\ndirection_deg = 45.0\n\
         [[setpoint]]\nat_s = 5.0\nx_m = 2.0\ny_m = 1.0\npsi_deg = 3.0\n",
    )
    .unwrap();
    let scenario = Scenario::load(&f).unwrap();
    let file = dir.join("run.mcap");
    campaign::runner::run(&models, &scenario, &file).unwrap();
    let out = Command::new(test_peers::python())
        .arg(repo("scripts/peers/decode_recording.py"))
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the Python reader refused the recording: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let py: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = Recording::read(&file).unwrap();
    let topics = &py["topics"];
    let expect = [
        ("vessel_state", "holdfast.VesselState", r.states.len()),
        ("thrust_command", "holdfast.ThrustCommand", r.commands.len()),
        (
            "thruster_feedback",
            "holdfast.ThrusterFeedback",
            r.feedback.len(),
        ),
        ("setpoint", "holdfast.Setpoint", r.setpoints.len()),
        (
            "controller_telemetry",
            "holdfast.ControllerTelemetry",
            r.telemetry.len(),
        ),
        (
            "state_estimate",
            "holdfast.StateEstimate",
            r.estimates.len(),
        ),
        (
            "environment_truth",
            "holdfast.EnvironmentTruth",
            r.environment.len(),
        ),
        (
            "controller_cycle_inputs",
            "holdfast.ControllerCycleInputs",
            r.cycle_inputs.len(),
        ),
    ];
    // What the viewer draws, derived from the above (recorder::views): counts by their rates.
    let views = [
        ("tf", "foxglove.FrameTransform", r.states.len() + 30),
        (
            "station_keeping_error",
            "holdfast.StationKeepingError",
            r.states.len() - 1,
        ),
        ("scene", "foxglove.SceneUpdate", 60),
        ("scene_track", "foxglove.SceneUpdate", 6),
        ("alarms", "foxglove.Log", 1),
    ];
    assert_eq!(
        topics.as_object().unwrap().len(),
        expect.len() + views.len(),
        "{topics}"
    );
    let expect = expect.into_iter().chain(views);
    for (topic, schema, count) in expect {
        let t = &topics[topic];
        assert_eq!(t["schema"], schema, "{topic}");
        assert_eq!(t["count"].as_u64().unwrap() as usize, count, "{topic}");
        assert!(count > 0, "{topic} is empty");
    }
    // 30 s at h = 0.1 s: 300 states, the setpoint once.
    assert_eq!(r.states.len(), 300);
    assert_eq!(r.setpoints.len(), 1);
    // Field names as the schema declares them.
    let fields: Vec<&str> = topics["vessel_state"]["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(fields, ["eta", "header", "nu", "source", "validity"]);
    // Values: the last state, command and setpoint, as Python read them.
    let last = &topics["vessel_state"]["last"];
    let s = r.states.last().unwrap();
    for i in 0..6 {
        assert_eq!(num(&last["eta"][i]), s.eta[i], "eta[{i}]");
    }
    assert_eq!(
        num(&last["header"]["vessel_time_s"]),
        s.header.vessel_time_s
    );
    assert!((s.header.vessel_time_s - 29.9).abs() < 1e-9);
    let c = r.commands.last().unwrap();
    let last = &topics["thrust_command"]["last"];
    for i in 0..4 {
        assert_eq!(num(&last["thrust_n"][i]), c.thrust_n[i], "thrust_n[{i}]");
    }
    assert!(
        c.thrust_n[..4].iter().any(|u| u.abs() > 1e3),
        "thrusters work"
    );
    let sp = &topics["setpoint"]["first"];
    assert_eq!((num(&sp["x_m"]), num(&sp["y_m"])), (2.0, 1.0));
    assert!((num(&sp["psi_rad"]) - 3f64.to_radians()).abs() < 1e-15);
    // The 3D view's transforms: first the z-up root (half a turn about north), last the pose.
    let root = &topics["tf"]["first"];
    assert_eq!(
        (&root["parent_frame_id"], &root["child_frame_id"]),
        (&"basin".into(), &"ned".into())
    );
    assert_eq!(num(&root["rotation"]["x"]), 1.0);
    let tf = &topics["tf"]["last"];
    assert_eq!(num(&tf["translation"]["x"]), s.eta[0]);
    assert_eq!(tf["parent_frame_id"], "ned");
    let e = &topics["station_keeping_error"]["last"];
    let t = r.telemetry.last().unwrap();
    assert_eq!(num(&e["north_error_m"]), s.eta[0] - t.setpoint[0]);
    assert_eq!(topics["alarms"]["first"]["level"], "INFO");
    // Log time: vessel time after 2026-01-01, not 1970.
    let first = topics["vessel_state"]["first_log_time"].as_u64().unwrap();
    assert_eq!(first, recorder::VESSEL_TIME_ORIGIN_UNIX_NS);
    // Metadata, attachments, compression.
    let meta = &py["metadata"]["holdfast"];
    assert_eq!(meta["scenario"], "viewer");
    assert!(meta["vessel"]
        .as_str()
        .unwrap()
        .ends_with("shuttle_tanker.toml"));
    let attachments: Vec<&str> = py["attachments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(attachments.contains(&"parameters.toml") && attachments.contains(&"environment.toml"));
    assert_eq!(py["compression"], serde_json::json!(["zstd"]));
    let _ = std::fs::remove_dir_all(&dir);
}
