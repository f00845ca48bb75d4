//! A short campaign (2 directions × 120 s): recordings, metrics and plots exist, metrics are
//! finite, recordings read back without sequence gaps, and the report written from what the runs
//! kept in memory is the report regenerated from the recordings alone.

use std::path::{Path, PathBuf};

use campaign::campaign::{recording_name, report, run_sweep, Digests};
use campaign::runner::Models;
use campaign::scenario::{Scenario, Variant};
use recorder::Recording;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

/// The bundled default parameters, as a campaign without variants runs them.
fn single_variant() -> Variant {
    Variant {
        name: "default".into(),
        folder: String::new(),
        controller_params: repo("config/controller/shuttle_tanker.toml"),
        controller: Default::default(),
    }
}

#[test]
fn short_campaign_records_measures_plots_and_reports() {
    let models = Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        Some(&repo("config/controller/shuttle_tanker.toml")),
    )
    .unwrap();
    let mut scenario =
        Scenario::load(&repo("config/scenarios/position_keeping_env1.toml")).unwrap();
    scenario.duration_s = 120.0;
    scenario.transient_s = 30.0;
    let out = std::env::temp_dir().join(format!("hf_campaign_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let variant = single_variant();
    let runs = vec![(variant.clone(), models.params_for(&variant).unwrap())];
    let digests = Digests::new(&models.vessel, scenario.transient_s, true);
    let wall = run_sweep(
        &models,
        &runs,
        &scenario,
        &[45.0, 90.0],
        &out,
        2,
        campaign::shard::Shard::ALL,
        Some(&digests),
    )
    .unwrap();
    assert!(wall > 0.0);
    assert_eq!(digests.len(), 2, "both runs digested while in memory");
    let variants = report(
        &out,
        &repo("config/vessels/shuttle_tanker.toml"),
        scenario.transient_s,
        "short",
        None,
        Some(&digests),
    )
    .unwrap();
    assert_eq!(digests.len(), 0, "the report took both from memory");
    assert_eq!(variants.len(), 1);
    let rows = &variants[0].directions;
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert!(r.metrics.all_finite(), "{r:?}");
        assert!(r.metrics.samples > 800, "{r:?}");
        assert_eq!(r.metrics.sequence_gaps, 0);
        // The vessel is held: beam seas push harder than 45°.
        assert!(r.metrics.max_position_offset_m < 30.0);
    }
    assert!(
        rows[1].metrics.mean_thrust_y_kn.abs() > rows[0].metrics.mean_thrust_y_kn.abs(),
        "beam needs more sway thrust"
    );
    for f in [
        "report.md",
        "metrics.json",
        "max_offset.svg",
        "max_heading.svg",
        "mean_x.svg",
        "mean_y.svg",
        "mean_n.svg",
        "allocation_error_45.svg",
        "thrust_45.svg",
        "azimuth_45.svg",
    ] {
        let p = out.join(f);
        assert!(
            std::fs::metadata(&p)
                .map(|m| m.len() > 100)
                .unwrap_or(false),
            "{} missing or empty",
            p.display()
        );
    }
    let svg = std::fs::read_to_string(out.join("max_offset.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<path"));

    // Read a recording back: every topic complete, no sequence gaps.
    let r = Recording::read(&out.join("recordings").join(recording_name(90.0))).unwrap();
    assert_eq!(r.states.len(), 1200);
    assert_eq!(r.commands.len(), 1200);
    assert_eq!(r.telemetry.len(), 1200);
    assert_eq!(r.feedback.len(), 1200);
    assert_eq!(r.environment.len(), 1200);
    assert_eq!(r.setpoints.len(), 1);
    assert_eq!(r.total_gaps(), 0, "{:?}", r.sequence_gaps);
    assert!(r.states.iter().all(|s| s.eta.iter().all(|v| v.is_finite())));
    // A run without a file (verdict-only analyses) sees every message its file would hold.
    let memory =
        campaign::runner::run_unrecorded(&models, &runs[0].1, &scenario.towards(90.0)).unwrap();
    let messages = |r: &Recording| {
        format!(
            "{:?}",
            (
                &r.states,
                &r.commands,
                &r.telemetry,
                &r.feedback,
                &r.estimates,
                &r.environment,
                &r.cycle_inputs,
                &r.setpoints,
                &r.sequence_gaps,
                &r.metadata
            )
        )
    };
    assert_eq!(messages(&memory), messages(&r));

    // The report regenerates from the recordings alone, the same in every metric, table and
    // plot as the one written from the runs' memory.
    let outputs = [
        "metrics.json",
        "report.md",
        "max_offset.svg",
        "thrust_45.svg",
        "allocation_error_45.svg",
        "azimuth_45.svg",
        "mean_y.svg",
    ];
    let before: Vec<String> = outputs
        .iter()
        .map(|f| std::fs::read_to_string(out.join(f)).unwrap())
        .collect();
    for f in outputs {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    report(
        &out,
        &repo("config/vessels/shuttle_tanker.toml"),
        scenario.transient_s,
        "short",
        None,
        None,
    )
    .unwrap();
    for (f, was) in outputs.iter().zip(&before) {
        assert_eq!(&std::fs::read_to_string(out.join(f)).unwrap(), was, "{f}");
    }
    assert!(before[1].contains("| 90° |"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_scenario_files_name_the_key() {
    let dir = std::env::temp_dir().join(format!("hf_scn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("s.toml");
    std::fs::write(&f, "name = \"x\"\nduration_s = 100.0\n[environment.waves]\nhs_m = 1.5\ntp_s = 8.0\ndirection_deg = 0.0\nheight = 3\n").unwrap();
    let e = Scenario::load(&f).unwrap_err();
    assert_eq!(e.key, "environment.waves.height", "{e}");
    std::fs::write(&f, "name = \"x\"\nduration_s = -1.0\n").unwrap();
    assert_eq!(Scenario::load(&f).unwrap_err().key, "duration_s");
    std::fs::write(&f, "name = \"x\"\nduration_s = 100.0\ntransient_s = 0.0\n[[setpoint]]\nat_s = 50.0\nx_m = 0.0\ny_m = 0.0\npsi_deg = 0.0\n[[setpoint]]\nat_s = 10.0\nx_m = 0.0\ny_m = 0.0\npsi_deg = 0.0\n").unwrap();
    assert_eq!(Scenario::load(&f).unwrap_err().key, "setpoint[1].at_s");
}

#[test]
fn box_manoeuvre_tracks_the_corners() {
    let models = Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        Some(&repo("config/controller/shuttle_tanker.toml")),
    )
    .unwrap();
    let scenario = Scenario::load(&repo("config/scenarios/box_manoeuvre.toml")).unwrap();
    let out = std::env::temp_dir().join(format!("hf_box_{}", std::process::id()));
    std::fs::create_dir_all(out.join("recordings")).unwrap();
    let file = out.join("recordings").join(recording_name(0.0));
    let kept = campaign::runner::run_kept(&models, &models.params, &scenario, &file).unwrap();
    let r = Recording::read(&file).unwrap();
    // What the run kept in memory is what its file reads back, message for message.
    assert_eq!(format!("{kept:?}"), format!("{r:?}"));
    // At the end of each dwell the vessel is at its corner and heading.
    for corner in &scenario.setpoints[1..] {
        let t_end = corner.at_s + 590.0;
        let (t, s) = r
            .telemetry
            .iter()
            .zip(&r.states)
            .find(|(t, _)| t.header.vessel_time_s >= t_end.min(scenario.duration_s - 1.0))
            .unwrap();
        let off = (s.eta[0] - corner.x_m).hypot(s.eta[1] - corner.y_m);
        let dpsi = shared_types::frames::angle_difference(s.eta[5], corner.psi_deg.to_radians())
            .to_degrees();
        // The paper's box result: heading within 5° throughout; position settled at the corner.
        assert!(
            off < 2.0 && dpsi.abs() < 5.0,
            "corner {corner:?}: offset {off:.2} m, heading {dpsi:.2}° at {}",
            t.header.vessel_time_s
        );
    }
    let m = campaign::metrics::compute(&r, 0.0, &[246e3, 275e3, 275e3, 480e3]);
    println!(
        "box: max tracking error {:.2} m, max offset from the setpoint {:.2} m",
        m.max_tracking_error_m, m.max_position_offset_m
    );
    // The paper: within 1 m while travelling, 5–10 m when the motion switches.
    assert!(m.max_tracking_error_m < 10.0, "{m:?}");
    let b = campaign::metrics::manoeuvre(&r, 120.0);
    println!("box: {b:?}");
    // Sanity bounds that catch a broken pipeline; how they compare with the paper (< 1 m while
    // travelling, 5–10 m at switches, < 5° heading) is what the report shows.
    assert!(
        b.max_heading_error_deg < 20.0
            && b.max_error_at_switches_m < 15.0
            && b.max_error_while_travelling_m < 10.0,
        "{b:?}"
    );
    // The report draws the trajectory and puts the box numbers beside the paper's, the same
    // from the run's memory as from its file.
    let digests = Digests::new(&models.vessel, 0.0, true);
    digests.add(&file, kept).unwrap();
    let vessel = repo("config/vessels/shuttle_tanker.toml");
    report(&out, &vessel, 0.0, "box", None, Some(&digests)).unwrap();
    let written = [
        "report.md",
        "trajectory_000.0.svg",
        "manoeuvre_errors_000.0.svg",
    ]
    .map(|f| std::fs::read_to_string(out.join(f)).unwrap());
    report(&out, &vessel, 0.0, "box", None, None).unwrap();
    let reread = [
        "report.md",
        "trajectory_000.0.svg",
        "manoeuvre_errors_000.0.svg",
    ]
    .map(|f| std::fs::read_to_string(out.join(f)).unwrap());
    assert_eq!(written, reread);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("box: position error at switches") && md.contains("trajectory_000.0.svg"),
        "{md}"
    );
    // The distance to a setpoint that steps 50 m is not called an offset.
    assert!(
        md.contains("| direction | max distance to setpoint, its steps included (m) |")
            && !md.contains("max offset")
            && !md.contains("largest position offset"),
        "{md}"
    );
    assert!(
        std::fs::metadata(out.join("trajectory_000.0.svg"))
            .unwrap()
            .len()
            > 1000
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_thruster_lost_at_600_s_gives_zero_thrust_after_it() {
    let models = Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        Some(&repo("config/controller/shuttle_tanker.toml")),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("hf_fault_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "name = \"T3 lost\"\nduration_s = 900.0\ntransient_s = 0.0\n\
         [environment.current]\nspeed_m_s = 0.5\ndirection_deg = 90.0\n\
         [[environment.thruster_fault]]\nat_s = 600.0\nthruster = 3\nkind = \"lost\"\n",
    )
    .unwrap();
    let scenario = Scenario::load(&file).unwrap();
    let rec = dir.join(recording_name(90.0));
    campaign::runner::run(&models, &scenario, &rec).unwrap();
    let r = Recording::read(&rec).unwrap();
    let t3 = |lo: f64, hi: f64| {
        r.feedback
            .iter()
            .filter(|f| f.header.vessel_time_s > lo && f.header.vessel_time_s < hi)
            .map(|f| f.thrust_n[2].abs())
            .fold(0.0, f64::max)
    };
    assert!(
        t3(300.0, 599.0) > 20e3,
        "T3 works against the beam current before: {}",
        t3(300.0, 599.0)
    );
    assert_eq!(t3(600.1, 900.0), 0.0, "T3 gives nothing once lost");
    let flagged = r
        .feedback
        .iter()
        .filter(|f| f.flags & shared_types::feedback_flags::THRUSTER_FAULT != 0);
    assert!(flagged.clone().all(|f| f.header.vessel_time_s >= 600.0));
    assert!(flagged.count() > 2900);
    // The feedback names T3 and the controller deselects it: from the next cycle every
    // command says so, and within 275 kN / 27.5 kN/s = 10 s it asks T3 for nothing.
    for f in flagged_t3(&r) {
        assert!(f >= 600.0, "T3 reported failed at {f} s");
    }
    for c in &r.commands {
        let t = c.header.vessel_time_s;
        let deselected = shared_types::command_flags::deselected_thrusters(c.flags) == 1 << 2;
        assert_eq!(deselected, t > 600.05, "at {t} s: flags {:#x}", c.flags);
        if t > 611.0 {
            assert!(
                c.thrust_n[2].abs() < 1.0,
                "at {t} s T3 asked {} N",
                c.thrust_n[2]
            );
        }
    }
    let alarmed = r
        .telemetry
        .iter()
        .filter(|m| m.alarms & controller::dp::alarm::THRUSTER_DESELECTED != 0);
    assert!(alarmed.clone().all(|m| m.header.vessel_time_s > 600.0));
    assert!(alarmed.count() > 2900);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Vessel times of the feedback that names T3 failed.
fn flagged_t3(r: &Recording) -> Vec<f64> {
    r.feedback
        .iter()
        .filter(|f| shared_types::feedback_flags::faulted_thrusters(f.flags) == 1 << 2)
        .map(|f| f.header.vessel_time_s)
        .collect()
}
