//! `holdfast twin`: the simulated twin of a recorded run, with a setpoint step and a live
//! parameter change in it, reproduces the run, and the comparison report says so.

mod common;

use std::process::Command;

use common::{holdfast, repo, temp_dir};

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
