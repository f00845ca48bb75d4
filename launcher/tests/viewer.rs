//! What the viewers show, checked with the viewers' own code: `scripts/peers/viewer-check`
//! runs Lichtblick's channel parser, message-path parser and path validation (vendored verbatim,
//! see its PROVENANCE.md) on a sim set's recording, on the same set live through
//! `holdfast console` (connected under Lichtblick's subprotocol name, `foxglove.websocket.v1`),
//! and on a campaign's recording. Every channel parses and every message decodes (none dropped),
//! every message path of the committed layout resolves, and Foxglove's well-known types match
//! the official schemas of `@foxglove/schemas`.

mod common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;

const OFFICIAL: [&str; 3] = [
    "foxglove.FrameTransform",
    "foxglove.SceneUpdate",
    "foxglove.Log",
];

/// Runs the checker with `args` (plus the layout and the official schemas); returns its report
/// after asserting that every check passed.
fn viewer_check(args: &[&str]) -> serde_json::Value {
    let peer = repo("scripts/peers/viewer-check");
    shared_types::test_peers::require_node_peer(&peer, "@mcap/core");
    let layout = repo("docs/foxglove/holdfast.json");
    let mut cmd = Command::new(shared_types::test_peers::node());
    cmd.arg(peer.join("check.mjs"))
        .args(args)
        .arg("--layout")
        .arg(&layout);
    for name in OFFICIAL {
        cmd.args(["--expect-official", name]);
    }
    let out = cmd
        .current_dir(&peer)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "viewer-check printed no report ({e}): {}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert!(
        out.status.success() && report["ok"] == true,
        "the viewer's code refused something: {:#}",
        report["failures"]
    );
    report
}

/// The topics of the report's only source, each asserted parsed with at least one message
/// decoded.
fn decoded_topics(report: &serde_json::Value) -> Vec<String> {
    let sources = report["sources"].as_array().unwrap();
    assert_eq!(sources.len(), 1);
    let mut topics = Vec::new();
    for c in sources[0]["channels"].as_array().unwrap() {
        let topic = c["topic"].as_str().unwrap().to_string();
        assert_eq!(c["parsed"], true, "{topic}: {c:#}");
        assert!(c["decoded"].as_u64().unwrap() > 0, "{topic}: {c:#}");
        topics.push(topic);
    }
    topics.sort();
    topics
}

fn assert_has(topics: &[String], wanted: &[&str]) {
    for w in wanted {
        assert!(topics.iter().any(|t| t == w), "no `{w}` in {topics:?}");
    }
}

/// What every recording and the console carry for the layout: the set's topics and the views.
const SHOWN: [&str; 10] = [
    "vessel_state",
    "thrust_command",
    "thruster_feedback",
    "controller_telemetry",
    "state_estimate",
    "tf",
    "scene",
    "scene_track",
    "station_keeping_error",
    "alarms",
];

#[test]
fn a_recorded_sim_set_and_its_live_console_are_whole_in_the_viewer() {
    let dir = temp_dir("viewer");
    let prefix = unique_prefix("viewer");
    let (mut set, record) = launch_recorded_sim_set(&dir, &prefix);
    let (mut console, port) = start_console(&prefix);

    // Live, as Lichtblick connects: its subprotocol name, no retry under another. The alarm
    // log speaks only when an alarm latches or clears (its first entry went out before the
    // viewer subscribed); the console's live alarms are its statuses.
    let live = viewer_check(&[
        "--ws",
        &format!("ws://127.0.0.1:{port}"),
        "--fallback-subprotocol",
        "",
        "--allow-silent",
        "alarms",
        "--timeout-s",
        "20",
    ]);
    assert_eq!(
        live["sources"][0]["subprotocol_used"], "foxglove.websocket.v1",
        "{live:#}"
    );
    let sources = live["sources"][0]["channels"].as_array().unwrap();
    for c in sources {
        assert_eq!(c["parsed"], true, "{c:#}");
    }
    let live_topics: Vec<&str> = sources
        .iter()
        .map(|c| c["topic"].as_str().unwrap())
        .collect();
    for w in SHOWN {
        assert!(
            live_topics.contains(&w),
            "live: no `{w}` in {live_topics:?}"
        );
    }

    // SAFETY: signalling our own children, as Ctrl-C would.
    unsafe { libc::kill(console.child.id() as i32, libc::SIGINT) };
    assert!(console.wait_exit(Duration::from_secs(10)).is_some());
    unsafe { libc::kill(-(set.child.id() as i32), libc::SIGINT) };
    assert!(
        set.wait_exit(Duration::from_secs(10))
            .is_some_and(|s| s.success()),
        "{}",
        set.output()
    );

    // The file: everything shown live is in it, alarms included.
    let file = recording_in(&record);
    let recorded = viewer_check(&["--mcap", file.to_str().unwrap()]);
    assert_has(&decoded_topics(&recorded), &SHOWN);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_campaign_recording_is_whole_in_the_viewer() {
    let dir = temp_dir("viewer_campaign");
    let scenario = dir.join("scenario.toml");
    std::fs::write(
        &scenario,
        "name = \"viewer\"\nduration_s = 60.0\ntransient_s = 0.0\n\
         [environment.waves]\nhs_m = 2.0\ntp_s = 9.0\ngamma = 3.3\ndirection_deg = 0.0\nseed = 5\ncomponents = 50\n\
         [environment.wind]\nspeed_m_s = 8.0\ndirection_deg = 0.0\n\
         [[setpoint]]\nat_s = 10.0\nx_m = 3.0\ny_m = -2.0\npsi_deg = 5.0\n",
    )
    .unwrap();
    let campaign = dir.join("campaign.toml");
    std::fs::write(
        &campaign,
        format!(
            "name = \"viewer\"\nscenario = \"{}\"\ncontroller_params = \"{}\"\nduration_s = 60.0\n\
             [directions]\nfrom_deg = 45.0\nto_deg = 45.0\nstep_deg = 15.0\n\
             [[variant]]\nname = \"default\"\n",
            scenario.display(),
            repo("config/controller/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    holdfast_ok(&[
        "campaign",
        campaign.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--vessel",
        repo("config/vessels/shuttle_tanker.toml").to_str().unwrap(),
        "--plant-config",
        repo("config/plant/shuttle_tanker.toml").to_str().unwrap(),
    ]);
    let file = recording_in(&out.join("recordings").join("01-default"));
    let report = viewer_check(&["--mcap", file.to_str().unwrap()]);
    let topics = decoded_topics(&report);
    assert_has(&topics, &SHOWN);
    assert_has(&topics, &["setpoint", "environment_truth"]);
    let _ = std::fs::remove_dir_all(&dir);
}
