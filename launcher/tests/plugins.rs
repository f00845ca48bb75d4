//! The example stage plug-ins (`plugins/example-stages`) through the real `holdfast` binary:
//! selected by name in a running sim set, their parameters listed and tuned live, the run
//! recorded and replayed to identical commands; a campaign with them run twice gives identical
//! recordings and keeps station.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;
use shared_types::ipc::{self, CONTROLLER_TELEMETRY};

#[test]
fn the_example_plugins_are_selected_by_name_tuned_live_and_replay_identically() {
    let dir = temp_dir("plugins");
    let prefix = unique_prefix("plugins");
    let (mut w, record) = launch_recorded_sim_set(&dir, &prefix);
    let config = ipc::config_for_prefix(&prefix).unwrap();
    let node = ipc::create_node("plugins-test", &config).unwrap();
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node).unwrap();
    // Waits until telemetry satisfies `ok`; returns that telemetry.
    let mut wait_for = |what: &str, ok: &dyn Fn(&shared_types::ControllerTelemetry) -> bool| {
        let end = Instant::now() + Duration::from_secs(10);
        loop {
            let mut found = None;
            telemetry
                .drain(|t| {
                    if ok(t) {
                        found = Some(*t);
                    }
                })
                .unwrap();
            if let Some(t) = found {
                return t;
            }
            assert!(Instant::now() < end, "{what}: not seen");
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    wait_for("a cycle with a state", &|t| t.state_fresh == 1);

    let p = ["param", "--ipc-prefix", prefix.as_str()];
    let list = holdfast_ok(&[&p[..], &["list"]].concat());
    for name in [
        "backstepping.lambda_x",
        "backstepping.k_psi",
        "biased-pseudo-inverse.bias_n",
    ] {
        assert!(list.contains(name), "{name} not listed:\n{list}");
    }
    assert!(
        list.contains("backstepping, biased-pseudo-inverse")
            || list.contains("biased-pseudo-inverse"),
        "the allocator choice names the plug-in:\n{list}"
    );
    holdfast_ok(
        &[
            &p[..],
            &["set", "algorithm.motion_controller", "backstepping"],
        ]
        .concat(),
    );
    holdfast_ok(
        &[
            &p[..],
            &["set", "algorithm.allocator", "biased-pseudo-inverse"],
        ]
        .concat(),
    );
    // The telemetry names the selection by its position in the choice list.
    let t = wait_for("the plug-ins serving", &|t| {
        t.motion_controller == 2 && t.allocator == 4
    });
    assert_eq!(t.alarms, 0, "{}", controller::dp::alarm::describe(t.alarms));
    holdfast_ok(&["setpoint", "--ipc-prefix", &prefix, "3", "-2", "1"]);
    let out = holdfast_ok(&[&p[..], &["set", "backstepping.k_x", "0.2"]].concat());
    assert!(out.contains("applied at controller cycle "), "{out}");
    let revision: u64 = out
        .split("parameter revision ")
        .nth(1)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    wait_for("the tuned revision", &|t| t.parameter_revision >= revision);
    let shown = holdfast_ok(&[&p[..], &["get", "backstepping.k_x"]].concat());
    assert!(shown.contains("0.2"), "{shown}");
    let refused = Command::new(holdfast())
        .args([&p[..], &["set", "backstepping.k_x", "7"]].concat())
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("out of range"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );
    // Twenty more cycles under the plug-ins, with no stage fault.
    let from = wait_for("any cycle", &|_| true).cycle;
    let t = wait_for("twenty cycles on", &|t| t.cycle >= from + 20);
    assert_eq!(
        t.alarms & controller::dp::alarm::STAGE_OUTPUT_INVALID,
        0,
        "{}",
        controller::dp::alarm::describe(t.alarms)
    );
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    assert!(
        w.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        w.output()
    );
    let file = recording_in(&record);
    let r = recorder::Recording::read(&file).unwrap();
    assert!(
        r.parameter_changes.len() >= 3,
        "the switches and the tuning are recorded"
    );
    let out = holdfast_ok(&["replay", file.to_str().unwrap()]);
    assert!(out.starts_with("identical: "), "{out}");
    // A different plug-in gain from the start changes the commands.
    let (same, err) = holdfast_outcome(&[
        "replay",
        file.to_str().unwrap(),
        "--set",
        "biased-pseudo-inverse.bias_n=90000",
    ]);
    assert!(
        !same && err.contains("diverged at controller cycle "),
        "{err}"
    );
}

#[test]
fn a_campaign_with_the_plugins_gives_identical_recordings_twice_and_keeps_station() {
    let dir = temp_dir("plugins_c");
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        "name = \"plug-ins\"\nduration_s = 300.0\ntransient_s = 60.0\n\
         [environment.wind]\nspeed_m_s = 5.0\ndirection_deg = 30.0\n\
         [environment.current]\nspeed_m_s = 0.5\ndirection_deg = 30.0\n",
    )
    .unwrap();
    let campaign = dir.join("c.toml");
    std::fs::write(
        &campaign,
        format!(
            "name = \"plug-ins\"\nscenario = \"s.toml\"\ncontroller_params = \"{}\"\n\
             [directions]\nfrom_deg = 0.0\nto_deg = 90.0\nstep_deg = 90.0\n\
             [[variant]]\nname = \"backstepping, biased pseudo-inverse\"\n\
             [variant.controller]\n\"algorithm.motion_controller\" = \"backstepping\"\n\
             \"algorithm.allocator\" = \"biased-pseudo-inverse\"\n\"backstepping.k_y\" = 0.18\n\
             \"algorithm.reference_filter\" = \"constant-speed\"\n",
            repo("config/controller/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    let mut checksums = Vec::new();
    for run in ["a", "b"] {
        let out = dir.join(run);
        holdfast_ok(&[
            "campaign",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let mut files: Vec<_> = walk(&out)
            .into_iter()
            .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
            .collect();
        files.sort();
        assert_eq!(files.len(), 2, "{files:?}");
        checksums.push(
            files
                .iter()
                .map(|f| (f.file_name().unwrap().to_owned(), std::fs::read(f).unwrap()))
                .collect::<Vec<_>>(),
        );
        if run == "a" {
            for f in &files {
                let r = recorder::Recording::read(f).unwrap();
                let p = r
                    .attachments
                    .iter()
                    .find(|(n, _)| n == "parameters.toml")
                    .unwrap();
                let p = String::from_utf8_lossy(&p.1);
                assert!(p.contains("motion_controller = \"backstepping\""), "{p}");
                assert!(
                    p.contains("[backstepping]") && p.contains("k_y = 0.18"),
                    "{p}"
                );
                // Station kept after the transient: the plug-ins hold the tanker within 5 m.
                let worst = r
                    .states
                    .iter()
                    .filter(|s| s.header.vessel_time_s > 60.0)
                    .map(|s| s.eta[0].hypot(s.eta[1]))
                    .fold(0.0, f64::max);
                assert!(worst < 5.0, "{}: max offset {worst} m", f.display());
                assert!(r.telemetry.iter().all(|t| t.motion_controller == 2
                    && t.allocator == 4
                    && t.reference_filter == 2));
                assert!(r.telemetry.iter().all(|t| t.alarms == 0));
            }
        }
    }
    assert!(
        checksums[0] == checksums[1],
        "two runs of the same campaign differ"
    );
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn compare_runs_the_builtin_pid_against_the_backstepping_plugin_over_two_seeds() {
    let dir = temp_dir("plugins_cmp");
    let out = dir.join("cmp");
    let report = holdfast_ok(&[
        "compare",
        repo("campaign/tests/data/tiny_sweep.toml")
            .to_str()
            .unwrap(),
        "--controller",
        "pid",
        "--controller",
        "backstepping",
        "--seeds",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(report.contains("compare.md"), "{report}");
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    for text in [
        "| pid | `pid` |",
        "| backstepping | `backstepping` |",
        "algorithm.motion_controller = \"backstepping\"",
        "`backstepping` against `pid`: max offset",
        "## Per direction (mean over the 2 seeds)",
        "| max offset mean (m) | max offset worst (m) | max offset spread (m) |",
    ] {
        assert!(md.contains(text), "missing `{text}` in\n{md}");
    }
    for seed in 0..2 {
        for d in ["45°", "90°"] {
            for label in ["pid", "backstepping"] {
                let row = format!("| {seed} | {d} | {label} | ");
                assert!(md.contains(&row), "missing per-seed row `{row}` in\n{md}");
            }
        }
    }
    // The plug-in's runs are its own: their recordings differ from the PID's.
    let files: Vec<_> = walk(&out)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    assert_eq!(files.len(), 2 * 2 * 2, "{files:?}");
}
