//! `bench controller`: the controller's cycle compute time (estimator + reference filter + PID +
//! allocation) per allocator, in closed loop with the plant library's simple 3-DOF model under a
//! slowly rotating environment force, the cost of each estimator's update alone, and the heap
//! allocations per cycle.

use std::path::Path;
use std::time::{Duration, Instant};

use controller::allocation::{AllocatorKind, ThrusterGeometry};
use controller::dp::DpController;
use controller::observer::{EstimatorKind, ObserverSettings, StateEstimator};
use controller::params::{ControllerParams, ParamInput};
use hdrhistogram::Histogram;
use plant_sim::lowfreq::LowFrequencyModel;
use plant_sim::thrusters::ThrusterBank;
use serde::Serialize;
use shared_types::config::VesselConfig;
use shared_types::frames::ned_to_body_planar;
use shared_types::{validity, VesselState};

use crate::report::Distribution;
use fixed_rate::alloc_counter;

#[derive(Debug, Serialize)]
pub struct ControllerCost {
    /// The allocator, or `estimator <name>` for an estimator's update alone.
    pub allocator: String,
    pub cycles: u64,
    pub compute_us: Distribution,
    pub mean_qp_iterations: f64,
    pub allocations_per_cycle_mean: f64,
    pub allocations_per_cycle_max: u64,
    pub bytes_per_cycle_mean: f64,
    pub allocation_counting: bool,
    /// With a pause between cycles: the same allocator's cycles back to back, measured in the
    /// same run, for the ratio of the live (paused) cost to it.
    pub back_to_back_us: Option<Distribution>,
    /// With a pause between cycles, the cycle is rehearsed on a second controller just
    /// before it, as the controller process does in its spin window (`Task::warm_up`); this is
    /// the same allocator paused without that rehearsal (QP only).
    pub unrehearsed_us: Option<Distribution>,
}

/// Goal for the QP cycle's p99, back to back (µs).
pub const QP_P99_GOAL_US: f64 = 40.0;
/// Goal for a live cycle (asleep between cycles) against back to back, p50.
pub const LIVE_RATIO_GOAL: f64 = 1.5;

/// Each allocator's closed-loop cycle `cycles` times; with `pause`, the thread sleeps that long
/// between cycles as a live loop does (its caches then go cold between cycles, as live).
pub fn measure(
    vessel_file: &Path,
    plant_file: &Path,
    cycles: u64,
    pause: Duration,
) -> anyhow::Result<Vec<ControllerCost>> {
    let vessel = VesselConfig::load(vessel_file)?;
    let geometry = ThrusterGeometry::from_vessel(&vessel)?;
    let model = controller::process::observer_model(&vessel, plant_file)?;
    let counting = alloc_counter::installed();
    let mut results = Vec::new();
    for kind in EstimatorKind::ALL {
        results.push(estimator_cost(kind, model, cycles, counting)?);
    }
    for kind in AllocatorKind::ALL {
        let cost = |pause, rehearse| {
            allocator_cost(
                kind, &vessel, &geometry, model, cycles, pause, rehearse, counting,
            )
        };
        let paused = !pause.is_zero();
        let mut r = cost(pause, paused)?;
        if paused {
            r.back_to_back_us = Some(cost(Duration::ZERO, false)?.compute_us);
            if kind == AllocatorKind::TaylorQp {
                r.unrehearsed_us = Some(cost(pause, false)?.compute_us);
            }
        }
        results.push(r);
    }
    Ok(results)
}

/// One allocator's closed-loop cycle `cycles` times (after a warm-up), asleep `pause` between;
/// with `rehearse`, each cycle is first rehearsed on a second controller (not timed).
#[allow(clippy::too_many_arguments)]
fn allocator_cost(
    kind: AllocatorKind,
    vessel: &VesselConfig,
    geometry: &[ThrusterGeometry],
    model: controller::observer::ObserverModel,
    cycles: u64,
    pause: Duration,
    rehearse: bool,
    counting: bool,
) -> anyhow::Result<ControllerCost> {
    let h = 0.1;
    let mut params = ControllerParams::defaults(geometry);
    params.estimator = EstimatorKind::Passive;
    let mut dp = DpController::new(geometry.to_vec(), params, h, true, model)?;
    dp.set_param("algorithm.allocator", ParamInput::Text(kind.name()))
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut rehearsal = DpController::new(geometry.to_vec(), dp.params().clone(), h, true, model)?;
    let mut model = LowFrequencyModel::new(vessel);
    let mut bank = ThrusterBank::new(vessel);
    let mut hist = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3)?;
    let (mut iterations, mut allocs, mut bytes, mut max_allocs) = (0u64, 0u64, 0u64, 0u64);
    let warmup = 200;
    let mut state = VesselState {
        validity: validity::ALL,
        ..Default::default()
    };
    for k in 0..(cycles + warmup) {
        let t = k as f64 * h;
        state.eta = [model.eta[0], model.eta[1], 0.0, 0.0, 0.0, model.eta[2]];
        state.header.vessel_time_s = t;
        state.header.host_time_ns = shared_types::time::monotonic_ns();
        let inputs = controller::dp::CycleInputs {
            state: Some(&state),
            now_ns: state.header.host_time_ns,
            ..Default::default()
        };
        if rehearse {
            let _ = rehearsal.run_cycle(&inputs);
        }
        let (a0, b0) = alloc_counter::counts();
        let start = Instant::now();
        let out = dp.run_cycle(&inputs);
        let ns = start.elapsed().as_nanos() as u64;
        let (a1, b1) = alloc_counter::counts();
        if k >= warmup {
            hist.saturating_record(ns.max(1));
            iterations += out.telemetry.allocation_iterations as u64;
            allocs += a1 - a0;
            bytes += b1 - b0;
            max_allocs = max_allocs.max(a1 - a0);
        }
        // The environment turns once every 10 minutes of vessel time: 150 kN.
        let beta = t / 600.0 * std::f64::consts::TAU;
        let (ex, ey) = ned_to_body_planar(model.eta[2], 150e3 * beta.cos(), 150e3 * beta.sin());
        bank.command(&out.command);
        for _ in 0..2 {
            bank.step(h / 2.0);
            let f = bank.force();
            model.step(h / 2.0, [f[0] + ex, f[1] + ey, f[2] + 10.0 * ey]);
        }
        if !pause.is_zero() && k >= warmup {
            std::thread::sleep(pause);
        }
    }
    let n = cycles.max(1) as f64;
    Ok(ControllerCost {
        allocator: kind.name().to_string(),
        cycles,
        compute_us: Distribution::from_ns(&hist),
        mean_qp_iterations: iterations as f64 / n,
        allocations_per_cycle_mean: allocs as f64 / n,
        allocations_per_cycle_max: max_allocs,
        bytes_per_cycle_mean: bytes as f64 / n,
        allocation_counting: counting,
        back_to_back_us: None,
        unrehearsed_us: None,
    })
}

/// One estimator's update alone, on a pose with wave-frequency motion and a slow drift.
fn estimator_cost(
    kind: EstimatorKind,
    model: controller::observer::ObserverModel,
    cycles: u64,
    counting: bool,
) -> anyhow::Result<ControllerCost> {
    let settings = ObserverSettings::defaults();
    let mut est = StateEstimator::new(model, &settings);
    let mut hist = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3)?;
    let (mut allocs, mut bytes, mut max_allocs) = (0u64, 0u64, 0u64);
    let warmup = 200;
    let h = 0.1;
    let mut sink = 0.0;
    for k in 0..(cycles + warmup) {
        let t = k as f64 * h;
        let y = [
            0.3 * (0.78 * t).sin() + 1e-3 * t,
            0.2 * (0.8 * t + 1.0).cos(),
            0.01 * (0.75 * t).sin(),
        ];
        let (a0, b0) = alloc_counter::counts();
        let start = Instant::now();
        let e = est.update(kind, h, Some(&y), [1e4, -2e4, 1e5], &settings);
        let ns = start.elapsed().as_nanos() as u64;
        let (a1, b1) = alloc_counter::counts();
        sink += e.eta[0];
        if k >= warmup {
            hist.saturating_record(ns.max(1));
            allocs += a1 - a0;
            bytes += b1 - b0;
            max_allocs = max_allocs.max(a1 - a0);
        }
    }
    std::hint::black_box(sink);
    let n = cycles.max(1) as f64;
    Ok(ControllerCost {
        allocator: format!("estimator {}", kind.name()),
        cycles,
        compute_us: Distribution::from_ns(&hist),
        mean_qp_iterations: 0.0,
        allocations_per_cycle_mean: allocs as f64 / n,
        allocations_per_cycle_max: max_allocs,
        bytes_per_cycle_mean: bytes as f64 / n,
        allocation_counting: counting,
        back_to_back_us: None,
        unrehearsed_us: None,
    })
}

pub fn table(results: &[ControllerCost]) -> String {
    let mut s = String::from(
        "controller cycle (passive estimator + reference filter + PID + allocation), closed loop, and each estimator's update alone, µs\n",
    );
    s += &format!(
        "{:<16} {:>8} {:>8} {:>8} {:>8} {:>9} {:>12} {:>12}\n",
        "allocator", "p50", "p99", "p99.9", "max", "QP iter", "allocs/cyc", "max allocs"
    );
    for r in results {
        s += &format!(
            "{:<16} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>9.1} {:>12.2} {:>12}\n",
            r.allocator,
            r.compute_us.p50,
            r.compute_us.p99,
            r.compute_us.p999,
            r.compute_us.max,
            r.mean_qp_iterations,
            r.allocations_per_cycle_mean,
            r.allocations_per_cycle_max
        );
    }
    for r in results
        .iter()
        .filter(|r| r.allocator == AllocatorKind::TaylorQp.name())
    {
        let met = |ok: bool| if ok { "met" } else { "not met" };
        match &r.back_to_back_us {
            None => {
                s += &format!(
                    "goals: {} p99 {:.1} µs (goal ≤ {QP_P99_GOAL_US} µs: {}); allocations per cycle {} at most (goal 0: {})\n",
                    r.allocator,
                    r.compute_us.p99,
                    met(r.compute_us.p99 <= QP_P99_GOAL_US),
                    r.allocations_per_cycle_max,
                    met(r.allocations_per_cycle_max == 0),
                );
            }
            Some(b) => {
                let ratio = r.compute_us.p50 / b.p50.max(1e-9);
                let cold = r
                    .unrehearsed_us
                    .map(|c| {
                        format!(
                            ", without the rehearsal {:.1} µs ({:.2}×)",
                            c.p50,
                            c.p50 / b.p50.max(1e-9)
                        )
                    })
                    .unwrap_or_default();
                s += &format!(
                    "goals: {} live (asleep between cycles, rehearsed as the controller process does) p50 {:.1} µs against back to back {:.1} µs: {ratio:.2}× (goal ≤ {LIVE_RATIO_GOAL}×: {}){cold}; back to back p99 {:.1} µs (goal ≤ {QP_P99_GOAL_US} µs: {})\n",
                    r.allocator,
                    r.compute_us.p50,
                    b.p50,
                    met(ratio <= LIVE_RATIO_GOAL),
                    b.p99,
                    met(b.p99 <= QP_P99_GOAL_US),
                );
            }
        }
    }
    if results.iter().any(|r| !r.allocation_counting) {
        s += "(allocation counting is off: the counting allocator is not installed in this binary)\n";
    }
    s
}
