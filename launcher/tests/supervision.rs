//! The launcher against real child processes: start, Ctrl-C, a child killed.

mod common;

use std::os::unix::process::CommandExt;
use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

fn start_set(tag: &str) -> (Watched, String, Vec<i32>) {
    let dir = temp_dir(tag);
    let set = write_sim_set(&dir, 50.0, 20.0);
    let prefix = unique_prefix(tag);
    let mut cmd = Command::new(holdfast());
    cmd.arg("sim")
        .arg("--set")
        .arg(&set)
        .arg("--ipc-prefix")
        .arg(&prefix);
    // Its own process group, like a shell job, so a test can "press Ctrl-C" on the group.
    cmd.process_group(0);
    let mut w = Watched::spawn(cmd);
    let plant = w
        .wait_for_line("started plant-sim", Duration::from_secs(10))
        .expect("plant started");
    let ctrl = w
        .wait_for_line("started controller", Duration::from_secs(10))
        .expect("controller started");
    // "started" means ready (stop handlers installed); let the loops run half a second of
    // states (the launcher's station-keeping summary needs some).
    wait_for_cycles(&prefix, &w, 25);
    (w, prefix, vec![pid_in(&plant), pid_in(&ctrl)])
}

#[test]
fn ctrl_c_stops_all_within_a_second_and_prints_summaries() {
    let (mut w, prefix, pids) = start_set("ctrlc");
    assert!(pids.iter().all(|&p| process_alive(p)));
    let pgid = w.child.id() as i32;
    let t0 = Instant::now();
    // SAFETY: signalling our own child's process group.
    unsafe { libc::kill(-pgid, libc::SIGINT) };
    let status = w.wait_exit(Duration::from_secs(5)).expect("launcher exits");
    let took = t0.elapsed();
    let out = w.output();
    assert!(status.success(), "status {status:?}\n{out}");
    assert!(took < Duration::from_secs(1), "took {took:?}");
    for name in ["plant-sim", "controller"] {
        assert!(
            out.contains(&format!("[{name}] loop summary:")),
            "no summary for {name}\n{out}"
        );
    }
    assert!(out.contains("wake-up lateness µs: p50"), "{out}");
    // Every loop counts its heap allocations (the holdfast binary has the counting allocator).
    assert!(
        out.contains("[controller]   heap allocations in cycles: ") && !out.contains("not counted"),
        "{out}"
    );
    // What to do next, and how the vessel held station.
    assert!(
        out.contains("running; Ctrl-C stops it")
            && out.contains(&format!("holdfast status --ipc-prefix {prefix} --watch")),
        "{out}"
    );
    assert!(
        out.contains("station keeping over ") && out.contains("offset from setpoint max "),
        "{out}"
    );
    assert!(pids.iter().all(|&p| !process_alive(p)), "a child survived");
    assert_eq!(leftover_files(&prefix), Vec::<std::path::PathBuf>::new());
}

#[test]
fn sigterm_to_the_launcher_alone_stops_the_set() {
    let (mut w, prefix, pids) = start_set("term");
    // SAFETY: signalling our own child.
    unsafe { libc::kill(w.child.id() as i32, libc::SIGTERM) };
    let status = w.wait_exit(Duration::from_secs(5)).expect("launcher exits");
    assert!(status.success(), "{}", w.output());
    assert!(pids.iter().all(|&p| !process_alive(p)));
    assert!(leftover_files(&prefix).is_empty());
}

#[test]
fn a_killed_child_is_named_and_the_set_is_stopped() {
    let (mut w, prefix, pids) = start_set("kill");
    let plant = pids[0];
    // SAFETY: killing a process this test started (through the launcher).
    unsafe { libc::kill(plant, libc::SIGKILL) };
    let status = w.wait_exit(Duration::from_secs(5)).expect("launcher exits");
    let out = w.output();
    assert!(!status.success(), "launcher must fail\n{out}");
    assert!(
        out.contains(&format!(
            "plant-sim (pid {plant}) exited unexpectedly: killed by signal 9 (SIGKILL)"
        )),
        "{out}"
    );
    std::thread::sleep(Duration::from_millis(50));
    assert!(
        pids.iter().all(|&p| !process_alive(p)),
        "a process of the set remains\n{out}"
    );
    assert!(
        leftover_files(&prefix).is_empty(),
        "{:?}",
        leftover_files(&prefix)
    );
}

#[test]
fn children_die_with_a_killed_launcher() {
    let (mut w, prefix, pids) = start_set("orphan");
    w.child.kill().unwrap();
    w.wait_exit(Duration::from_secs(2));
    let end = Instant::now() + Duration::from_secs(3);
    while pids.iter().any(|&p| process_alive(p)) && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        pids.iter().all(|&p| !process_alive(p)),
        "children outlived the launcher"
    );
    // The children stopped cleanly on SIGTERM, so their nodes are gone; only the prefix's node
    // counter may remain (the launcher was killed before it could remove it): a new run of the
    // same prefix removes it at its end.
    let left: Vec<_> = leftover_files(&prefix)
        .into_iter()
        .filter(|p| !p.to_string_lossy().ends_with(".global_mgmt"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    for f in leftover_files(&prefix) {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn bad_set_file_fails_before_starting_anything() {
    let dir = temp_dir("badset");
    let set = dir.join("set.toml");
    std::fs::write(&set, "name = \"x\"\nvessel = \"v.toml\"\nplant_config = \"p.toml\"\n[[process]]\nname = \"a\"\nprogram = \"plant-sim\"\nrate_hz = 10.0\ncore = 999\n").unwrap();
    let out = Command::new(holdfast())
        .arg("sim")
        .arg("--set")
        .arg(&set)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("process[0].core: core 999 does not exist"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&out.stdout).contains("started"));
}

#[test]
fn bad_references_and_mismatched_rates_are_refused_before_any_child_starts() {
    let dir = temp_dir("precheck");
    let set = write_sim_set(&dir, 50.0, 20.0);
    let text = std::fs::read_to_string(&set).unwrap();
    let run = |text: &str| {
        std::fs::write(&set, text).unwrap();
        let prefix = unique_prefix("precheck");
        let (ok, all) = holdfast_outcome(&[
            "sim",
            "--set",
            set.to_str().unwrap(),
            "--ipc-prefix",
            &prefix,
        ]);
        assert!(!ok, "{all}");
        assert!(
            !all.contains("started controller") && !all.contains("started plant-sim"),
            "a child started: {all}"
        );
        all
    };
    // A parameter file that does not exist.
    let missing = text.replace(
        "plant_config =",
        "controller_params = \"/no/such/params.toml\"\nplant_config =",
    );
    let e = run(&missing);
    assert!(
        e.contains("controller_params: no such file: /no/such/params.toml"),
        "{e}"
    );
    // The controller at 20 Hz with a 0.1 s step: vessel time would run twice as fast.
    let e = run(&text.replace("args = [\"--step-s\", \"0.05\"]", ""));
    assert!(
        e.contains("process[1].rate_hz") && e.contains("must be 10.0000 Hz"),
        "{e}"
    );
}

fn launch(set: &std::path::Path, prefix: &str) -> Watched {
    let mut cmd = Command::new(holdfast());
    cmd.arg("sim")
        .arg("--set")
        .arg(set)
        .arg("--ipc-prefix")
        .arg(prefix)
        .process_group(0);
    Watched::spawn(cmd)
}

#[test]
fn children_killed_during_start_up_leave_nothing_and_the_set_starts_afterwards() {
    let dir = temp_dir("startfail");
    let set = write_sim_set(&dir, 50.0, 20.0);
    let prefix = unique_prefix("startfail");
    for (round, victim) in ["controller", "plant-sim", "controller"].iter().enumerate() {
        let mut w = launch(&set, &prefix);
        let line = w
            .wait_for_line(&format!("started {victim}"), Duration::from_secs(10))
            .unwrap_or_else(|| panic!("{}", w.output()));
        // At once: its loop has just started.
        // SAFETY: killing a process this test started (through the launcher).
        unsafe { libc::kill(pid_in(&line), libc::SIGKILL) };
        let status = w.wait_exit(Duration::from_secs(5)).expect("launcher exits");
        let out = w.output();
        assert!(!status.success(), "round {round}: the set must fail\n{out}");
        assert!(out.contains("exited unexpectedly"), "{out}");
        let left = leftover_files(&prefix);
        assert!(
            left.is_empty(),
            "round {round}: half-made files {left:?}\n{out}"
        );
    }
    let mut w = launch(&set, &prefix);
    w.wait_for_line("started controller", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", w.output()));
    wait_until_running(&prefix, &w);
    // SAFETY: signalling our own child's process group.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    let status = w.wait_exit(Duration::from_secs(5)).expect("launcher exits");
    let out = w.output();
    assert!(status.success(), "{out}");
    assert!(out.contains("[controller] loop summary:"), "{out}");
    assert!(leftover_files(&prefix).is_empty());
}

#[test]
fn a_second_set_or_a_second_state_source_on_a_running_prefix_is_refused() {
    let (mut w, prefix, pids) = start_set("second");
    let dir = temp_dir("second2");
    let set = write_sim_set(&dir, 50.0, 20.0);
    let mut second = launch(&set, &prefix);
    let status = second
        .wait_exit(Duration::from_secs(10))
        .expect("refused at once");
    let out = second.output();
    assert!(!status.success(), "{out}");
    assert!(
        out.contains(&format!("already running on iceoryx2 prefix `{prefix}`"))
            && out.contains("--ipc-prefix"),
        "{out}"
    );
    assert!(!out.contains("started plant-sim"), "{out}");
    assert!(
        pids.iter().all(|&p| process_alive(p)),
        "the first set was disturbed"
    );
    // A second source of vessel states or thrust commands cannot attach.
    let config = shared_types::ipc::config_for_prefix(&prefix).unwrap();
    let node = shared_types::ipc::create_node("second-source", &config).unwrap();
    // Both publish by now: the controller's telemetry is out (a slow start under load opens
    // its ports later than the launcher's "started").
    let mut telemetry = shared_types::ipc::CONTROLLER_TELEMETRY
        .subscriber(&node)
        .unwrap();
    let end = std::time::Instant::now() + Duration::from_secs(30);
    while telemetry.latest().unwrap().is_none() {
        assert!(
            std::time::Instant::now() < end,
            "the controller never published"
        );
        let _ = telemetry.wait(Duration::from_millis(100));
    }
    drop(telemetry);
    let e = shared_types::ipc::VESSEL_STATE
        .publisher(&node)
        .err()
        .expect("a second vessel-state publisher is refused")
        .to_string();
    assert!(
        e.contains("holdfast/vessel_state") && e.contains("already publishes"),
        "{e}"
    );
    let e = shared_types::ipc::THRUST_COMMAND
        .publisher(&node)
        .err()
        .expect("a second thrust-command publisher is refused")
        .to_string();
    assert!(e.contains("holdfast/thrust_command"), "{e}");
    drop(node);
    // SAFETY: signalling our own child's process group.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    assert!(
        w.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        w.output()
    );
    assert!(leftover_files(&prefix).is_empty());
}

#[test]
fn another_users_files_are_named_with_the_fix() {
    // Needs a second user: as root, the operator command runs as `nobody` against the set's
    // root-owned files. As an ordinary user the case cannot be set up.
    if unsafe { libc::geteuid() } != 0 {
        eprintln!("skipped: needs root to run a command as another user");
        return;
    }
    let (mut w, prefix, _) = start_set("perm");
    // A copy of the binary `nobody` may execute (the build tree may be under /root).
    let dir = temp_dir("perm_bin");
    let exe = dir.join("holdfast");
    std::fs::copy(holdfast(), &exe).unwrap();
    use std::os::unix::fs::PermissionsExt;
    for p in [&dir, &exe] {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let out = Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
        .arg(&exe)
        .args(["status", "--ipc-prefix", &prefix])
        .output()
        .expect("setpriv (util-linux) runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("may not write")
            && err.contains("iceoryx2")
            && err.contains("Run as the user"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    // SAFETY: signalling our own child's process group.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    assert!(w.wait_exit(Duration::from_secs(5)).unwrap().success());
}

/// A state-triggered basin controller keeps its step exact only when the step is a whole number
/// of QTM frames: the bundled h = 0.1 s is 1.414 frames at 100 Hz and λ = 50, refused by name
/// before anything starts (the bundled set's one frame is run by the dry-run twin test).
#[test]
fn a_state_triggered_basin_step_must_be_whole_qtm_frames() {
    let dir = temp_dir("basinstep");
    let bundled = std::fs::read_to_string(repo("config/sets/basin.toml"))
        .unwrap()
        .replace("\"../", &format!("\"{}/", repo("config").display()));
    let run = |text: &str| {
        let set = dir.join("basin.toml");
        std::fs::write(&set, text).unwrap();
        let prefix = unique_prefix("basinstep");
        holdfast_outcome(&[
            "basin",
            "--set",
            set.to_str().unwrap(),
            "--ipc-prefix",
            &prefix,
        ])
    };
    let tenth = bundled
        .replace("\"0.07071067811865475\"", "\"0.1\"")
        .replace("rate_hz = 100.0", "rate_hz = 70.710678");
    assert_ne!(tenth, bundled, "the bundled basin set changed shape");
    let (ok, e) = run(&tenth);
    assert!(!ok, "{e}");
    assert!(
        e.contains("process[1].args")
            && e.contains("whole number of QTM frames")
            && e.contains("1.4142 frames")
            && !e.contains("started controller"),
        "{e}"
    );
}

/// The launcher reports a child started only once it is ready (its loop started, its stop
/// handlers installed): a Ctrl-C at once after the last "started" line is a clean stop, with
/// every loop's summary. A child that exits while starting is named with its exit status.
#[test]
fn started_means_ready_and_a_child_that_dies_starting_is_named() {
    let dir = temp_dir("ready");
    let set = write_sim_set(&dir, 50.0, 20.0);
    let prefix = unique_prefix("ready");
    let mut w = launch(&set, &prefix);
    w.wait_for_line("started controller", Duration::from_secs(60))
        .unwrap_or_else(|| panic!("{}", w.output()));
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    let status = w
        .wait_exit(Duration::from_secs(10))
        .expect("launcher exits");
    let out = w.output();
    assert!(status.success(), "{out}");
    for name in ["plant-sim", "controller"] {
        assert!(out.contains(&format!("[{name}] loop summary:")), "{out}");
    }

    // A controller given an argument it does not know exits before its loop.
    let text = std::fs::read_to_string(&set).unwrap();
    assert!(text.contains("args = [\"--step-s\""));
    let bad_set = dir.join("bad_set.toml");
    std::fs::write(
        &bad_set,
        text.replace(
            "args = [\"--step-s\"",
            "args = [\"--no-such-option\", \"--step-s\"",
        ),
    )
    .unwrap();
    let mut w = launch(&bad_set, &prefix);
    let status = w
        .wait_exit(Duration::from_secs(60))
        .expect("launcher exits");
    let out = w.output();
    assert!(!status.success(), "{out}");
    assert!(
        out.contains("controller exited before it was ready: exit code"),
        "{out}"
    );
    assert!(!out.contains("started controller"), "{out}");
    assert!(leftover_files(&prefix).is_empty(), "{out}");
}

#[test]
fn a_binary_run_outside_a_checkout_says_whose_bundled_set_it_uses() {
    let dir = temp_dir("outside");
    let prefix = unique_prefix("outside");
    let mut cmd = Command::new(holdfast());
    cmd.args(["sim", "--ipc-prefix", &prefix])
        .current_dir(&dir)
        .process_group(0);
    let mut w = Watched::spawn(cmd);
    let built = repo("config/sets/sim.toml").canonicalize().unwrap();
    let note = format!(
        "note: no config/sets/sim.toml under the working directory; using the build checkout's {}",
        built.display()
    );
    assert!(
        w.wait_for_line(&note, Duration::from_secs(30)).is_some(),
        "{}",
        w.output()
    );
    w.wait_for_line("running; Ctrl-C stops it", Duration::from_secs(60))
        .unwrap_or_else(|| panic!("{}", w.output()));
    // SAFETY: signalling our own child's process group, as Ctrl-C would.
    unsafe { libc::kill(-(w.child.id() as i32), libc::SIGINT) };
    let status = w
        .wait_exit(Duration::from_secs(10))
        .expect("launcher exits");
    assert!(status.success(), "{}", w.output());
}
