//! `bench controller`: the controller's cycle compute time (estimator + reference filter + PID +
//! allocation) per allocator, in closed loop with the plant library's simple 3-DOF model under a
//! slowly rotating environment force, the cost of each estimator's update alone, and the heap
//! allocations per cycle.

use std::path::Path;
use std::time::Instant;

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
}

/// Each allocator's closed-loop cycle `cycles` times; with `pause`, the thread sleeps that long
/// between cycles as a live loop does (its caches then go cold between cycles, as live).
pub fn measure(
    vessel_file: &Path,
    plant_file: &Path,
    cycles: u64,
    pause: std::time::Duration,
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
        let h = 0.1;
        let mut params = ControllerParams::defaults(&geometry);
        params.estimator = EstimatorKind::Passive;
        let mut dp = DpController::new(geometry.clone(), params, h, true, model)?;
        dp.set_param("algorithm.allocator", ParamInput::Text(kind.name()))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut model = LowFrequencyModel::new(&vessel);
        let mut bank = ThrusterBank::new(&vessel);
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
            let (a0, b0) = alloc_counter::counts();
            let start = Instant::now();
            let out = dp.run_cycle(&controller::dp::CycleInputs {
                state: Some(&state),
                now_ns: state.header.host_time_ns,
                ..Default::default()
            });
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
        results.push(ControllerCost {
            allocator: kind.name().to_string(),
            cycles,
            compute_us: Distribution::from_ns(&hist),
            mean_qp_iterations: iterations as f64 / n,
            allocations_per_cycle_mean: allocs as f64 / n,
            allocations_per_cycle_max: max_allocs,
            bytes_per_cycle_mean: bytes as f64 / n,
            allocation_counting: counting,
        });
    }
    Ok(results)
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
    if results.iter().any(|r| !r.allocation_counting) {
        s += "(allocation counting is off: the counting allocator is not installed in this binary)\n";
    }
    s
}
