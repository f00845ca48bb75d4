//! A set's recorder writing onto a disk that fills up: it stops at the first refused write,
//! naming the file and the cause, and what was written up to the last complete chunk stays
//! readable — by `holdfast export` and `replay`, and by the Python `mcap` reader (independent
//! of the Rust code). The disk is filled for real by a file-size limit on the recorder process
//! (RLIMIT_FSIZE: the kernel refuses the write that would pass it, as a full disk refuses one;
//! no privileges needed). The limit is on the recorder alone, started as the launcher starts
//! it: the other processes' shared-memory segments are files larger than the limit.

mod common;

use std::os::unix::process::CommandExt;
use std::process::Command;
use std::time::Duration;

use common::*;

#[test]
fn a_recording_cut_by_a_full_disk_is_readable_up_to_its_last_chunk() {
    shared_types::test_peers::require("mcap", "mcap");
    let dir = temp_dir("full_disk");
    let set = write_sim_set(&dir, 20.0, 10.0);
    let prefix = unique_prefix("full_disk");
    let mut sim = launch_sim_set(&set, &prefix);
    let record = dir.join("rec");
    let mut cmd = Command::new(holdfast());
    cmd.args(["proc", "recorder", "--rate-hz", "10", "--record"])
        .arg(&record)
        .arg("--set-file")
        .arg(&set)
        .env(shared_types::ipc::PREFIX_ENV, &prefix);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            // Writes past 160 kB fail with EFBIG instead of a SIGXFSZ kill, as writes to a
            // full disk fail with ENOSPC.
            let limit = libc::rlimit {
                rlim_cur: 160_000,
                rlim_max: 160_000,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0
                || libc::signal(libc::SIGXFSZ, libc::SIG_IGN) == libc::SIG_ERR
            {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut recorder = Watched::spawn(cmd);
    let status = recorder
        .wait_exit(Duration::from_secs(120))
        .expect("the recorder stops when it cannot write");
    let out = recorder.output();
    assert!(!status.success(), "{out}");
    assert!(out.contains("File too large"), "the cause is named: {out}");
    // SAFETY: signalling our own child, as Ctrl-C would.
    unsafe { libc::kill(sim.child.id() as i32, libc::SIGINT) };
    assert!(sim.wait_exit(Duration::from_secs(10)).is_some());
    let partial = std::fs::read_dir(&record)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".mcap.partial"))
        .unwrap_or_else(|| panic!("no partial recording\n{out}"));
    assert!(
        out.contains(&format!("kept as {}", partial.display())),
        "{out}"
    );

    let r = recorder::Recording::read(&partial).unwrap();
    assert!(r.states.len() > 50, "{} states", r.states.len());
    let csv = dir.join("csv");
    let exported = holdfast_ok(&[
        "export",
        partial.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(exported.contains("vessel_state.csv"), "{exported}");
    let rows = std::fs::read_to_string(csv.join("vessel_state.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, r.states.len() + 1, "a header and every state");
    let replayed = holdfast_ok(&["replay", partial.to_str().unwrap()]);
    assert!(replayed.contains("identical"), "{replayed}");
    let py = Command::new(shared_types::test_peers::python())
        .arg(repo("scripts/peers/decode_recording.py"))
        .arg(&partial)
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "the Python reader: {}",
        String::from_utf8_lossy(&py.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&py.stdout).unwrap();
    assert_eq!(
        v["topics"]["vessel_state"]["count"].as_u64().unwrap() as usize,
        r.states.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
