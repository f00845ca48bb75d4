//! `holdfast replay`: a recorded sim run — with a setpoint, a live gain change and an alarm
//! reset during it — replays to identical commands; a changed gain names the divergence cycle.
//! A campaign recording replays the same way, and a rotated run replays as one from any of its
//! files.

mod common;

use std::process::Command;
use std::time::Duration;

use common::*;

#[test]
fn a_recorded_sim_run_replays_identically_and_a_changed_gain_diverges() {
    let dir = temp_dir("replay");
    let prefix = unique_prefix("replay");
    let (mut w, record) = launch_recorded_sim_set(&dir, &prefix);
    std::thread::sleep(Duration::from_millis(1500));
    holdfast_ok(&["setpoint", "--ipc-prefix", &prefix, "4", "-3", "2"]);
    holdfast_ok(&["param", "--ipc-prefix", &prefix, "set", "pid.kp_x", "4e5"]);
    holdfast_ok(&[
        "param",
        "--ipc-prefix",
        &prefix,
        "set",
        "algorithm.allocator",
        "power-cone",
    ]);
    std::thread::sleep(Duration::from_millis(800));
    holdfast_ok(&["alarms", "--ipc-prefix", &prefix, "reset"]);
    std::thread::sleep(Duration::from_millis(800));
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    assert!(
        w.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        w.output()
    );
    let file = recording_in(&record);
    let r = recorder::Recording::read(&file).unwrap();
    assert_eq!(
        r.parameter_changes.len(),
        3,
        "two sets and a reset recorded"
    );
    assert!(r.cycle_inputs.len() >= 30);
    let out = holdfast_ok(&["replay", file.to_str().unwrap()]);
    assert!(out.starts_with("identical: "), "{out}");
    let cycles: u64 = out["identical: ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(cycles as usize, r.cycle_inputs.len());
    // A different sway gain from the start shows soon after the first cycle with a state.
    let out = Command::new(holdfast())
        .args(["replay", file.to_str().unwrap(), "--set", "pid.kp_y=1e5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("diverged at controller cycle "), "{err}");
    let cycle: u64 = err
        .split("diverged at controller cycle ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // The first cycle that regulated on a state: the change cannot matter before it.
    let first_regulated = r
        .cycle_inputs
        .iter()
        .find(|i| i.state_seq > 0)
        .unwrap()
        .cycle;
    assert!(
        cycle >= first_regulated && cycle < first_regulated + 20,
        "{cycle} vs {first_regulated}"
    );
}

#[test]
fn a_campaign_recording_replays_identically() {
    let dir = temp_dir("replay_c");
    let scenario = dir.join("s.toml");
    std::fs::write(
        &scenario,
        "name = \"r\"\nduration_s = 60.0\ntransient_s = 0.0\n\
         [environment.wind]\nspeed_m_s = 5.0\ndirection_deg = 30.0\n\
         [[setpoint]]\nat_s = 10.0\nx_m = 3.0\ny_m = 1.0\npsi_deg = 2.0\n",
    )
    .unwrap();
    let models = campaign::runner::Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        Some(&repo("config/controller/shuttle_tanker.toml")),
    )
    .unwrap();
    let sc = campaign::scenario::Scenario::load(&scenario).unwrap();
    let file = dir.join("run.mcap");
    campaign::runner::run(&models, &sc, &file).unwrap();
    let out = holdfast_ok(&["replay", file.to_str().unwrap()]);
    assert_eq!(
        out.trim(),
        "identical: 600 controller cycles replayed, every command the same to the bit"
    );
}

#[test]
fn a_rotated_run_replays_as_one_from_its_second_file() {
    use std::os::unix::process::CommandExt;
    let dir = temp_dir("replay_rot");
    let prefix = unique_prefix("replay_rot");
    let set = write_sim_set(&dir, 20.0, 10.0);
    let mut text = std::fs::read_to_string(&set).unwrap();
    // A new file every 0.6 s of wall time.
    text += "[[process]]\nname = \"recorder\"\nprogram = \"recorder\"\nrate_hz = 10.0\nlock_memory = false\nargs = [\"--rotate-minutes\", \"0.01\"]\n";
    std::fs::write(&set, text).unwrap();
    let record = dir.join("rec");
    let mut cmd = Command::new(holdfast());
    cmd.args([
        "sim",
        "--set",
        set.to_str().unwrap(),
        "--ipc-prefix",
        &prefix,
    ])
    .arg("--record")
    .arg(&record)
    .process_group(0);
    let mut w = Watched::spawn(cmd);
    w.wait_for_line("started recorder", Duration::from_secs(30))
        .unwrap_or_else(|| panic!("{}", w.output()));
    let files = |ext: &str| -> Vec<std::path::PathBuf> {
        let mut v: Vec<_> = std::fs::read_dir(&record)
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        v.retain(|p: &std::path::PathBuf| p.to_str().unwrap().ends_with(ext));
        v.sort();
        v
    };
    // Three finished files (the fourth still being written).
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    while files(".mcap").len() < 3 {
        assert!(std::time::Instant::now() < deadline, "{}", w.output());
        std::thread::sleep(Duration::from_millis(50));
    }
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    assert!(
        w.wait_exit(Duration::from_secs(10)).unwrap().success(),
        "{}",
        w.output()
    );
    let run = files(".mcap");
    assert!(run.len() >= 3, "{run:?}");
    let cycles: usize = run
        .iter()
        .map(|f| recorder::Recording::read(f).unwrap().cycle_inputs.len())
        .sum();
    let out = Command::new(holdfast())
        .args(["replay", run[1].to_str().unwrap()])
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}{stderr}");
    assert_eq!(
        stdout.trim(),
        format!(
            "identical: {cycles} controller cycles replayed, every command the same to the bit"
        )
    );
    assert!(
        stderr.contains("replaying the rotated run as one: ")
            && run.iter().all(|f| stderr.contains(f.to_str().unwrap())),
        "{stderr}"
    );
    // A file of the run lost: refused by name.
    std::fs::remove_file(&run[1]).unwrap();
    let out = Command::new(holdfast())
        .args(["replay", run[2].to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains(&format!(
            "{} of this rotated run is missing",
            run[1].display()
        )),
        "{stderr}"
    );
}
