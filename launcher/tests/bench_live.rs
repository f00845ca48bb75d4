//! `holdfast bench live` against real sets: a sim set and a closed-loop basin dry run, each
//! measured for two seconds once its loops publish. Its JSON parses, every loop is listed with
//! its cycles and allocation count, and each stage of the chain has figures.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::*;
use serde_json::Value;

/// Runs `holdfast bench live` with `args` and `--json`: the file's figures.
fn bench_live(tag: &str, args: &[&str]) -> Value {
    let file = std::env::temp_dir().join(format!("hft_bench_{tag}_{}.json", std::process::id()));
    let out = Command::new(holdfast())
        .current_dir(repo(""))
        .args(["bench", "live"])
        .args(args)
        .arg("--json")
        .arg(&file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{tag}: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("p50"), "{tag} printed no table: {stdout}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let _ = std::fs::remove_file(&file);
    v
}

fn stop(mut set: Watched) {
    // SAFETY: signalling our own child, as Ctrl-C would.
    unsafe { libc::kill(set.child.id() as i32, libc::SIGINT) };
    assert!(
        set.wait_exit(Duration::from_secs(10)).is_some(),
        "{}",
        set.output()
    );
}

#[test]
fn live_against_a_running_sim_set() {
    let dir = temp_dir("bench_live");
    let prefix = unique_prefix("bench_live");
    let set = dir.join("set.toml");
    std::fs::write(
        &set,
        format!(
            "name = \"live\"\nvessel = \"{}\"\nplant_config = \"{}\"\n[[process]]\nname = \"plant-sim\"\nprogram = \"plant-sim\"\nrate_hz = 50.0\ncore = 1\nlock_memory = false\n[[process]]\nname = \"controller\"\nprogram = \"controller\"\nrate_hz = 20.0\ncore = 0\nlock_memory = false\nargs = [\"--step-s\", \"0.05\"]\n",
            repo("config/vessels/shuttle_tanker.toml").display(),
            repo("config/plant/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    let running = launch_sim_set(&set, &prefix);
    wait_until_running(&prefix, &running);
    let v = bench_live(
        "live",
        &[
            "--seconds",
            "2",
            "--ipc-prefix",
            &prefix,
            "--set",
            set.to_str().unwrap(),
        ],
    );
    stop(running);
    let names: Vec<_> = v["loops"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names, ["controller", "plant-sim"]);
    // Each loop reports its heap allocations (counted: the holdfast binary has the allocator).
    for l in v["loops"].as_array().unwrap() {
        assert!(l["cycle_allocations"].is_u64(), "{l}");
    }
    assert!(
        v["state_to_command_us"]["count"].as_u64().unwrap() > 10,
        "{v}"
    );
    assert!(v["states_received"].as_u64().unwrap() > 50);
    // The paced raw round trip ran during the window at the set's controller period (20 Hz),
    // and the back-to-back one after it.
    let paced = &v["raw_iceoryx2_round_trip_paced"];
    assert_eq!(
        paced["period_us"].as_f64().unwrap().round(),
        50_000.0,
        "{v}"
    );
    assert!(
        paced["round_trip_us"]["count"].as_u64().unwrap() >= 20,
        "{v}"
    );
    // Its two sides ran where the set's state source and controller run — the echo peer too
    // (it used to inherit the ping side's one-core mask and run beside it). Pinning needs no
    // privilege, only two cores.
    if std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2 {
        assert_eq!(paced["ping"]["core"], 1, "{v}");
        assert_eq!(paced["echo"]["core"], 0, "{v}");
    }
    assert!(v["raw_iceoryx2_round_trip_us"]["count"].as_u64().unwrap() >= 2000);
    let _ = std::fs::remove_dir_all(Path::new(&dir));
}

/// The basin chain, each of the gateway's loops measured and published like every other loop:
/// a closed-loop dry run (the QTM and PLC emulators around the plant) with the thrusters reset
/// and enabled, so commands reach the PLC registers.
#[test]
fn live_against_a_basin_dry_run() {
    let prefix = unique_prefix("bench_livebasin");
    let running = Watched::spawn({
        let mut c = Command::new(holdfast());
        c.current_dir(repo(""))
            .args(["basin", "--dry-run", "--ipc-prefix", &prefix])
            .stdin(Stdio::null());
        c
    });
    wait_until_running(&prefix, &running);
    for action in ["reset", "enable"] {
        let o = Command::new(holdfast())
            .args(["thrusters", action, "--ipc-prefix", &prefix])
            .output()
            .unwrap();
        assert!(o.status.success(), "thrusters {action}: {o:?}");
    }
    let v = bench_live(
        "live_basin",
        &[
            "--seconds",
            "2",
            "--froude-scale",
            "50",
            "--raw-rounds",
            "0",
            "--set",
            "config/sets/basin.toml",
            "--ipc-prefix",
            &prefix,
        ],
    );
    stop(running);
    let loops = v["loops"].as_array().unwrap();
    let names: Vec<_> = loops.iter().map(|l| l["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "controller",
            "hw-gateway",
            "hw-gateway-plc",
            "hw-gateway-qtm"
        ]
    );
    for l in loops {
        assert!(l["cycles"].as_u64().unwrap() > 0, "{l}");
        assert!(l["cycle_allocations"].is_u64(), "{l}");
    }
    for stage in [
        "measurement_to_state_us",
        "state_to_command_us",
        "command_to_plc_write_us",
        "measurement_to_plc_write_us",
    ] {
        assert!(v[stage]["count"].as_u64().unwrap() > 20, "{stage}: {v}");
    }
}
