//! The static balance of a capability analysis, by the controller's own allocator: can the
//! thrusters, within their limits and forbidden sectors, give the demanded [X, Y, N]?
//!
//! The allocator is the one that runs in the DP loop: a QP linearised about the previous
//! solution, so a static answer is its fixed point, reached by stepping it with the rates and
//! the change penalties switched off. It is started from the previous direction's answer, from
//! idle, and with every azimuth along the demand; the demand holds if any start meets it.

use controller::allocation::{
    Actuation, AllocationSettings, Allocator, AllocatorKind, ThrusterGeometry,
};
use shared_types::config::VesselConfig;

use crate::error::CapabilityError;

/// Allocator steps per start.
const STEPS_PER_START: usize = 100;
const STALL_STEPS: usize = 15;
/// One step (s) with the rates of [`geometry`]: full thrust in one step, azimuths
/// [`AZIMUTH_STEP_RAD`] — small enough that the linearisation about the previous angle holds
/// (with larger steps the azimuths cycle about the answer).
const STEP_S: f64 = 5.0;
const AZIMUTH_STEP_RAD: f64 = 0.1;
/// What "balanced" means: each force row within 1 % of the demanded horizontal force (at
/// least 1 kN), the moment within 1 % of the demanded moment (at least 50 kN·m).
const FORCE_TOLERANCE: (f64, f64) = (0.01, 1e3);
const MOMENT_TOLERANCE: (f64, f64) = (0.01, 50e3);

/// Limits of one balance: per thruster, the effective thrust ahead and astern (N); a lost
/// thruster has none.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustLimits {
    pub ahead_n: Vec<f64>,
    pub astern_n: Vec<f64>,
    pub lost: Vec<bool>,
    /// Forbidden sector per thruster (at most one; see `thrust::interaction_sectors`).
    pub sectors: Vec<Vec<[f64; 2]>>,
}

#[derive(Debug, Clone, Copy)]
pub struct Balance {
    pub holds: bool,
    pub actuation: Actuation,
    /// Demanded − achieved (SI).
    pub residual: [f64; 3],
}

pub fn within_tolerance(demand: [f64; 3], residual: [f64; 3]) -> bool {
    let f = demand[0].hypot(demand[1]);
    let ft = (FORCE_TOLERANCE.0 * f).max(FORCE_TOLERANCE.1);
    let mt = (MOMENT_TOLERANCE.0 * demand[2].abs()).max(MOMENT_TOLERANCE.1);
    residual[0].abs() <= ft && residual[1].abs() <= ft && residual[2].abs() <= mt
}

/// The allocator's thruster table for `limits`: the vessel's layout and rates, the limits'
/// thrust and sectors, rates set for [`STEP_S`].
pub fn geometry(
    vessel: &VesselConfig,
    limits: &ThrustLimits,
) -> Result<Vec<ThrusterGeometry>, CapabilityError> {
    let mut v = vessel.clone();
    for (i, t) in v.thrusters.iter_mut().enumerate() {
        t.max_thrust_n = limits.ahead_n[i].max(1.0);
        t.max_astern_thrust_n = limits.astern_n[i];
        t.forbidden_sectors_rad = limits.sectors[i].clone();
        t.thrust_rate_n_per_s = t.max_thrust_n.max(t.max_astern_thrust_n) / STEP_S;
        if t.is_rotatable() {
            t.slew_rate_rad_per_s = AZIMUTH_STEP_RAD / STEP_S;
        }
    }
    Ok(ThrusterGeometry::from_vessel(&v)?)
}

/// Balances `demand` [X, Y, N] (SI, body frame) within `limits`, starting first from `warm`.
pub fn balance(
    vessel: &VesselConfig,
    limits: &ThrustLimits,
    demand: [f64; 3],
    warm: Option<&Actuation>,
) -> Result<Balance, CapabilityError> {
    let g = geometry(vessel, limits)?;
    let mut settings = AllocationSettings::defaults(&g);
    settings.slack_weight = [1e4; 3];
    settings.thrust_change_weight = 0.0;
    // A little azimuth damping, and no singularity avoidance (it moves azimuths for its own
    // sake): the fixed point is then the balance itself.
    settings.azimuth_change_weight = 100.0;
    settings.singularity_weight = 0.0;
    for (i, lost) in limits.lost.iter().enumerate() {
        if *lost {
            settings.max_thrust_n[i] = 0.0;
        }
    }
    let idle = Actuation::idle(&g);
    // Azimuths along the demand, and across it either way (a start beside a forbidden sector
    // or a local optimum of the linearised QP).
    let bearing = demand[1].atan2(demand[0]);
    let turned = |offset: f64| {
        let mut a = idle;
        for (i, t) in g.iter().enumerate() {
            if t.rotatable {
                a.azimuth_rad[i] = t.normalise_azimuth(bearing + offset);
            }
        }
        a
    };
    let mut starts = Vec::with_capacity(5);
    if let Some(w) = warm {
        let mut w = *w;
        for (i, lost) in limits.lost.iter().enumerate() {
            if *lost {
                w.thrust_n[i] = 0.0;
            }
        }
        starts.push(w);
    }
    starts.extend([
        idle,
        turned(0.0),
        turned(std::f64::consts::FRAC_PI_2),
        turned(-std::f64::consts::FRAC_PI_2),
    ]);
    let mut allocator = Allocator::new(g)?;
    let mut best: Option<Balance> = None;
    let size = |r: [f64; 3]| r[0].hypot(r[1]) + r[2].abs() / 50.0;
    for start in starts {
        allocator.set_actuation(start);
        // A start that has not come 1 % closer in STALL_STEPS steps has converged elsewhere.
        let (mut closest, mut since) = (f64::INFINITY, 0);
        for _ in 0..STEPS_PER_START {
            let o = allocator.allocate(AllocatorKind::PowerCone, demand, STEP_S, &settings);
            let now = Balance {
                holds: within_tolerance(demand, o.error),
                actuation: *allocator.actuation(),
                residual: o.error,
            };
            if now.holds {
                return Ok(now);
            }
            // Otherwise keep the closest (force in N plus moment over a 50 m arm).
            let s = size(now.residual);
            if best.as_ref().map(|b| s < size(b.residual)).unwrap_or(true) {
                best = Some(now);
            }
            if s < 0.99 * closest {
                (closest, since) = (s, 0);
            } else {
                since += 1;
                if since >= STALL_STEPS {
                    break;
                }
            }
        }
    }
    Ok(best.expect("at least one start"))
}
