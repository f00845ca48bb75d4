//! `holdfast compare` on the command line: a bad `--controller` is refused, naming it, before
//! anything is written; two controllers on a two-direction campaign land in the default folder
//! `results/compare-<campaign stem>` with the report; an earlier comparison is kept unless
//! `--resume` (or `--replace`) says what to do with it.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{holdfast, repo, temp_dir};

/// `holdfast compare` on the tests' tiny campaign, run in `cwd`.
fn compare(cwd: &Path, args: &[&str]) -> Output {
    Command::new(holdfast())
        .current_dir(cwd)
        .arg("compare")
        .arg(repo("campaign/tests/data/tiny_sweep.toml"))
        .arg("--vessel")
        .arg(repo("config/vessels/shuttle_tanker.toml"))
        .arg("--plant-config")
        .arg(repo("config/plant/shuttle_tanker.toml"))
        .args(["--threads", "2"])
        .args(args)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn compare_cli_refuses_bad_choices_then_writes_the_default_folder() {
    let cwd = temp_dir("compare_cli");
    for (args, says) in [
        (
            &["--controller", "pid", "--controller", "pid.kpx=5e5"][..],
            "holdfast compare: error: --controller `pid.kpx=5e5`: pid.kpx: unknown parameter `pid.kpx`",
        ),
        (
            &["--controller", "pid", "--controller", "fast=pid.kp_x=1e99"][..],
            "holdfast compare: error: --controller `fast=pid.kp_x=1e99`: pid.kp_x:",
        ),
        (
            &["--controller", "pid"][..],
            "at least two --controller choices",
        ),
    ] {
        let o = compare(&cwd, args);
        assert!(!o.status.success(), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(says), "{args:?}: {}", text(&o));
        assert!(
            std::fs::read_dir(&cwd).unwrap().next().is_none(),
            "{args:?}: nothing is written before the choices are checked"
        );
    }

    let paper = repo("config/controller/paper_pid.toml");
    let paper = format!("paper={}", paper.display());
    let args = ["--controller", "pid", "--controller", &paper];
    let o = compare(&cwd, &args);
    assert!(o.status.success(), "{}", text(&o));
    let out = cwd.join("results/compare-tiny_sweep");
    assert!(
        text(&o).contains("report: results/compare-tiny_sweep/compare.md"),
        "{}",
        text(&o)
    );
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    for row in [
        "| pid | `pid` |",
        "| paper | `paper=",
        "| 0 | 90° | paper |",
    ] {
        assert!(md.contains(row), "missing `{row}` in\n{md}");
    }
    for f in [
        "recordings/01-pid/seed0/towards_045.0.mcap",
        "recordings/02-paper/seed0/towards_090.0.mcap",
        "compare_max_offset.svg",
        "compare_max_heading.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The same folder again: refused without --resume; with it, nothing is run again.
    let o = compare(&cwd, &args);
    assert!(
        !o.status.success() && text(&o).contains("--resume"),
        "{}",
        text(&o)
    );
    let o = compare(&cwd, &[&args[..], &["--resume"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("wall time"), "{}", text(&o));
    assert!(text(&o).contains("for 0 runs"), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&cwd);
}
