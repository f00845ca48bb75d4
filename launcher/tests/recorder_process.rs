//! The recorder process in a running set: `holdfast sim --record DIR` leaves complete MCAP
//! files with every topic, wall-clock log times and the set's files attached; files rotate by
//! size; without `--record` nothing is recorded.

mod common;

use std::os::unix::process::CommandExt;
use std::process::Command;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use common::*;

fn set_with_recorder(tag: &str, rotate_mb: &str) -> std::path::PathBuf {
    let dir = temp_dir(tag);
    let set = write_sim_set(&dir, 20.0, 10.0);
    let mut text = std::fs::read_to_string(&set).unwrap();
    text += &format!(
        "[[process]]\nname = \"recorder\"\nprogram = \"recorder\"\nrate_hz = 10.0\nlock_memory = false\nargs = [\"--rotate-mb\", \"{rotate_mb}\"]\n"
    );
    std::fs::write(&set, text).unwrap();
    set
}

fn run_for(
    set: &std::path::Path,
    prefix: &str,
    record: Option<&std::path::Path>,
    secs: f64,
) -> String {
    let mut cmd = Command::new(holdfast());
    cmd.arg("sim")
        .arg("--set")
        .arg(set)
        .arg("--ipc-prefix")
        .arg(prefix);
    if let Some(r) = record {
        cmd.arg("--record").arg(r);
    }
    cmd.process_group(0);
    let mut w = Watched::spawn(cmd);
    w.wait_for_line("started controller", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", w.output()));
    std::thread::sleep(Duration::from_secs_f64(secs));
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    let status = w.wait_exit(Duration::from_secs(5)).expect("the set stops");
    let out = w.output();
    assert!(status.success(), "{out}");
    assert!(leftover_files(prefix).is_empty());
    out
}

fn mcap_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_recorded_sim_set_leaves_complete_files_with_every_topic() {
    let set = set_with_recorder("rec", "512");
    let record = temp_dir("rec_out");
    let before_ns = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64;
    let out = run_for(&set, &unique_prefix("rec"), Some(&record), 3.0);
    assert!(out.contains("[recorder] recording every topic to"), "{out}");
    assert!(out.contains("[recorder] loop summary:"), "{out}");
    let files = mcap_files(&record);
    assert_eq!(files.len(), 1, "{files:?}\n{out}");
    assert!(
        files[0].extension().unwrap() == "mcap",
        "no .partial left: {files:?}"
    );
    let r = recorder::Recording::read(&files[0]).unwrap();
    // About 3 s of a 20 Hz plant and a 10 Hz controller (start-up takes some of it).
    assert!(r.states.len() >= 30, "{} states", r.states.len());
    assert!(r.commands.len() >= 15 && r.telemetry.len() >= 15 && r.estimates.len() >= 15);
    assert!(!r.feedback.is_empty() && !r.environment.is_empty());
    assert!(!r.loop_health.is_empty(), "loop health recorded");
    assert_eq!(
        r.sequence_gaps["vessel_state"], 0,
        "nothing lost: {:?}",
        r.sequence_gaps
    );
    assert_eq!(
        r.sequence_gaps["thrust_command"], 0,
        "{:?}",
        r.sequence_gaps
    );
    assert_eq!(r.metadata["set"], "test-sim");
    assert!(r.metadata["log_time"].starts_with("wall clock"));
    assert!(r.attachments.iter().any(|(n, _)| n.ends_with("set.toml")));
    assert!(r
        .attachments
        .iter()
        .any(|(n, _)| n.ends_with("shuttle_tanker.toml")));
    // Log times are the wall clock of the run, not 1970 and not vessel time.
    let bytes = std::fs::read(&files[0]).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.unwrap();
    let after_ns = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64;
    assert!(stats.message_start_time >= before_ns && stats.message_end_time <= after_ns);
}

#[test]
fn files_rotate_by_size_and_nothing_is_recorded_without_record() {
    let set = set_with_recorder("rot", "0.02");
    let record = temp_dir("rot_out");
    let out = run_for(&set, &unique_prefix("rot"), Some(&record), 4.0);
    let files = mcap_files(&record);
    assert!(files.len() >= 2, "20 kB files rotate: {files:?}\n{out}");
    let mut states = 0;
    let mut seqs = Vec::new();
    for f in &files {
        assert_eq!(f.extension().unwrap(), "mcap", "{f:?}");
        let r = recorder::Recording::read(f).unwrap();
        states += r.states.len();
        seqs.extend(r.states.iter().map(|s| s.header.seq));
    }
    // Consecutive across files: rotation loses nothing.
    assert!(seqs.windows(2).all(|w| w[1] == w[0] + 1), "{seqs:?}");
    assert!(states >= 40);
    let unrecorded = temp_dir("norec");
    let out = run_for(&set, &unique_prefix("norec"), None, 1.0);
    assert!(
        out.contains("recorder not started: nothing is recorded without --record DIR"),
        "{out}"
    );
    assert!(mcap_files(&unrecorded).is_empty());
}
