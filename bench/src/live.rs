//! `bench live`: attaches to a running set (sim or basin) and reports the live loops' wake-up
//! lateness, compute time and deadline misses (from their `LoopHealth` messages), and the
//! state → command latency from the messages' own timestamps (host time at which the command
//! was produced minus host time of the state it answered, matched by vessel time), beside two
//! raw iceoryx2 event round trips: one paced like the set's own hop during the window, one
//! back to back after it.

use std::collections::{BTreeMap, VecDeque};
use std::path::Path;
use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use serde::Serialize;
use shared_types::config::{ProcessSetConfig, Program};
use shared_types::ipc::{
    self, CONTROLLER_TELEMETRY, LOOP_HEALTH, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE,
};
use shared_types::LoopHealth;

use crate::ipc_latency::{Placement, RoundTrips, Transport};
use crate::report::Distribution;

#[derive(Debug, Serialize)]
pub struct LiveLoop {
    pub name: String,
    pub rate_hz: f64,
    pub cycles: u64,
    pub deadline_misses: u64,
    pub skipped_cycles: u64,
    pub lateness_p50_us: f64,
    pub lateness_p99_us: f64,
    pub lateness_max_us: f64,
    pub compute_p50_us: f64,
    pub compute_p99_us: f64,
    pub compute_max_us: f64,
    /// Heap allocations inside the loop's cycles since it started; null when not counted.
    pub cycle_allocations: Option<u64>,
}

#[derive(Debug, Serialize)]
pub struct StageCost {
    pub stage: &'static str,
    pub us: Distribution,
}

#[derive(Debug, Serialize)]
pub struct LiveReport {
    pub seconds: f64,
    pub loops: Vec<LiveLoop>,
    pub state_to_command_us: Distribution,
    pub controller_compute_us: Distribution,
    /// The controller's compute split by stage (`shared_types::CONTROLLER_STAGES`).
    pub controller_stages_us: Vec<StageCost>,
    /// The chain from a measurement to the thrusters, in wall (model-scale) time: measurement
    /// (QTM datagram arrival) → state published, command → PLC write acknowledged, measurement
    /// → PLC write. Empty where the set has no such stage (a plant is its own measurement; the
    /// sim writes no PLC).
    pub measurement_to_state_us: Option<Distribution>,
    pub command_to_plc_write_us: Option<Distribution>,
    pub measurement_to_plc_write_us: Option<Distribution>,
    /// √λ of `--froude-scale` (vessel time per wall second in the basin; 1 in the sim).
    pub vessel_time_per_wall_s: f64,
    /// The raw iceoryx2 event round trip between two processes, back to back, measured right
    /// after the window on the same machine (None with `--raw-rounds 0`).
    pub raw_iceoryx2_round_trip_us: Option<Distribution>,
    /// The same round trip during the window, one per controller period, placed as the
    /// set's state → command hop ([`PacedRawRoundTrip`]).
    pub raw_iceoryx2_round_trip_paced: Option<PacedRawRoundTrip>,
    pub states_received: u64,
    pub commands_received: u64,
    pub state_sequence_gaps: u64,
}

/// A raw round trip as the set's own hop sees it: one per controller period, the ping side on
/// the state source's core, the echo on the controller's, each one priority below its loop
/// (the set's loops preempt the measurement, not the other way round).
#[derive(Debug, Serialize)]
pub struct PacedRawRoundTrip {
    pub period_us: f64,
    pub ping: Placement,
    pub echo: Placement,
    pub round_trip_us: Distribution,
}

/// The paced round trips for `set` over `seconds`: the state's source is its plant simulator
/// or gateway, the consumer its controller.
fn paced_plan(set: &Path, seconds: f64) -> anyhow::Result<RoundTrips> {
    let set = ProcessSetConfig::load(set)?;
    let find = |what: &str, programs: &[Program]| {
        set.processes
            .iter()
            .find(|p| programs.contains(&p.program))
            .ok_or_else(|| {
                anyhow::anyhow!("{}: no {what} process in the set", set.source.display())
            })
    };
    let controller = find("controller", &[Program::Controller])?;
    let source = find(
        "plant-sim or hw-gateway",
        &[Program::PlantSim, Program::HwGateway],
    )?;
    let below = |p: Option<i32>| p.map(|p| (p - 1).max(1));
    let period = Duration::from_secs_f64(1.0 / controller.rate_hz);
    Ok(RoundTrips {
        transport: Transport::Iceoryx2Event,
        rounds: ((seconds / period.as_secs_f64()) as u64)
            .saturating_sub(3)
            .max(1),
        pace: Some(period),
        ping: Placement {
            core: source.core,
            priority: below(source.priority),
        },
        echo: Placement {
            core: controller.core,
            priority: below(controller.priority),
        },
    })
}

pub fn measure(
    prefix: &str,
    seconds: f64,
    raw_rounds: u64,
    froude_scale: f64,
    set: &Path,
) -> anyhow::Result<LiveReport> {
    if !(froude_scale.is_finite() && froude_scale >= 1.0) {
        anyhow::bail!("--froude-scale must be ≥ 1 (1 for the sim), got {froude_scale}");
    }
    if !(seconds.is_finite() && seconds > 0.0) {
        anyhow::bail!("--seconds must be > 0, got {seconds}");
    }
    let plan = paced_plan(set, seconds)?;
    // Its own thread: it pins and prioritises itself, and keeps its own pace.
    let paced = (raw_rounds > 0).then(|| {
        std::thread::spawn(move || {
            crate::ipc_latency::measure_one(&plan).map(|run| PacedRawRoundTrip {
                period_us: plan.pace.unwrap_or_default().as_secs_f64() * 1e6,
                // Where the two sides ran, not where they were asked to.
                ping: run.ping,
                echo: run.echo,
                round_trip_us: Distribution::from_ns(&run.histogram),
            })
        })
    });
    let config = ipc::config_for_prefix(prefix)?;
    let node = ipc::create_node(&ipc::tool_node_name("bench-live"), &config)?;
    let mut health = LOOP_HEALTH.subscriber(&node)?;
    let mut states = VESSEL_STATE.subscriber(&node)?;
    let mut commands = THRUST_COMMAND.subscriber(&node)?;
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node)?;
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node)?;
    let new_histogram = || Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3);
    let mut to_state = new_histogram()?;
    let mut to_write = new_histogram()?;
    let mut chain = new_histogram()?;
    let mut latency = Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3)?;
    let mut compute = Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3)?;
    let mut stages = shared_types::CONTROLLER_STAGES
        .map(|_| Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3));
    for h in &mut stages {
        if let Err(e) = h {
            anyhow::bail!("stage histogram: {e}");
        }
    }
    let mut stages = stages.map(|h| h.expect("checked above"));
    let mut loops: BTreeMap<String, LoopHealth> = BTreeMap::new();
    // Recent states: (vessel time, host time).
    let mut recent: VecDeque<(f64, u64)> = VecDeque::with_capacity(512);
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    while Instant::now() < end {
        health.drain(|h| {
            loops.insert(h.name().to_string(), *h);
        })?;
        states.drain(|s| {
            // A state measured before it was published (a basin state: its QTM datagram).
            if s.header.source_time_ns < s.header.host_time_ns {
                to_state.saturating_record(s.header.host_time_ns - s.header.source_time_ns);
            }
            if recent.len() == 512 {
                recent.pop_front();
            }
            recent.push_back((s.header.vessel_time_s, s.header.host_time_ns));
        })?;
        commands.drain(|c| {
            if let Some((_, state_ns)) = recent
                .iter()
                .rev()
                .find(|(t, _)| *t == c.header.vessel_time_s)
            {
                latency.saturating_record(c.header.host_time_ns.saturating_sub(*state_ns).max(1));
            }
        })?;
        feedback.drain(|f| {
            if f.written_ns > 0 && f.command_host_ns > 0 {
                to_write.saturating_record(f.written_ns.saturating_sub(f.command_host_ns).max(1));
                chain
                    .saturating_record(f.written_ns.saturating_sub(f.header.source_time_ns).max(1));
            }
        })?;
        telemetry.drain(|t| {
            compute.saturating_record(t.compute_time_ns.max(1));
            for (h, ns) in stages.iter_mut().zip(t.stage_ns) {
                h.saturating_record(ns.max(1));
            }
        })?;
        std::thread::sleep(Duration::from_millis(2));
    }
    if loops.is_empty() {
        anyhow::bail!("no loop of a set with prefix `{prefix}` reported within {seconds} s: is the set running?");
    }
    // The paced yardstick is only the set's hop if `--set` is the running set's file.
    if let (Some(c), Some(pace)) = (loops.get("controller"), plan.pace) {
        let live_ns = c.period_ns as f64;
        if (live_ns - pace.as_nanos() as f64).abs() > 0.01 * live_ns {
            eprintln!(
                "[bench] warning: the running controller's period is {:.0} µs, {}'s {:.0} µs: the paced round trip is not its hop (pass the running set's file with --set)",
                live_ns / 1e3,
                set.display(),
                pace.as_secs_f64() * 1e6
            );
        }
    }
    let us = |ns: u64| ns as f64 / 1e3;
    let paced = match paced {
        Some(t) => Some(
            t.join()
                .map_err(|_| anyhow::anyhow!("the paced round trip thread panicked"))??,
        ),
        None => None,
    };
    let raw = if raw_rounds > 0 {
        let h = crate::ipc_latency::measure_one(&RoundTrips {
            transport: Transport::Iceoryx2Event,
            rounds: raw_rounds,
            pace: None,
            ping: Placement::default(),
            echo: Placement::default(),
        })?
        .histogram;
        Some(Distribution::from_ns(&h))
    } else {
        None
    };
    Ok(LiveReport {
        seconds,
        loops: loops
            .into_values()
            .map(|h| LiveLoop {
                name: h.name().to_string(),
                rate_hz: if h.period_ns > 0 {
                    1e9 / h.period_ns as f64
                } else {
                    0.0
                },
                cycles: h.cycles,
                deadline_misses: h.deadline_misses,
                skipped_cycles: h.skipped_cycles,
                lateness_p50_us: us(h.lateness_p50_ns),
                lateness_p99_us: us(h.lateness_p99_ns),
                lateness_max_us: us(h.lateness_max_ns),
                compute_p50_us: us(h.compute_p50_ns),
                compute_p99_us: us(h.compute_p99_ns),
                compute_max_us: us(h.compute_max_ns),
                cycle_allocations: (h.cycle_allocations != u64::MAX).then_some(h.cycle_allocations),
            })
            .collect(),
        state_to_command_us: Distribution::from_ns(&latency),
        controller_compute_us: Distribution::from_ns(&compute),
        controller_stages_us: shared_types::CONTROLLER_STAGES
            .iter()
            .zip(&stages)
            .map(|(stage, h)| StageCost {
                stage,
                us: Distribution::from_ns(h),
            })
            .collect(),
        raw_iceoryx2_round_trip_us: raw,
        raw_iceoryx2_round_trip_paced: paced,
        measurement_to_state_us: non_empty(&to_state),
        command_to_plc_write_us: non_empty(&to_write),
        measurement_to_plc_write_us: non_empty(&chain),
        vessel_time_per_wall_s: froude_scale.sqrt(),
        states_received: states.received(),
        commands_received: commands.received(),
        state_sequence_gaps: states.sequence_gaps(),
    })
}

/// None for a stage the set does not have (null in the JSON, absent from the table).
fn non_empty(h: &Histogram<u64>) -> Option<Distribution> {
    (!h.is_empty()).then(|| Distribution::from_ns(h))
}

pub fn table(r: &LiveReport) -> String {
    let mut s = format!(
        "live set over {} s (loop figures since each loop started), µs\n",
        r.seconds
    );
    s += &format!(
        "{:<14} {:>8} {:>9} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
        "loop",
        "rate Hz",
        "cycles",
        "misses",
        "late p50",
        "late p99",
        "late max",
        "comp p50",
        "comp p99",
        "comp max",
        "allocs"
    );
    for l in &r.loops {
        s += &format!(
            "{:<14} {:>8.1} {:>9} {:>7} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>10}\n",
            l.name,
            l.rate_hz,
            l.cycles,
            l.deadline_misses,
            l.lateness_p50_us,
            l.lateness_p99_us,
            l.lateness_max_us,
            l.compute_p50_us,
            l.compute_p99_us,
            l.compute_max_us,
            l.cycle_allocations
                .map(|n| n.to_string())
                .unwrap_or_else(|| "n/a".into())
        );
    }
    let k = r.vessel_time_per_wall_s;
    let line = |name: &str, d: &Distribution| {
        let mut l = format!(
            "{name:<26} p50 {:>9.1}  p99 {:>9.1}  p99.9 {:>9.1}  max {:>9.1}  ({} matched)",
            d.p50, d.p99, d.p999, d.max, d.count
        );
        if k != 1.0 {
            l += &format!(
                "; vessel time p50 {:.1}  p99 {:.1}  p99.9 {:.1}  max {:.1}",
                d.p50 * k,
                d.p99 * k,
                d.p999 * k,
                d.max * k
            );
        }
        l + "\n"
    };
    if k != 1.0 {
        s += &format!("latencies in wall (model-scale) µs, and × √λ = {k:.3} in vessel time\n");
    }
    let d = r.state_to_command_us;
    if let Some(m) = &r.measurement_to_state_us {
        s += &line("QTM frame → state", m);
    }
    s += &line("state → command latency", &d);
    if let (Some(w), Some(c)) = (&r.command_to_plc_write_us, &r.measurement_to_plc_write_us) {
        s += &line("command → PLC write", w);
        s += &line("QTM frame → PLC write", c);
    }
    let c = r.controller_compute_us;
    s += &format!(
        "controller cycle compute: p50 {:.1}  p99 {:.1}  max {:.1}\n",
        c.p50, c.p99, c.max
    );
    if r.controller_stages_us
        .iter()
        .any(|st| st.us.count > 0 && st.us.max > 0.001)
    {
        s += "controller stages (p50 / p99):";
        for st in &r.controller_stages_us {
            s += &format!("  {} {:.1} / {:.1}", st.stage, st.us.p50, st.us.p99);
        }
        s += "\n";
    }
    if let Some(p) = &r.raw_iceoryx2_round_trip_paced {
        let raw = p.round_trip_us;
        s += &format!(
            "raw iceoryx2 event round trip, one per {:.0} µs during the window (ping {}, echo {}): p50 {:.1}  p99 {:.1}  p99.9 {:.1}  max {:.1}; state → command p50 = {:.2} × raw p50\n",
            p.period_us,
            p.ping,
            p.echo,
            raw.p50,
            raw.p99,
            raw.p999,
            raw.max,
            d.p50 / raw.p50
        );
    }
    if let Some(raw) = r.raw_iceoryx2_round_trip_us {
        s += &format!(
            "raw iceoryx2 event round trip, back to back after the window: p50 {:.1}  p99 {:.1}  p99.9 {:.1}  max {:.1}; state → command p50 = {:.1} × raw p50\n",
            raw.p50,
            raw.p99,
            raw.p999,
            raw.max,
            d.p50 / raw.p50
        );
    }
    s
}
