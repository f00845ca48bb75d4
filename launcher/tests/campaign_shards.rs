//! A campaign split into shards (two processes, one folder) and merged by `holdfast report`
//! gives the metrics of one run; `--resume` makes only what is missing.

mod common;

use std::path::Path;
use std::process::Command;

use common::{holdfast, repo, temp_dir};

fn campaign(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(holdfast())
        .current_dir(repo(""))
        .args([
            "campaign",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
        ])
        .args(extra)
        .output()
        .unwrap()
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
