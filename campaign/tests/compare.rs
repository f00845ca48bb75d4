//! `holdfast compare` in the library: two controllers on a short two-direction campaign over
//! two seeds. The report puts both side by side per direction, per seed and over the seeds;
//! different seeds are different seas, the same seed is the same run; a bad controller choice
//! is refused when the comparison is set up, before anything runs (the command line's test,
//! launcher/tests/compare_cli.rs, checks that nothing is written).

use std::path::{Path, PathBuf};

use campaign::campaign::checksum;
use campaign::compare::{Compare, CompareError, ControllerChoice, HEADING_PLOT, OFFSET_PLOT};
use campaign::runner::Models;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hf_compare_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Two directions of a 60-s sea with waves and gusts (so that the seeds matter), with a
/// variant of its own (which a comparison does not use).
fn tiny_campaign() -> PathBuf {
    repo("campaign/tests/data/tiny_sweep.toml")
}

fn models() -> Models {
    Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        None,
    )
    .unwrap()
}

fn choices(args: &[&str]) -> Vec<ControllerChoice> {
    args.iter().map(|a| a.parse().unwrap()).collect()
}

#[test]
fn compare_two_controllers_over_two_seeds() {
    let dir = temp_dir("run");
    let file = tiny_campaign();
    let models = models();
    let plan = Compare::new(
        &file,
        &models,
        choices(&["pid", "pinv=algorithm.allocator=pseudo-inverse"]),
        2,
    )
    .unwrap();
    assert_eq!(plan.directions, [45.0, 90.0]);
    assert!(plan.seeds_matter());
    let out = dir.join("out");
    let (wall, made) = plan.run(&models, &out, 2, None).unwrap();
    assert_eq!(made, 2 * 2 * 2);
    let report = plan
        .report(&out, &models.vessel, Some((wall, made)), None)
        .unwrap();

    // Recordings: controller / seed / direction, none colliding.
    for (c, folder) in ["01-pid", "02-pinv"].iter().enumerate() {
        for seed in 0..2 {
            for d in [45.0, 90.0] {
                let f = plan.recording(&out, c, seed, d);
                assert_eq!(
                    f,
                    out.join(format!(
                        "recordings/{folder}/seed{seed}/{}",
                        campaign::campaign::recording_name(d)
                    ))
                );
                assert!(f.exists(), "{}", f.display());
            }
        }
    }
    assert_eq!(report.controllers.len(), 2);
    for c in &report.controllers {
        assert_eq!(c.seeds.len(), 2);
        for row in c.seeds.iter().flatten() {
            assert!(row.metrics.all_finite(), "{row:?}");
            assert!(row.metrics.samples > 400, "{row:?}");
            assert_eq!(row.metrics.sequence_gaps, 0);
        }
    }
    let (pid, pinv) = (&report.controllers[0], &report.controllers[1]);
    assert_eq!((pid.label.as_str(), pinv.label.as_str()), ("pid", "pinv"));
    assert_eq!(
        (
            pid.settings.allocator.as_str(),
            pinv.settings.allocator.as_str()
        ),
        ("qp", "pseudo-inverse")
    );
    // The campaign's own variant is replaced: its estimator override is not in force.
    assert_eq!(pid.settings.estimator, "passive");

    // Seeds: two seeds are two seas; the same seed and controller is the same run.
    for c in [pid, pinv] {
        for d in 0..2 {
            assert_ne!(c.seeds[0][d].checksum, c.seeds[1][d].checksum);
        }
    }
    assert_ne!(pid.seeds[1][0].checksum, pinv.seeds[1][0].checksum);
    let again = dir.join("again.mcap");
    let runs = plan.runs(&out);
    let run = runs
        .iter()
        .find(|r| r.recording == plan.recording(&out, 0, 1, 45.0))
        .unwrap();
    assert!(
        run.scenario.name.contains("seed +1"),
        "{}",
        run.scenario.name
    );
    campaign::runner::run_with(&models, run.params, &run.scenario, &again).unwrap();
    assert_eq!(checksum(&again).unwrap(), pid.seeds[1][0].checksum);

    // The report: both labels, every controller's spec, per-seed rows of seed 0 and 1, and
    // mean / worst / spread over the seeds.
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    println!("{md}");
    for text in [
        "# Compare: tiny",
        "Scenario `tiny sea`: 60 s of vessel time per run",
        "Seeds 0–1: seed k adds k to the waves' `seed` (1) and to the wind's `gust_seed` (5)",
        "| pid | `pid` |",
        "| pinv | `pinv=algorithm.allocator=pseudo-inverse` |",
        "algorithm.allocator = \"pseudo-inverse\"",
        "algorithm.motion_controller = \"pid\"",
        "passive / pseudo-inverse / pid",
        "| controller | max offset worst / mean (m) |",
        "`pinv` against `pid`: max offset",
        "## Per direction (mean over the 2 seeds)",
        "max offset (m): pid | max offset (m): pinv |",
        "| max offset mean (m) | max offset worst (m) | max offset spread (m) |",
        "Wall time:",
    ] {
        assert!(md.contains(text), "missing `{text}` in\n{md}");
    }
    assert!(!md.contains("campaign-own-variant"));
    for seed in 0..2 {
        for d in ["45°", "90°"] {
            for label in ["pid", "pinv"] {
                let row = format!("| {seed} | {d} | {label} | ");
                assert!(md.contains(&row), "missing per-seed row `{row}`");
            }
        }
    }
    for d in ["45°", "90°"] {
        for c in [pid, pinv] {
            let o = c.over_seeds(if d == "45°" { 0 } else { 1 }, |m| m.max_position_offset_m);
            let row = format!(
                "| {d} | {} | {:.2} | {:.2} | {:.2} |",
                c.label, o.mean, o.worst, o.spread
            );
            assert!(md.contains(&row), "missing aggregated row `{row}`");
        }
    }
    for c in [pid, pinv] {
        for seeds in &c.seeds {
            for r in seeds {
                assert!(md.contains(&format!("`{}`", r.checksum)));
            }
        }
    }
    // Polar overlays: one curve per controller, with a legend naming each.
    for plot in [OFFSET_PLOT, HEADING_PLOT] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(svg.starts_with("<svg"), "{plot}");
        assert_eq!(svg.matches(" Z\"").count(), 2, "{plot}: {svg}");
        assert!(svg.contains(">pid</text>") && svg.contains(">pinv</text>"));
        assert!(md.contains(&format!("]({plot})")));
    }

    // Resuming makes nothing again.
    assert_eq!(plan.run(&models, &out, 2, None).unwrap().1, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_refuses_bad_controller_choices_before_any_run() {
    let file = tiny_campaign();
    let models = models();
    let refused = |args: &[&str], seeds: u32| -> String {
        let choices: Vec<ControllerChoice> = match args
            .iter()
            .map(|a| a.parse())
            .collect::<Result<Vec<_>, CompareError>>()
        {
            Ok(c) => c,
            Err(e) => return e.to_string(),
        };
        Compare::new(&file, &models, choices, seeds)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = refused(&["pid", "pid.kpx=5e5"], 1);
    assert!(
        e.starts_with("--controller `pid.kpx=5e5`: pid.kpx: unknown parameter `pid.kpx`"),
        "{e}"
    );
    let e = refused(
        &["pid", "x=algorithm.allocator=pseudo-inverse,pid.kp_x=-1"],
        1,
    );
    assert!(
        e.starts_with("--controller `x=algorithm.allocator=pseudo-inverse,pid.kp_x=-1`: pid.kp_x: -1 is out of range"),
        "{e}"
    );
    let e = refused(&["pid", "no-such-controller"], 1);
    assert!(
        e.starts_with("--controller `no-such-controller`: `no-such-controller` is neither a parameter file (*.toml) nor a motion controller: `algorithm.motion_controller` must be one of pid"),
        "{e}"
    );
    let e = refused(&["pid", "missing.toml"], 1);
    assert!(
        e.starts_with("--controller `missing.toml`:") && e.contains("cannot read"),
        "{e}"
    );
    let e = refused(&["pid", "pid"], 1);
    assert!(e.contains("both labelled `pid`"), "{e}");
    let e = refused(&["pid"], 1);
    assert!(e.contains("at least two"), "{e}");
    let e = refused(&["pid", "algorithm.allocator=qp"], 0);
    assert!(e.contains("--seeds"), "{e}");
    let e = refused(&["pid", "a=b,c"], 1);
    assert!(
        e.starts_with("--controller `a=b,c`: `b,c`: expected a parameter file"),
        "{e}"
    );
    // A parameter file as a choice loads like a variant's.
    let plan = Compare::new(
        &file,
        &models,
        choices(&[
            "pid",
            &format!(
                "paper={}",
                repo("config/controller/paper_pid.toml").display()
            ),
        ]),
        1,
    )
    .unwrap();
    assert_eq!(plan.controllers[1].folder, "02-paper");
    assert_ne!(plan.controllers[0].params, plan.controllers[1].params);
}
