//! `holdfast capability` as a user runs it: Level 2 (beside Level 1) with its consequence
//! analysis, and a reduced Level 3 whose two shards, run as two processes into one folder and
//! merged by `holdfast report`, give exactly the report of one run — and a rerun resumes.

mod common;

use std::path::Path;
use std::process::Command;

use common::{holdfast, repo, temp_dir};

fn capability(args: &[&str]) -> Command {
    let mut c = Command::new(holdfast());
    c.current_dir(repo("")).arg("capability").args(args);
    c
}

fn ok(mut c: Command) -> String {
    let out = c.output().expect("holdfast runs");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

#[test]
fn level2_reports_both_levels_and_the_consequences() {
    let out = temp_dir("cap2");
    let text = ok(capability(&[
        "--level",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("capability.json")).unwrap())
            .unwrap();
    let levels = json["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    for (l, level) in levels.iter().enumerate() {
        let n = &level["notation"];
        let printed = format!(
            "DP capability-L{}({}, {}, {}, {})",
            l + 1,
            n["a"],
            n["b"],
            n["c"],
            n["d"]
        );
        assert!(text.contains(&printed), "{printed} in {text}");
        for plot in ["numbers", "wind"] {
            let svg =
                std::fs::read_to_string(out.join(format!("level{}_{plot}.svg", l + 1))).unwrap();
            assert!(
                svg.contains("combined WCSF") && svg.contains("intact"),
                "{plot}"
            );
        }
    }
    let md = std::fs::read_to_string(out.join("capability.md")).unwrap();
    for section in [
        "## Level 1:",
        "## Level 2:",
        "## Level 1 beside Level 2",
        "## Consequence analysis",
        "Forbidden zones",
    ] {
        assert!(md.contains(section), "{section}");
    }
    let c = &json["consequences"]["cases"];
    assert_eq!(c.as_array().unwrap().len(), 5);
}

fn level3(out: &Path, extra: &[&str]) -> Command {
    use std::process::Stdio;
    let mut args = vec![
        "--level",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--directions",
        "0,90,180,270",
        "--max-number",
        "3",
        "--seeds",
        "1",
        "--duration-s",
        "600",
        "--cases",
        "intact,loss of T3 aft azimuth",
    ];
    args.extend_from_slice(extra);
    let mut c = capability(&args);
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    c
}

#[test]
fn level3_shards_merge_into_the_report_of_one_run_and_a_rerun_resumes() {
    let (merged, single) = (temp_dir("cap3m"), temp_dir("cap3s"));
    // Two shards at once, as two processes sharing the folder; the second keeps only the
    // verdicts of its runs, as a full-size analysis would.
    let shards: Vec<_> = [
        vec!["--shard", "1/2"],
        vec!["--shard", "2/2", "--verdicts-only"],
    ]
    .iter()
    .map(|s| {
        level3(&merged, &[s.as_slice(), &["--threads", "1"]].concat())
            .spawn()
            .unwrap()
    })
    .map(|c| c.wait_with_output())
    .collect();
    for s in shards {
        let s = s.unwrap();
        assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
        assert!(String::from_utf8_lossy(&s.stdout).contains("holdfast report"));
    }
    assert!(
        !merged.join("capability.md").exists(),
        "a shard alone writes no report"
    );
    // Tracks alternate between the shards: intact from 90° is shard 2's (verdict only).
    let t3 = merged.join("recordings/intact/from_090.0");
    assert!(t3.join("bf01_seed1.verdict.json").exists() && !t3.join("bf01_seed1.mcap").exists());
    let t0 = merged.join("recordings/intact/from_000.0");
    assert!(t0.join("bf01_seed1.verdict.json").exists() && t0.join("bf01_seed1.mcap").exists());
    let mut report = Command::new(holdfast());
    report
        .current_dir(repo(""))
        .args(["report", merged.to_str().unwrap()]);
    let merged_text = ok(report);
    let single_text = ok(level3(&single, &["--threads", "2"]));
    let notation = single_text
        .lines()
        .find(|l| l.starts_with("DP capability-L3("))
        .expect("notation");
    assert!(
        merged_text.contains(notation),
        "{merged_text} vs {notation}"
    );
    for file in ["capability.json", "level3_numbers.svg", "level3_wind.svg"] {
        let a = std::fs::read(merged.join(file)).unwrap();
        let b = std::fs::read(single.join(file)).unwrap();
        assert!(
            a == b,
            "{file} differs between the merged shards and one run"
        );
    }
    // Only the cost line (wall time of each) differs in the Markdown.
    let strip = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p.join("capability.md"))
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with("Cost:"))
            .map(String::from)
            .collect()
    };
    assert_eq!(strip(&merged), strip(&single));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(single.join("capability.json")).unwrap())
            .unwrap();
    let tracks = json["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), 8);
    // Head seas hold every row tried, intact; losing T3 (the only side force aft) loses beam seas.
    let find = |case: &str, d: f64| {
        tracks
            .iter()
            .find(|t| t["case"] == case && t["direction_deg"] == d)
            .unwrap()
    };
    assert_eq!(find("intact", 0.0)["number"], 3);
    assert!(
        find("loss of T3 aft azimuth", 90.0)["number"]
            .as_u64()
            .unwrap()
            < find("intact", 90.0)["number"].as_u64().unwrap()
    );
    // A rerun makes nothing: every run is already recorded.
    let again = ok(level3(&single, &["--threads", "2"]));
    assert!(again.contains("0 runs made"), "{again}");
    // Another plan into the same folder is refused, naming the way out.
    let mut other = level3(&single, &["--transient-s", "200"]);
    let o = other.output().unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("different plan"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_capability_arguments_are_refused_naming_the_argument() {
    let out = temp_dir("capbad");
    for (args, says) in [
        (vec!["--level", "1", "--directions", "0,90"], "--directions"),
        (vec!["--level", "3", "--lf-cutoff-hz", "0.01"], "0.04"),
        (
            vec!["--level", "3", "--cases", "intact,loss of T9"],
            "loss of T9",
        ),
        (vec!["--level", "3", "--duration-s", "200"], "--duration-s"),
        (vec!["--level", "4"], "--level"),
    ] {
        let mut c = capability(&[args.as_slice(), &["--out", out.to_str().unwrap()]].concat());
        let o = c.output().unwrap();
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(!out.join("recordings").exists(), "nothing was run");
}
