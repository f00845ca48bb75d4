//! Each bench subcommand, run for about a second: its JSON parses and its figures are finite,
//! non-negative, and the distributions positive. `live` runs against real sets started by the
//! launcher, so its tests are the launcher's (launcher/tests/bench_live.rs).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

fn bench() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bench"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."));
    c
}

fn json_path(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("hf_bench_{tag}_{}.json", std::process::id()))
}

/// Walks every number: finite and ≥ 0; every object with p50/max (a distribution) has them > 0.
fn check(v: &Value, path: &str) {
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap();
            assert!(x.is_finite() && x >= 0.0, "{path} = {x}");
        }
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| check(x, &format!("{path}[{i}]"))),
        Value::Object(o) => {
            if let (Some(p50), Some(max)) = (o.get("p50"), o.get("max")) {
                assert!(
                    p50.as_f64().unwrap() > 0.0 && max.as_f64().unwrap() > 0.0,
                    "{path}: {v}"
                );
            }
            o.iter().for_each(|(k, x)| check(x, &format!("{path}.{k}")));
        }
        _ => {}
    }
}

fn run(tag: &str, args: &[&str]) -> Value {
    run_printing(tag, args, bench()).0
}

/// Runs `cmd` with `args` and `--json`: the file's figures, checked, and what it printed.
fn run_printing(tag: &str, args: &[&str], mut cmd: Command) -> (Value, String) {
    let file = json_path(tag);
    let out = cmd.args(args).arg("--json").arg(&file).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{tag}: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("p50"), "{tag} printed no table: {stdout}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let _ = std::fs::remove_file(&file);
    check(&v, tag);
    (v, stdout)
}

/// The first word after `name` on each printed line that starts with it.
fn row_keys<'a>(stdout: &'a str, name: &str) -> Vec<&'a str> {
    stdout
        .lines()
        .filter_map(|l| l.strip_prefix(name))
        .filter_map(|rest| rest.split_whitespace().next())
        .collect()
}

fn is_quad(v: &Value) -> bool {
    v.as_array().is_some_and(|a| a.len() == 4)
}

/// Two interleaved rounds, with cyclictest (when installed; CI installs rt-tests) and without
/// it (PATH without it): per-round rows and a median / spread line for every case, the JSON's
/// per-round ratios and their medians and spreads.
#[test]
fn jitter() {
    let args = ["jitter", "--rounds", "2", "--seconds", "0.2"];
    let (v, out) = run_printing("jitter", &args, bench());
    check_jitter(&v, &out, which("cyclictest"));
    let empty = std::env::temp_dir().join(format!("hf_bench_nopath_{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    let mut cmd = bench();
    cmd.env("PATH", &empty);
    let (v, out) = run_printing("jitter_no_cyclictest", &args, cmd);
    check_jitter(&v, &out, false);
}

fn check_jitter(v: &Value, out: &str, with_cyclictest: bool) {
    assert_eq!(v["rounds"], 2, "{v}");
    assert_eq!(v["round_seconds"].as_f64(), Some(0.2));
    assert!(v["goal"].as_str().unwrap().contains("±25 %"), "{v}");
    assert!(out.contains("goal: "), "{out}");
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 5);
    // The basin case runs at the bundled basin controller's rate (config/sets/basin.toml).
    let rates: Vec<f64> = results
        .iter()
        .map(|r| r["case"]["rate_hz"].as_f64().unwrap())
        .collect();
    assert!(
        rates.contains(&100.0) && rates.contains(&1000.0),
        "{rates:?}"
    );
    for r in results {
        let case = &r["case"];
        let name = format!(
            "holdfast {} @ {:.1} Hz",
            case["label"].as_str().unwrap(),
            case["rate_hz"].as_f64().unwrap()
        );
        assert_eq!(
            row_keys(out, &name),
            ["1", "2", "median", "range"],
            "{name}: {out}"
        );
        let median = out
            .lines()
            .find(|l| l.starts_with(&name) && l.contains(" median "))
            .unwrap();
        assert!(median.contains('±'), "{median}");
        let rounds = r["rounds"].as_array().unwrap();
        assert_eq!(rounds.len(), 2, "{r}");
        let spread = &r["lateness_over_rounds"];
        assert!(
            is_quad(&spread["median"]) && is_quad(&spread["spread_pct"]),
            "{r}"
        );
        if with_cyclictest {
            assert!(median.contains("goal ±25 %"), "{median}");
            assert!(
                rounds.iter().all(|x| is_quad(&x["ratio_to_cyclictest"])),
                "{r}"
            );
            let ratio = &r["ratio_over_rounds"];
            for k in ["median", "q1", "q3", "min", "max", "spread_pct"] {
                assert!(is_quad(&ratio[k]), "{k}: {r}");
            }
            assert!(r["goal_met"].is_boolean(), "{r}");
            assert!(is_quad(&r["ratio_to_cyclictest"]), "{r}");
        } else {
            assert!(rounds.iter().all(|x| x["ratio_to_cyclictest"].is_null()));
            assert!(
                r["ratio_over_rounds"].is_null() && r["goal_met"].is_null(),
                "{r}"
            );
        }
    }
    if with_cyclictest {
        let c = v["cyclictest"].as_array().unwrap();
        assert_eq!(c.len(), 2, "1 kHz and the basin rate: {v}");
        for x in c {
            assert_eq!(x["rounds"].as_array().unwrap().len(), 2, "{x}");
            // The trailing space: "-i 1000" is not a prefix of "-i 10000".
            let name = format!("cyclictest -i {} ", x["interval_us"]);
            assert_eq!(row_keys(out, &name), ["1", "2"], "{out}");
        }
        assert!(v["cyclictest_missing"].is_null());
    } else {
        assert!(v["cyclictest"].as_array().unwrap().is_empty());
        let why = v["cyclictest_missing"].as_str().unwrap();
        assert!(why.contains("apt-get install rt-tests"), "{why}");
        assert!(
            out.contains("no reference: cyclictest not runnable"),
            "{out}"
        );
    }
}

fn which(program: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {program}"))
        .stdout(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

#[test]
fn ipc() {
    let v = run("ipc", &["ipc", "--rounds", "2000"]);
    let names: Vec<_> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["transport"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names, ["iceoryx2-event", "iceoryx2-poll", "udp", "tcp"]);
    assert_eq!(
        v[0]["payload_bytes"],
        std::mem::size_of::<shared_types::VesselState>()
    );
    assert!(v[0]["pace_us"].is_null());
    // Ten interleaved passes by default, each with its ratio; their median and spread.
    for r in v.as_array().unwrap() {
        let passes = r["passes"].as_array().unwrap();
        assert_eq!(passes.len(), 10, "{r}");
        assert!(passes
            .iter()
            .all(|p| is_quad(&p["ratio_to_iceoryx2_event"])));
        let o = &r["ratio_over_passes"];
        assert!(is_quad(&o["median"]) && is_quad(&o["spread_pct"]), "{r}");
    }
    assert_eq!(v[0]["ratio_over_passes"]["median"][0].as_f64(), Some(1.0));
    // Paced: one round per 5 ms, every transport, in 4 passes (20 round trips in all).
    let (v, out) = run_printing(
        "ipc_paced",
        &["ipc", "--rounds", "20", "--pace-ms", "5", "--passes", "4"],
        bench(),
    );
    for r in v.as_array().unwrap() {
        assert_eq!(r["pace_us"].as_f64(), Some(5000.0), "{r}");
        assert_eq!(r["round_trips"].as_u64(), Some(20), "{r}");
        assert_eq!(r["passes"].as_array().unwrap().len(), 4, "{r}");
    }
    for t in ["iceoryx2-poll", "udp", "tcp"] {
        // The pooled row, then the per-pass ratios' median ± spread and range.
        assert_eq!(row_keys(&out, t), ["20", "median", "range"], "{out}");
    }
}

#[test]
fn controller() {
    let v = run("controller", &["controller", "--cycles", "2000"]);
    let rows = v.as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["allocator"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "estimator none",
            "estimator passive",
            "estimator kalman",
            "qp",
            "power-cone",
            "pseudo-inverse"
        ]
    );
    assert!(rows.iter().all(|r| r["allocation_counting"] == true));
    // No cycle allocates: the estimators, the pseudo-inverse and both QP allocators (clarabel
    // is patched to reuse its timers).
    for (i, name) in names.iter().enumerate() {
        assert_eq!(rows[i]["allocations_per_cycle_max"], 0, "{name}");
    }
}

#[test]
fn plant() {
    let v = run("plant", &["plant", "--steps", "20000"]);
    assert!(v["real_time_factor"].as_f64().unwrap() > 1.0);
    // A plant step allocates nothing (faults, gusts and the wave-phase filter included).
    assert_eq!(v["allocation_counting"], true);
    assert_eq!(v["allocations"], 0, "{v}");
}

#[test]
fn recorder() {
    let v = run("recorder", &["recorder", "--messages", "2000"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 6);
    assert_eq!(rows[0]["topic"], "vessel_state");
    for r in rows {
        assert!(r["us_per_message"].as_f64().unwrap() > 0.0, "{r}");
        // Compressed JSON: well under the text of one message (≈ 0.3–2 kB).
        let b = r["bytes_per_message"].as_f64().unwrap();
        assert!(b > 1.0 && b < 2000.0, "{r}");
    }
}

#[test]
fn campaign_and_level3_costs_are_printed_beside_their_goals() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = std::env::temp_dir().join(format!("hf_bench_campaign_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Env.1 for 60 s (10 s transient) in three directions.
    let env1 = std::fs::read_to_string(repo.join("config/scenarios/position_keeping_env1.toml"))
        .unwrap()
        .replace("duration_s = 1800.0", "duration_s = 60.0")
        .replace("transient_s = 300.0", "transient_s = 10.0");
    std::fs::write(dir.join("env1.toml"), env1).unwrap();
    let file = dir.join("short.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"short Env.1\"\nscenario = \"env1.toml\"\ncontroller_params = {:?}\nduration_s = 60.0\n[directions]\nfrom_deg = 0.0\nto_deg = 90.0\nstep_deg = 45.0\n",
            repo.join("config/controller/shuttle_tanker.toml"),
        ),
    )
    .unwrap();
    let figures = |tag: &str, args: &[&str]| -> (Value, String) {
        let json = json_path(tag);
        let out = bench()
            .args(args)
            .arg("--json")
            .arg(&json)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "{tag}: {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        check(&v, tag);
        (v, stdout)
    };
    let (c, printed) = figures(
        "campaign",
        &[
            "campaign",
            "--file",
            file.to_str().unwrap(),
            "--threads",
            "2",
        ],
    );
    assert_eq!(c["runs"], 3, "{c}");
    for k in [
        "runs_s",
        "total_s",
        "runs_unrecorded_s",
        "report_from_recordings_s",
        "recordings_mb_per_simulated_h",
    ] {
        assert!(c[k].as_f64().unwrap() > 0.0, "{k}: {c}");
    }
    assert!(c["total_s"].as_f64() >= c["runs_s"].as_f64(), "{c}");
    assert!(
        printed.contains("≤ 15") && printed.contains("≤ 10") && printed.contains("floor"),
        "{printed}"
    );
    let (l, printed) = figures("level3", &["level3", "--rows", "1", "--duration-s", "120"]);
    assert_eq!(l["runs"], 1, "{l}");
    assert!(l["cpu_s_per_simulated_h"].as_f64().unwrap() > 0.0, "{l}");
    assert!(printed.contains("≤ 2"), "{printed}");
    let _ = std::fs::remove_dir_all(&dir);
}
