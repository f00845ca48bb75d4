//! `bench plant`: cost of one plant step at default fidelity on one core, and the real-time
//! factor (vessel seconds simulated per wall second).

use std::path::Path;
use std::time::Instant;

use hdrhistogram::Histogram;
use plant_sim::plant::Plant;
use serde::Serialize;
use shared_types::config::VesselConfig;
use shared_types::ThrustCommand;

use crate::report::Distribution;

#[derive(Debug, Serialize)]
pub struct PlantCost {
    pub model: String,
    pub dt_s: f64,
    pub steps: u64,
    pub step_us: Distribution,
    pub real_time_factor: f64,
    /// Heap allocations over all steps, and the most in one step.
    pub allocations: u64,
    pub allocations_per_step_max: u64,
    pub allocation_counting: bool,
}

pub fn measure(
    vessel_file: &Path,
    plant_file: &Path,
    environment: &Path,
    steps: u64,
    dt_s: f64,
) -> anyhow::Result<PlantCost> {
    let vessel = VesselConfig::load(vessel_file)?;
    let _ = fixed_rate::realtime::pin_to_core(0);
    let mut plant = Plant::from_files(vessel_file, plant_file, Some(environment), dt_s)?;
    let mut cmd = ThrustCommand {
        thruster_count: vessel.thrusters.len() as u32,
        ..Default::default()
    };
    for (i, t) in vessel.thrusters.iter().enumerate() {
        cmd.thrust_n[i] = 0.3 * t.max_thrust_n;
        cmd.azimuth_rad[i] = t.fixed_azimuth_rad;
    }
    plant.command(&cmd);
    let mut h = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3)?;
    let (mut allocations, mut most) = (0u64, 0u64);
    let wall = Instant::now();
    for _ in 0..steps {
        let (a0, _) = fixed_rate::alloc_counter::counts();
        let t0 = Instant::now();
        plant.step();
        h.saturating_record((t0.elapsed().as_nanos() as u64).max(1));
        let (a1, _) = fixed_rate::alloc_counter::counts();
        allocations += a1 - a0;
        most = most.max(a1 - a0);
    }
    let wall_s = wall.elapsed().as_secs_f64().max(1e-9);
    std::hint::black_box(plant.state());
    Ok(PlantCost {
        model: format!(
            "6-DOF Cummins ({} kernel samples, {} couplings) + 200-component waves + drift + wind + current + thrusters",
            plant.model().kernel().samples.len(),
            plant.model().kernel().pairs.len()
        ),
        dt_s,
        steps,
        step_us: Distribution::from_ns(&h),
        real_time_factor: steps as f64 * dt_s / wall_s,
        allocations,
        allocations_per_step_max: most,
        allocation_counting: fixed_rate::alloc_counter::installed(),
    })
}

/// Goals of a plant step with every fidelity feature on: p50 (µs) and vessel s per wall s.
pub const STEP_P50_GOAL_US: f64 = 10.0;
pub const REAL_TIME_GOAL: f64 = 5000.0;

pub fn table(p: &PlantCost) -> String {
    let allocs = if p.allocation_counting {
        format!(
            "{} ({} at most in one step)",
            p.allocations, p.allocations_per_step_max
        )
    } else {
        "not counted (the counting allocator is not installed in this binary)".into()
    };
    let met = |ok: bool| if ok { "met" } else { "not met" };
    format!(
        "plant step ({}, dt {} s), µs\n{:>8} {:>8} {:>8} {:>8} {:>14}\n{:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>13.0}×\nheap allocations in {} steps: {allocs}\ngoals: p50 {:.2} µs (goal < {STEP_P50_GOAL_US} µs: {}), real time {:.0}× (goal ≥ {REAL_TIME_GOAL}×: {})\n",
        p.model, p.dt_s, "p50", "p99", "p99.9", "max", "real time", p.step_us.p50, p.step_us.p99, p.step_us.p999, p.step_us.max, p.real_time_factor, p.steps,
        p.step_us.p50, met(p.step_us.p50 < STEP_P50_GOAL_US), p.real_time_factor, met(p.real_time_factor >= REAL_TIME_GOAL),
    )
}
