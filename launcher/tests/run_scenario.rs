//! `holdfast run`: a scenario in real time through the real sim process set, recorded from
//! shared memory without gaps, with the same report as a campaign run.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

/// `holdfast run SCENARIO --out OUT` on prefix `prefix` with the bundled vessel.
fn run_command(scenario: &std::path::Path, out: &std::path::Path, prefix: &str) -> Command {
    let mut cmd = Command::new(holdfast());
    cmd.arg("run")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .arg("--ipc-prefix")
        .arg(prefix)
        .arg("--vessel")
        .arg(repo("config/vessels/shuttle_tanker.toml"));
    cmd
}

#[test]
fn scenario_runs_in_real_time_and_records_without_gaps() {
    let dir = temp_dir("run");
    let scenario = dir.join("scenario.toml");
    std::fs::write(
        &scenario,
        "name = \"short real-time run\"\nduration_s = 8.0\ntransient_s = 1.0\n\
         [environment.waves]\nhs_m = 1.5\ntp_s = 8.0\ndirection_deg = 90.0\n\
         [environment.current]\nspeed_m_s = 0.5\ndirection_deg = 90.0\n\
         [[setpoint]]\nat_s = 0.0\nx_m = 0.0\ny_m = 0.0\npsi_deg = 0.0\n\
         [[setpoint]]\nat_s = 4.0\nx_m = 5.0\ny_m = 0.0\npsi_deg = 0.0\n\
         [controller]\n\"pid.kp_x\" = 5e5\n\"algorithm.estimator\" = \"kalman\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    let prefix = unique_prefix("run");
    let t0 = Instant::now();
    let mut w = Watched::spawn(run_command(&scenario, &out, &prefix));
    let status = w.wait_exit(Duration::from_secs(60)).expect("finishes");
    assert!(status.success(), "{}", w.output());
    assert!(
        t0.elapsed() >= Duration::from_secs(8),
        "real time: took {:?}",
        t0.elapsed()
    );
    let r = recorder::Recording::read(
        &out.join("recordings")
            .join(campaign::campaign::recording_name(90.0)),
    )
    .unwrap();
    assert!(
        r.states.len() > 100 && r.commands.len() > 50 && r.telemetry.len() > 50,
        "{} states",
        r.states.len()
    );
    assert_eq!(r.setpoints.len(), 2);
    assert_eq!(r.total_gaps(), 0, "{:?}", r.sequence_gaps);
    assert!(std::fs::read_to_string(out.join("report.md"))
        .unwrap()
        .contains("| 90° |"));
    assert!(leftover_files(&prefix).is_empty());
    // The scenario's overrides reached the controller (through the parameter file of the run),
    // and the telemetry says the Kalman filter ran.
    let params = std::fs::read_to_string(out.join("controller_params.toml")).unwrap();
    assert!(
        params.contains("kp_x = 500000") && params.contains("estimator = \"kalman\""),
        "{params}"
    );
    assert!(r.telemetry.iter().skip(5).all(|t| t.estimator == 2));
    // The same output folder again: refused, the earlier recordings kept.
    let again = run_command(&scenario, &out, &unique_prefix("run2"))
        .output()
        .unwrap();
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("already holds recordings"));
}

#[test]
fn an_interrupted_run_says_it_is_partial_and_keeps_no_final_recording() {
    let dir = temp_dir("runint");
    let scenario = dir.join("scenario.toml");
    std::fs::write(
        &scenario,
        "name = \"long\"\nduration_s = 600.0\ntransient_s = 1.0\n\
         [[setpoint]]\nat_s = 0.0\nx_m = 0.0\ny_m = 0.0\npsi_deg = 0.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let prefix = unique_prefix("runint");
    let mut w = Watched::spawn(run_command(&scenario, &out, &prefix));
    w.wait_for_line("[controller] step h", Duration::from_secs(20))
        .unwrap_or_else(|| panic!("{}", w.output()));
    std::thread::sleep(Duration::from_secs(2));
    unsafe { libc::kill(w.child.id() as i32, libc::SIGINT) };
    let status = w.wait_exit(Duration::from_secs(20)).expect("stops");
    assert!(!status.success(), "{}", w.output());
    assert!(w.output().contains("the run is partial"), "{}", w.output());
    let names: Vec<String> = std::fs::read_dir(out.join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| n.ends_with(".partial")), "{names:?}");
    assert_eq!(names.len(), 1, "{names:?}");
    let r = recorder::Recording::read(&out.join("recordings").join(&names[0])).unwrap();
    assert!(r.states.len() > 10, "the partial recording is readable");
}

/// A disk that fills during the run: the write refused is named, and the recording up to its
/// last complete chunk is kept readable. The disk is filled by a file-size limit set on the
/// running `holdfast run` alone once its set is up (its children's shared memory is larger
/// than the limit): the kernel then refuses the write that would pass it, as a full disk does.
#[test]
fn a_run_onto_a_full_disk_names_the_cause_and_keeps_what_it_recorded() {
    let dir = temp_dir("run_full");
    let scenario = dir.join("scenario.toml");
    std::fs::write(
        &scenario,
        "name = \"full disk\"\nduration_s = 120.0\ntransient_s = 1.0\n\
         [environment.waves]\nhs_m = 1.5\ntp_s = 8.0\ndirection_deg = 90.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let prefix = unique_prefix("run_full");
    let mut w = Watched::spawn(run_command(&scenario, &out, &prefix));
    let partial = out.join("recordings").join(format!(
        "{}.partial",
        campaign::campaign::recording_name(90.0)
    ));
    // Data on disk: the recorder has flushed at least once.
    let deadline = Instant::now() + Duration::from_secs(60);
    let size = loop {
        let size = std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0);
        if size > 0 {
            break size;
        }
        assert!(
            Instant::now() < deadline,
            "no recording data: {}",
            w.output()
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let limit = libc::rlimit {
        rlim_cur: size + 30_000,
        rlim_max: size + 30_000,
    };
    // SAFETY: setting a resource limit of our own child.
    let set = unsafe {
        libc::prlimit(
            w.child.id() as i32,
            libc::RLIMIT_FSIZE,
            &limit,
            std::ptr::null_mut(),
        )
    };
    assert_eq!(set, 0, "{}", std::io::Error::last_os_error());
    let status = w.wait_exit(Duration::from_secs(60)).expect("stops");
    let text = w.output();
    assert!(!status.success(), "{text}");
    assert!(
        text.contains("File too large")
            && text.contains("the run is partial: its recording is kept as "),
        "{text}"
    );
    let kept = text
        .split("its recording is kept as ")
        .nth(1)
        .unwrap()
        .split([':', '\n'])
        .next()
        .unwrap()
        .trim()
        .to_string();
    let r = recorder::Recording::read(std::path::Path::new(&kept)).unwrap();
    assert!(r.states.len() > 10, "{} states kept", r.states.len());
    assert_eq!(r.total_gaps(), 0);
}
