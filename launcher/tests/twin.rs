//! `holdfast twin`: the simulated twin of a recorded run, with a setpoint step and a live
//! parameter change in it, reproduces the run, and the comparison report says so.

mod common;

use std::process::Command;
use std::time::Duration;

use common::{holdfast, holdfast_ok, repo, temp_dir};

#[test]
fn the_twin_of_a_campaign_run_retraces_it() {
    let dir = temp_dir("twin");
    let scenario = dir.join("scenario.toml");
    std::fs::write(
        &scenario,
        format!(
            "name = \"twin source\"\nduration_s = 500.0\ntransient_s = 100.0\ncontroller_params = \"{}\"\n\
             [environment.waves]\nhs_m = 1.5\ntp_s = 8.0\ndirection_deg = 60.0\nseed = 3\n\
             [environment.wind]\nspeed_m_s = 5.0\ndirection_deg = 60.0\ngust = \"npd\"\ngust_seed = 2\n\
             [environment.current]\nspeed_m_s = 0.5\ndirection_deg = 60.0\n\
             [[setpoint]]\nat_s = 0.0\nx_m = 0.0\ny_m = 0.0\npsi_deg = 0.0\n\
             [[setpoint]]\nat_s = 200.0\nx_m = 10.0\ny_m = 0.0\npsi_deg = 5.0\n\
             [[parameter_change]]\nat_s = 150.0\nname = \"pid.kp_x\"\nvalue = 4e5\n",
            repo("config/controller/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    let sc = campaign::scenario::Scenario::load(&scenario).unwrap();
    let models = campaign::runner::Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        sc.controller_params.as_deref(),
    )
    .unwrap();
    let source = dir.join("source.mcap");
    campaign::runner::run(&models, &sc, &source).unwrap();
    let r = recorder::Recording::read(&source).unwrap();
    assert_eq!(r.parameter_changes.len(), 1, "the timed change is recorded");
    let out = dir.join("twin");
    let o = Command::new(holdfast())
        .current_dir(repo(""))
        .args([
            "twin",
            source.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--label",
            "source",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("2 setpoints, 1 parameter changes"), "{text}");
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("comparison.json")).unwrap())
            .unwrap();
    // The same plant, controller, inputs and times: the twin retraces the run.
    assert!(
        c["max_position_difference_m"].as_f64().unwrap() < 1e-6,
        "{c}"
    );
    assert!(
        c["max_heading_difference_deg"].as_f64().unwrap() < 1e-6,
        "{c}"
    );
    // It did move: the setpoint step is in both.
    assert!(c["a"]["max_offset_m"].as_f64().unwrap() > 1.0);
    for f in [
        "comparison.md",
        "trajectory.svg",
        "offset.svg",
        "heading.svg",
        "thrust.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // `holdfast report --compare` gives the same comparison.
    let again = dir.join("again");
    let o = Command::new(holdfast())
        .current_dir(repo(""))
        .args([
            "report",
            again.to_str().unwrap(),
            "--compare",
            source.to_str().unwrap(),
            out.join("twin.mcap").to_str().unwrap(),
            "--labels",
            "source,simulated twin",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(again.join("comparison.json")).unwrap(),
        std::fs::read(out.join("comparison.json")).unwrap()
    );
}

/// The rehearsal the twin exists for: a closed-loop `holdfast basin --dry-run` (QTM and PLC
/// emulators with the plant between them, in a current and a steady wind; the controller
/// started by each QTM frame's state, as in the bundled basin set), with the operator's
/// thruster enable, a setpoint and a gain change, recorded; then its simulated twin. The dry
/// run's body is the same plant, so the two must agree: the difference is only what the basin
/// path adds (QTM's f32 poses at 100 Hz, velocities from pose differences, integer rpm, the
/// drives' ramps, the wall clock, and the seconds before the operator's enable).
#[test]
fn a_closed_loop_dry_run_and_its_twin_agree() {
    let dir = temp_dir("dryrun-twin");
    let env = dir.join("basin-environment.toml");
    std::fs::write(
        &env,
        "[current]\nspeed_m_s = 0.3\ndirection_deg = 30.0\n[wind]\nspeed_m_s = 6.0\ndirection_deg = 45.0\n",
    )
    .unwrap();
    let set = dir.join("basin.toml");
    std::fs::write(
        &set,
        format!(
            "name = \"basin-dry\"\nvessel = \"{}\"\ncontroller_params = \"{}\"\ngateway_config = \"{}\"\nplant_config = \"{}\"\nenvironment = \"{}\"\n\
             [[process]]\nname = \"hw-gateway\"\nprogram = \"hw-gateway\"\nrate_hz = 20.0\nlock_memory = false\n\
             [[process]]\nname = \"controller\"\nprogram = \"controller\"\nrate_hz = 100.0\nlock_memory = false\ntrigger = \"state\"\nargs = [\"--step-s\", \"0.07071067811865475\"]\n\
             [[process]]\nname = \"recorder\"\nprogram = \"recorder\"\nrate_hz = 10.0\nlock_memory = false\n",
            repo("config/vessels/shuttle_tanker.toml").display(),
            repo("config/controller/shuttle_tanker.toml").display(),
            repo("config/gateway/basin.toml").display(),
            repo("config/plant/shuttle_tanker.toml").display(),
            env.display(),
        ),
    )
    .unwrap();
    let prefix = common::unique_prefix("drytwin");
    let rec = dir.join("rec");
    let mut cmd = Command::new(holdfast());
    cmd.args(["basin", "--dry-run", "--set"])
        .arg(&set)
        .arg("--ipc-prefix")
        .arg(&prefix)
        .arg("--record")
        .arg(&rec);
    let mut l = common::Watched::spawn(cmd);
    l.wait_for_line("QTM session with", Duration::from_secs(15))
        .unwrap_or_else(|| panic!("{}", l.output()));
    // Every process of the set is ready, the recorder too: a one-shot setpoint from the CLI
    // (whose publisher is gone at once) is recorded only by a recorder already attached.
    l.wait_for_line("[holdfast] running;", Duration::from_secs(60))
        .unwrap_or_else(|| panic!("{}", l.output()));
    holdfast_ok(&["thrusters", "reset", "--ipc-prefix", &prefix]);
    holdfast_ok(&["thrusters", "enable", "--ipc-prefix", &prefix]);
    holdfast_ok(&["setpoint", "--ipc-prefix", &prefix, "5", "3", "5"]);
    // About 60 s of vessel time (8.5 s in the basin at 1:50), then a gain change.
    std::thread::sleep(Duration::from_secs(8));
    holdfast_ok(&["param", "set", "pid.kp_x", "4e5", "--ipc-prefix", &prefix]);
    std::thread::sleep(Duration::from_secs(14));
    unsafe { libc::kill(l.child.id() as i32, libc::SIGTERM) };
    assert!(
        l.wait_exit(Duration::from_secs(10)).unwrap().success(),
        "{}",
        l.output()
    );
    assert!(
        l.output()
            .contains("dry run: the emulated body is the plant moved by the emulated drives"),
        "{}",
        l.output()
    );
    let recording = std::fs::read_dir(&rec)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .expect("a recording");
    let recording = recording.to_str().unwrap();
    // Every input is in the recording, the operator's one-shot setpoint included.
    let replay = holdfast_ok(&["replay", recording]);
    assert!(replay.contains("identical"), "{replay}");
    let out = dir.join("twin");
    let text = holdfast_ok(&[
        "twin",
        recording,
        "--out",
        out.to_str().unwrap(),
        "--label",
        "dry run",
    ]);
    assert!(text.contains("1 setpoints, 1 parameter changes"), "{text}");
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("comparison.json")).unwrap())
            .unwrap();
    // The stated bounds: 25 cm and 0.25° at any one time (measured here: 1–6 cm, 0.01–0.07°;
    // a wrong scale, frame or calibration is off by metres).
    assert!(
        c["max_position_difference_m"].as_f64().unwrap() < 0.25,
        "{c}"
    );
    assert!(
        c["max_heading_difference_deg"].as_f64().unwrap() < 0.25,
        "{c}"
    );
    // It was a real manoeuvre, held against the current and wind, and at 1:50.
    assert!(c["a"]["max_offset_m"].as_f64().unwrap() > 4.0, "{c}");
    assert!(c["a"]["vessel_time_s"].as_f64().unwrap() > 120.0, "{c}");
    assert_eq!(c["a"]["froude_scale"]["lambda"].as_f64(), Some(50.0), "{c}");
    assert!(c["b"]["froude_scale"].is_null(), "{c}");
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("a basin run at 1:50"), "{md}");
}
