//! Our QTM emulator against the official Python SDK (qtm-rt) as an independent client.

use std::net::TcpListener;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use hw_gateway::emulator::qtm::{self, QtmEmulatorConfig};

#[test]
fn qtm_rt_connects_negotiates_reads_parameters_and_receives_frames() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let stop = Arc::new(AtomicBool::new(false));
    let cfg = QtmEmulatorConfig {
        body: "tanker".into(),
        camera_rate_hz: 100,
        dropout_every_s: 0.0,
        dropout_ms: 0.0,
        motion: Default::default(),
        stream_priority: None,
    };
    let s = stop.clone();
    let server = std::thread::spawn(move || qtm::run(listener, cfg, s));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peers/qtm_rt_client.py");
    shared_types::test_peers::require("qtm_rt", "qtm-rt");
    let out = Command::new(shared_types::test_peers::python())
        .arg(&script)
        .arg("127.0.0.1")
        .arg(port.to_string())
        .output()
        .expect("the test peers' python runs");
    stop.store(true, Ordering::SeqCst);
    server.join().unwrap().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "qtm-rt client failed (is qtm-rt installed? see scripts/requirements-test.txt)\n{stdout}\n{stderr}");
    let v: serde_json::Value =
        serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    assert_eq!(v["connected"], true);
    assert_eq!(
        v["names"],
        serde_json::json!(["wand", "tanker", "calibration frame"])
    );
    let frames = v["frames"].as_array().unwrap();
    assert!(frames.len() >= 20);
    for f in frames {
        assert_eq!(f["bodies"], 3);
        // The body is on the emulator's trajectory at the frame's own timestamp.
        let t = f["timestamp"].as_f64().unwrap() * 1e-6;
        let (p, yaw) = qtm::trajectory(t);
        assert!((f["x"].as_f64().unwrap() - p[0]).abs() < 0.01, "{f}");
        assert!((f["y"].as_f64().unwrap() - p[1]).abs() < 0.01, "{f}");
        let r = f["r"].as_array().unwrap();
        assert!((r[0].as_f64().unwrap() - yaw.to_radians().cos()).abs() < 1e-5);
        // Column-major: r21 (second element) is sin(yaw) for a rotation about z.
        assert!((r[1].as_f64().unwrap() - yaw.to_radians().sin()).abs() < 1e-5);
    }
    let numbers: Vec<u64> = frames
        .iter()
        .map(|f| f["frame"].as_u64().unwrap())
        .collect();
    assert!(numbers.windows(2).all(|w| w[1] > w[0]));
}
