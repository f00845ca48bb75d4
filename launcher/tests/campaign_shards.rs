//! A campaign split into shards (two processes, one folder) and merged by `holdfast report`
//! gives the metrics of one run; `--resume` makes only what is missing.

mod common;

use std::path::Path;
use std::process::Command;

use common::{holdfast, repo, temp_dir};

fn campaign_command(file: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(holdfast());
    c.current_dir(repo(""))
        .args([
            "campaign",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
        ])
        .args(extra);
    c
}

fn campaign(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    campaign_command(file, out, extra).output().unwrap()
}

fn ok(o: std::process::Output) -> String {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).to_string()
}

#[test]
fn shards_merge_into_the_metrics_of_one_run() {
    let dir = temp_dir("shards");
    let file = dir.join("campaign.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"sharded\"\nscenario = \"{}\"\ncontroller_params = \"{}\"\nduration_s = 400.0\n[directions]\nfrom_deg = 0.0\nto_deg = 90.0\nstep_deg = 45.0\n",
            repo("config/scenarios/position_keeping_env1.toml").display(),
            repo("config/controller/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    let (merged, single) = (dir.join("merged"), dir.join("single"));
    for s in ["1/2", "2/2"] {
        let text = ok(campaign(&file, &merged, &["--shard", s]));
        assert!(text.contains("holdfast report"), "{text}");
    }
    let report = Command::new(holdfast())
        .current_dir(repo(""))
        .args(["report", merged.to_str().unwrap()])
        .output()
        .unwrap();
    ok(report);
    ok(campaign(&file, &single, &[]));
    let a = std::fs::read_to_string(merged.join("metrics.json")).unwrap();
    let b = std::fs::read_to_string(single.join("metrics.json")).unwrap();
    assert_eq!(a, b, "metrics of merged shards and of one run");
    // A resumed run with one recording gone makes exactly that one again, identically.
    let gone = single
        .join("recordings")
        .join(campaign::campaign::recording_name(45.0));
    let before = std::fs::read(&gone).unwrap();
    std::fs::remove_file(&gone).unwrap();
    let text = ok(campaign(&file, &single, &["--resume"]));
    assert!(text.contains("1/1 runs"), "{text}");
    assert_eq!(std::fs::read(&gone).unwrap(), before);
    // Without --resume an earlier run is refused, naming the options.
    let refused = campaign(&file, &single, &[]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--resume"));
}

/// Two processes on one shard (a job started twice): one refuses, naming the other, and every
/// recording reads back. A resumed campaign that changed is refused with what changed. A
/// recording that does not read back is set aside and made again, identically.
#[test]
fn one_writer_per_shard_one_campaign_per_folder_and_corrupt_recordings_made_again() {
    let dir = temp_dir("shard_integrity");
    let file = dir.join("campaign.toml");
    let text = |duration_s: f64| {
        format!(
            "name = \"integrity\"\nscenario = \"{}\"\ncontroller_params = \"{}\"\nduration_s = {duration_s:?}\n[directions]\nfrom_deg = 0.0\nto_deg = 45.0\nstep_deg = 45.0\n",
            repo("config/scenarios/position_keeping_env1.toml").display(),
            repo("config/controller/shuttle_tanker.toml").display()
        )
    };
    std::fs::write(&file, text(900.0)).unwrap();
    let out = dir.join("out");
    let start = |shard: &str| {
        campaign_command(&file, &out, &["--shard", shard])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (start("1/2"), start("1/2"));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let refused: Vec<_> = [&a, &b]
        .into_iter()
        .filter(|o| !o.status.success())
        .collect();
    assert_eq!(
        refused.len(),
        1,
        "exactly one of the two refuses:\n{}\n{}",
        String::from_utf8_lossy(&a.stderr),
        String::from_utf8_lossy(&b.stderr)
    );
    let why = String::from_utf8_lossy(&refused[0].stderr);
    assert!(
        why.contains("another holdfast (") && why.contains("shard 1/2"),
        "{why}"
    );
    ok(campaign(&file, &out, &["--shard", "2/2"]));
    let recordings = out.join("recordings");
    for d in [0.0, 45.0] {
        let f = recordings.join(campaign::campaign::recording_name(d));
        recorder::Recording::read(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }

    // The same folder, the campaign changed: refused, naming what changed.
    std::fs::write(&file, text(600.0)).unwrap();
    let changed = campaign(&file, &out, &["--resume"]);
    assert!(!changed.status.success());
    let why = String::from_utf8_lossy(&changed.stderr);
    assert!(
        why.contains("another campaign")
            && why.contains("its scenario")
            && why.contains("--replace"),
        "{why}"
    );

    // Back to the campaign the folder holds; one recording damaged in its middle.
    std::fs::write(&file, text(900.0)).unwrap();
    let damaged = recordings.join(campaign::campaign::recording_name(45.0));
    let whole = std::fs::read(&damaged).unwrap();
    let mut bytes = whole.clone();
    let middle = bytes.len() / 2;
    for b in &mut bytes[middle..middle + 4096] {
        *b = !*b;
    }
    std::fs::write(&damaged, &bytes).unwrap();
    let text_out = ok(campaign(&file, &out, &["--resume"]));
    assert!(
        text_out.contains("does not read back") && text_out.contains("1/1 runs"),
        "{text_out}"
    );
    assert_eq!(
        std::fs::read(&damaged).unwrap(),
        whole,
        "made again, the same bytes"
    );
    let mut aside = damaged.as_os_str().to_os_string();
    aside.push(".corrupt");
    assert_eq!(
        std::fs::read(&aside).unwrap(),
        bytes,
        "the damaged file is kept aside"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
