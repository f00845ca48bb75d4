//! Writing and reading recordings: every type round-trips through its JSON, NaN survives as
//! "not a number", files get their final name only when complete, a full disk is named.

use std::path::PathBuf;

use recorder::{partial_path, Recorder, Recording, RecordingMeta, TimeBase};
use shared_types::{ControllerTelemetry, LoopHealth, Setpoint, ThrustCommand, VesselState};

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hf_rec_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn meta() -> RecordingMeta {
    RecordingMeta::new(TimeBase::Vessel).with("scenario", "test")
}

#[test]
fn messages_metadata_and_attachments_round_trip() {
    let d = dir("rt");
    let path = d.join("r.mcap");
    let attached = d.join("vessel.toml");
    std::fs::write(&attached, "name = \"v\"\n").unwrap();
    let meta = meta()
        .with_file("vessel", &attached)
        .with_text("parameters.toml", "[pid]\nkp_x = 1.0\n");
    let mut rec = Recorder::create(&path, &meta).unwrap();
    let mut sent = Vec::new();
    for seq in [1u64, 2, 3, 5, 6] {
        let mut s = VesselState {
            eta: [seq as f64 * 0.1, -1e-7, 1e300, 0.0, -0.0, 3.5],
            nu: [f64::NAN, 1.0, 2.0, 3.0, 4.0, 5.0],
            validity: 0b1011,
            source: 2,
            ..Default::default()
        };
        s.header.seq = seq;
        s.header.vessel_time_s = seq as f64 * 0.1;
        s.header.host_time_ns = u64::MAX - seq;
        rec.record(&s).unwrap();
        sent.push(s);
    }
    let mut c = ThrustCommand {
        controller_cycle: 7,
        thruster_count: 4,
        flags: 3,
        ..Default::default()
    };
    c.thrust_n[2] = 123456.789;
    c.azimuth_rad[2] = -3.0;
    rec.record(&c).unwrap();
    let mut t = ControllerTelemetry {
        alarm_latched_at_s: [f64::NAN; shared_types::ALARM_SLOTS],
        state_age_s: f64::INFINITY,
        ..Default::default()
    };
    t.alarm_latched_at_s[0] = 12.5;
    rec.record(&t).unwrap();
    let mut h = LoopHealth::default();
    h.name[..10].copy_from_slice(b"controller");
    h.cycles = 99;
    rec.record(&h).unwrap();
    rec.record(&Setpoint {
        x_m: 1.0,
        y_m: 2.0,
        psi_rad: 0.5,
        mode: 1,
        ..Default::default()
    })
    .unwrap();
    rec.finish().unwrap();
    let r = Recording::read(&path).unwrap();
    assert_eq!(r.states.len(), 5);
    for (a, b) in r.states.iter().zip(&sent) {
        assert_eq!(a.header, b.header);
        assert_eq!(
            a.eta.map(f64::to_bits),
            b.eta.map(f64::to_bits),
            "exact bits"
        );
        assert!(a.nu[0].is_nan());
        assert_eq!(&a.nu[1..], &b.nu[1..]);
        assert_eq!((a.validity, a.source), (b.validity, b.source));
    }
    assert_eq!(r.sequence_gaps["vessel_state"], 1);
    assert_eq!(r.commands, vec![c]);
    assert_eq!(r.telemetry[0].alarm_latched_at_s[0], 12.5);
    assert!(r.telemetry[0].alarm_latched_at_s[1].is_nan());
    // JSON has no infinity: it comes back as not-a-number, never as a number.
    assert!(r.telemetry[0].state_age_s.is_nan());
    assert_eq!(r.loop_health[0].name(), "controller");
    assert_eq!(r.loop_health[0].cycles, 99);
    assert_eq!(r.setpoints[0].psi_rad, 0.5);
    assert_eq!(r.metadata["scenario"], "test");
    assert_eq!(r.metadata["vessel"], attached.display().to_string());
    assert!(r.metadata["holdfast_version"].len() >= 5);
    let names: Vec<&str> = r.attachments.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [attached.display().to_string().as_str(), "parameters.toml"]
    );
    assert_eq!(r.attachments[1].1, b"[pid]\nkp_x = 1.0\n");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_same_run_gives_the_same_bytes_in_vessel_time() {
    let d = dir("det");
    let write = |name: &str| {
        let path = d.join(name);
        let mut rec = Recorder::create(&path, &meta()).unwrap();
        for k in 0..500u64 {
            let mut s = VesselState::default();
            s.header.seq = k + 1;
            s.header.vessel_time_s = k as f64 * 0.05;
            s.eta[5] = k as f64 * 1e-3;
            rec.record(&s).unwrap();
        }
        rec.finish().unwrap();
        std::fs::read(&path).unwrap()
    };
    let a = write("a.mcap");
    std::thread::sleep(std::time::Duration::from_millis(20));
    assert_eq!(a, write("b.mcap"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_recording_gets_its_final_name_only_when_finished() {
    let d = dir("partial");
    let path = d.join("r.mcap");
    let mut rec = Recorder::create(&path, &meta()).unwrap();
    rec.record(&VesselState::default()).unwrap();
    assert!(!path.exists() && partial_path(&path).exists());
    let kept = rec.finish_partial().unwrap();
    assert!(!path.exists(), "an unfinished run never has the final name");
    assert_eq!(
        Recording::read(&kept).unwrap().states.len(),
        1,
        "but is readable"
    );
    let mut rec = Recorder::create(&path, &meta()).unwrap();
    rec.record(&VesselState::default()).unwrap();
    rec.finish().unwrap();
    assert!(path.exists() && !partial_path(&path).exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_full_disk_is_an_error_naming_the_file_by_the_next_flush() {
    let d = dir("full");
    let path = d.join("r.mcap");
    // /dev/full answers every write with ENOSPC, like a full disk.
    std::os::unix::fs::symlink("/dev/full", partial_path(&path)).unwrap();
    let e = match Recorder::create(&path, &meta()) {
        Err(e) => e,
        Ok(mut rec) => rec
            .record(&VesselState::default())
            .and_then(|_| rec.flush())
            .expect_err("the disk is full"),
    };
    let text = format!("{e:#}");
    assert!(
        text.contains("r.mcap.partial") && text.contains("No space left"),
        "{text}"
    );
    assert!(!path.exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn telemetry_is_joined_with_the_state_of_its_vessel_time() {
    // A real-time run: states at 20 Hz, telemetry at 10 Hz.
    let mut r = Recording::default();
    for k in 0..40 {
        let mut s = VesselState::default();
        s.header.vessel_time_s = k as f64 * 0.05;
        s.eta[0] = k as f64;
        r.states.push(s);
    }
    for k in 0..20 {
        let mut t = ControllerTelemetry::default();
        t.header.vessel_time_s = k as f64 * 0.1;
        r.telemetry.push(t);
    }
    let pairs: Vec<_> = r.telemetry_with_states().collect();
    assert_eq!(pairs.len(), 20);
    for (t, s) in pairs {
        assert_eq!(
            s.header.vessel_time_s, t.header.vessel_time_s,
            "joined by time, not index"
        );
    }
    assert!(r.state_at(-1.0).is_none());
    assert_eq!(r.state_at(0.07).unwrap().eta[0], 1.0);
}

#[test]
fn csv_export_has_named_columns_with_units() {
    let d = dir("csv");
    let path = d.join("r.mcap");
    let mut rec = Recorder::create(&path, &meta()).unwrap();
    let mut s = VesselState::default();
    s.header.seq = 1;
    s.header.vessel_time_s = 2.5;
    s.eta = [10.0, -4.0, 0.0, 0.0, 0.0, 0.25];
    s.nu[0] = f64::NAN;
    rec.record(&s).unwrap();
    rec.finish().unwrap();
    let files = recorder::export_csv(&path, &d.join("csv")).unwrap();
    assert_eq!(files, vec![d.join("csv/vessel_state.csv")]);
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[1], "header.vessel_time_s [s (vessel time)]");
    assert_eq!(
        header[3],
        "header.source_time_ns [ns (host monotonic clock) of the measurement it derives from]"
    );
    assert_eq!(header[4], "eta[0] [m]");
    assert_eq!(header[9], "eta[5] [rad]");
    assert_eq!(header[10], "nu[0] [m/s]");
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(row.len(), header.len());
    assert_eq!(
        (row[1], row[4], row[9], row[10]),
        ("2.5", "10.0", "0.25", "NaN")
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_kept_recording_equals_the_file_read_back() {
    let d = dir("kept");
    let path = d.join("k.mcap");
    let attached = d.join("vessel.toml");
    std::fs::write(&attached, "name = \"v\"\n").unwrap();
    let meta = meta()
        .with_file("vessel", &attached)
        .with_text("parameters.toml", "[pid]\nkp_x = 1.0\n");
    let mut rec = Recorder::create_kept(&path, &meta).unwrap();
    // Gaps, non-finite numbers (written null, read NaN), -0, extremes, and a name with bytes
    // after its end and invalid UTF-8.
    for seq in [1u64, 2, 4, 7] {
        let mut s = VesselState {
            eta: [seq as f64 * 0.1, -1e-7, 1e300, f64::NEG_INFINITY, -0.0, 3.5],
            nu: [f64::NAN, f64::INFINITY, 2.0, 3.0, 4.0, f64::MIN_POSITIVE],
            validity: 0b1011,
            ..Default::default()
        };
        s.header.seq = seq;
        s.header.vessel_time_s = seq as f64 * 0.1;
        s.header.host_time_ns = u64::MAX - seq;
        rec.record(&s).unwrap();
    }
    let mut t = ControllerTelemetry {
        state_age_s: f64::INFINITY,
        ..Default::default()
    };
    t.header.seq = 1;
    rec.record(&t).unwrap();
    let mut change = shared_types::ParameterChange::default();
    change.name[..5].copy_from_slice(b"pid.k");
    change.name[6] = b'x';
    change.text[..3].copy_from_slice(&[0xff, b'a', 0xfe]);
    rec.record(&change).unwrap();
    rec.record(&LoopHealth::default()).unwrap();
    let (file, kept) = rec.finish_kept().unwrap();
    assert_eq!(file, path);
    let read = Recording::read(&path).unwrap();
    assert_eq!(format!("{kept:?}"), format!("{read:?}"));
    assert_eq!(kept.sequence_gaps["vessel_state"], 3);
    assert!(kept.states[0].nu[1].is_nan() && kept.states[0].eta[4].is_sign_negative());
}

/// A recording cut anywhere (a crash or a full disk mid-chunk, or while its summary is being
/// written) is made readable in place: every message of its complete chunks reads back, in
/// order, and nothing of the cut chunk. Cut inside the first record, nothing is left to read
/// but the file is still valid; a file that is not MCAP is refused untouched.
#[test]
fn a_recording_cut_anywhere_is_salvaged_up_to_its_last_complete_chunk() {
    let d = dir("salvage");
    let path = d.join("whole.mcap");
    let mut rec = Recorder::create(&path, &meta()).unwrap();
    let n = 20_000u64;
    for i in 0..n {
        let mut s = VesselState::default();
        s.header.seq = i + 1;
        s.header.vessel_time_s = i as f64 * 0.05;
        s.eta[0] = (i as f64 * 0.37).sin() * 3.1;
        rec.record(&s).unwrap();
    }
    rec.finish().unwrap();
    let whole = std::fs::read(&path).unwrap();
    let all = Recording::read(&path).unwrap().states;
    assert_eq!(all.len() as u64, n);
    let mut kept_counts = Vec::new();
    for fraction in [0.3, 0.55, 0.8, 0.999] {
        let cut = d.join(format!("cut_{fraction}.mcap.partial"));
        std::fs::write(&cut, &whole[..(whole.len() as f64 * fraction) as usize]).unwrap();
        let s = recorder::salvage(&cut).unwrap();
        assert!(s.cut_bytes > 0 && s.records > 2, "{fraction}: {s:?}");
        let back = Recording::read(&cut).unwrap_or_else(|e| panic!("{fraction}: {e}"));
        let got = back.states.len();
        assert!(got > 0 && got <= all.len(), "{fraction}: {got}");
        assert_eq!(
            back.states[..],
            all[..got],
            "{fraction}: the first {got} states"
        );
        kept_counts.push(got);
    }
    // More of the file, more of the run; the last cut (in the summary) keeps every message.
    assert!(
        kept_counts.windows(2).all(|w| w[0] < w[1]),
        "{kept_counts:?}"
    );
    assert_eq!(*kept_counts.last().unwrap(), all.len());
    // Cut inside the header record: valid, empty.
    let tiny = d.join("tiny.mcap.partial");
    std::fs::write(&tiny, &whole[..12]).unwrap();
    recorder::salvage(&tiny).unwrap();
    assert_eq!(Recording::read(&tiny).unwrap().states.len(), 0);
    // Not MCAP: refused, left as it was.
    let other = d.join("notes.txt");
    std::fs::write(&other, b"not a recording").unwrap();
    let e = recorder::salvage(&other).unwrap_err().to_string();
    assert!(e.contains("not an MCAP recording"), "{e}");
    assert_eq!(std::fs::read(&other).unwrap(), b"not a recording");
    let _ = std::fs::remove_dir_all(&d);
}
