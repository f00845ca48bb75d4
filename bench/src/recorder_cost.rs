//! `bench recorder`: what recording costs per message (JSON encoding, compression and writing,
//! amortised) and how many bytes a message takes on disk, per topic.

use std::time::Instant;

use hdrhistogram::Histogram;
use recorder::{Recordable, Recorder, RecordingMeta, TimeBase};

use crate::report::Distribution;
use serde::Serialize;
use shared_types::{
    ControllerTelemetry, EnvironmentTruth, StateEstimate, ThrustCommand, ThrusterFeedback,
    VesselState,
};

#[derive(Debug, Serialize)]
pub struct RecorderCost {
    pub topic: String,
    pub messages: u64,
    /// Wall time of each `record` call (µs): encoding and buffering; a call that closes a chunk
    /// also compresses and writes it (the tail). The mean includes finishing the file.
    pub record_us: Distribution,
    pub us_per_message: f64,
    /// File bytes per message (zstd chunks, summary included).
    pub bytes_per_message: f64,
}

/// A message with every number set to something that changes with `k`, as in a run.
fn varied<T: Recordable>(k: u64, fill: impl Fn(&mut T, f64)) -> T {
    let mut m = T::default();
    let h = m.header_mut();
    h.seq = k + 1;
    h.vessel_time_s = k as f64 * 0.1;
    h.host_time_ns = 1_000_000_000 + k * 100_000_000;
    fill(&mut m, (k as f64 * 0.37).sin());
    m
}

fn one<T: Recordable>(messages: u64, fill: impl Fn(&mut T, f64)) -> anyhow::Result<RecorderCost> {
    let dir = std::env::temp_dir().join(format!("hf_bench_rec_{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let path = dir.join(format!("{}.mcap", T::TOPIC));
    let mut rec = Recorder::create(&path, &RecordingMeta::new(TimeBase::Vessel))?;
    let batch: Vec<T> = (0..messages).map(|k| varied(k, &fill)).collect();
    let mut h = Histogram::<u64>::new_with_bounds(1, 10_000_000_000, 3)?;
    let t0 = Instant::now();
    for m in &batch {
        let t = Instant::now();
        rec.record(m)?;
        h.saturating_record((t.elapsed().as_nanos() as u64).max(1));
    }
    rec.finish()?;
    let us = t0.elapsed().as_secs_f64() * 1e6 / messages as f64;
    let bytes = std::fs::metadata(&path)?.len() as f64 / messages as f64;
    let _ = std::fs::remove_dir_all(&dir);
    Ok(RecorderCost {
        topic: T::TOPIC.into(),
        messages,
        record_us: Distribution::from_ns(&h),
        us_per_message: us,
        bytes_per_message: bytes,
    })
}

pub fn measure(messages: u64) -> anyhow::Result<Vec<RecorderCost>> {
    Ok(vec![
        one::<VesselState>(messages, |m, x| {
            m.eta = [x * 3.0, x * 2.0, x * 0.1, x * 0.01, x * 0.02, x];
            m.nu = [x; 6];
            m.validity = 63;
        })?,
        one::<ThrustCommand>(messages, |m, x| {
            m.thruster_count = 4;
            m.thrust_n[..4].copy_from_slice(&[x * 1e5, x * 2e5, -x * 1e5, x * 3e5]);
            m.azimuth_rad[..4].copy_from_slice(&[1.57, x, x * 0.5, 0.0]);
        })?,
        one::<ThrusterFeedback>(messages, |m, x| {
            m.thruster_count = 4;
            m.thrust_n[..4].copy_from_slice(&[x * 1e5, x * 2e5, -x * 1e5, x * 3e5]);
            m.rpm[..4].copy_from_slice(&[x * 100.0, x * 90.0, x * 80.0, x * 70.0]);
        })?,
        one::<ControllerTelemetry>(messages, |m, x| {
            m.tau_demanded = [x * 1e5, x * 2e5, x * 1e7];
            m.tau_achieved = m.tau_demanded;
            m.eta_desired = [x; 3];
            m.compute_time_ns = 120_000 + (x * 1e4) as u64;
        })?,
        one::<StateEstimate>(messages, |m, x| {
            m.eta = [x; 3];
            m.bias = [x * 1e4; 3];
            m.wave = [x * 0.3; 3];
        })?,
        one::<EnvironmentTruth>(messages, |m, x| {
            m.tau_wave_first_order = [x * 1e6; 6];
            m.tau_wind = [x * 1e4; 6];
        })?,
    ])
}

pub fn table(r: &[RecorderCost]) -> String {
    let mut s = format!(
        "recording cost per message ({} messages per topic; JSON + zstd + write), µs\n{:<22} {:>9} {:>9} {:>9} {:>9} {:>14}\n",
        r.first().map(|x| x.messages).unwrap_or(0),
        "topic",
        "p50",
        "p99",
        "max",
        "mean",
        "bytes/message"
    );
    for x in r {
        s += &format!(
            "{:<22} {:>9.2} {:>9.2} {:>9.0} {:>9.2} {:>14.1}\n",
            x.topic,
            x.record_us.p50,
            x.record_us.p99,
            x.record_us.max,
            x.us_per_message,
            x.bytes_per_message
        );
    }
    s
}
