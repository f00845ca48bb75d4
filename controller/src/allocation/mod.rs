//! Thrust allocation: from the demanded generalised force τ = [X, Y, N] in {b} to per-thruster
//! thrust u and azimuth α, within every thruster's limits (seed paper; Johansen, Fossen & Berge
//! 2004). Three allocators, selectable while running:
//!
//! - [`AllocatorKind::TaylorQp`]: one convex QP per cycle in (Δu, Δα, s), linearised about the
//!   previous (u₀, α₀), with a Taylor model of the |u|^{3/2} power (module [`qp`]);
//! - [`AllocatorKind::PowerCone`]: the same with the exact |u|^{3/2} as a power cone;
//! - [`AllocatorKind::PseudoInverse`]: a weighted, saturated pseudo-inverse — the fallback
//!   (module [`pseudo_inverse`]).
//!
//! Every QP status other than Solved is handled deterministically: the solution is accepted if
//! its own residuals are small, else the previous command is held, and after
//! [`MAX_HELD_CYCLES`] held cycles the pseudo-inverse answers. Each outcome is counted.
//! Azimuths with a forbidden sector are watched by [`supervisor`], which swings them the long way
//! round when the one-step QP leaves them locked at a sector edge.
//!
//! Internally forces are in kN and the moment row is divided by a length so that the three rows
//! of B(α) have the same units; everything that leaves this module is SI.

pub mod pseudo_inverse;
pub mod qp;
pub mod supervisor;

use std::f64::consts::PI;

use shared_types::config::VesselConfig;
use shared_types::frames::wrap_to_pi;
use shared_types::thrust::configuration_column;
use shared_types::MAX_THRUSTERS;
use thiserror::Error;

/// Newtons per internal force unit.
pub const FORCE_SCALE_N: f64 = 1e3;
/// Held cycles after which an unsolved QP gives way to the pseudo-inverse.
pub const MAX_HELD_CYCLES: u32 = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum AllocatorKind {
    TaylorQp = 0,
    PowerCone = 1,
    PseudoInverse = 2,
}

impl AllocatorKind {
    pub const ALL: [AllocatorKind; 3] = [Self::TaylorQp, Self::PowerCone, Self::PseudoInverse];

    pub fn name(&self) -> &'static str {
        match self {
            Self::TaylorQp => "qp",
            Self::PowerCone => "power-cone",
            Self::PseudoInverse => "pseudo-inverse",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// What happened in one allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum AllocationStatus {
    /// The QP solved.
    Solved = 0,
    /// The QP stopped early (iterations, time, numerics) but its solution met its constraints.
    AcceptedInexact = 1,
    /// The QP's answer was not usable: the previous command was held.
    Held = 2,
    /// The QP failed for too long: the pseudo-inverse answered.
    Fallback = 3,
    /// The pseudo-inverse is the selected allocator.
    PseudoInverse = 4,
    /// The demand was not finite: the previous command was held.
    BadDemand = 5,
    /// A plug-in allocator answered, or the safety layer changed the allocator's command
    /// ([`crate::stage::safety`]).
    Stage = 6,
}

/// Allocation counters since start-up, by outcome.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AllocationCounters {
    pub solved: u64,
    pub accepted_inexact: u64,
    pub held: u64,
    pub fallback: u64,
    pub pseudo_inverse: u64,
    pub bad_demand: u64,
}

#[derive(Debug, Error, PartialEq)]
pub enum AllocationSetupError {
    #[error("thruster `{0}`: at most one forbidden sector per azimuth is supported")]
    TooManySectors(String),
    #[error(
        "thruster `{0}`: a forbidden sector and a limited azimuth range together are not supported"
    )]
    SectorAndRange(String),
    #[error("clarabel setup failed: {0}")]
    Solver(String),
}

/// A thruster as the allocator sees it (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterGeometry {
    pub name: String,
    pub x_m: f64,
    pub y_m: f64,
    pub rotatable: bool,
    pub max_thrust_n: f64,
    /// Largest astern thrust (≥ 0); the lower bound is its negative.
    pub max_astern_thrust_n: f64,
    pub thrust_rate_n_per_s: f64,
    pub slew_rate_rad_per_s: f64,
    /// First-order lag of the delivered thrust behind the command (s).
    pub time_constant_s: f64,
    pub fixed_azimuth_rad: f64,
    /// Allowed azimuth interval [lo, hi] (hi − lo < 2π) in which the azimuth is kept
    /// unwrapped; None = the full circle (kept wrapped to (−π, π]).
    pub azimuth_interval: Option<(f64, f64)>,
    /// The interval comes from a forbidden sector (so swinging the long way is possible).
    pub has_forbidden_sector: bool,
}

impl ThrusterGeometry {
    pub fn from_vessel(vessel: &VesselConfig) -> Result<Vec<Self>, AllocationSetupError> {
        vessel
            .thrusters
            .iter()
            .map(|t| {
                let full = t.azimuth_max_rad - t.azimuth_min_rad >= 2.0 * PI - 1e-9;
                let (interval, sector) =
                    match (t.is_rotatable(), t.forbidden_sectors_rad.len(), full) {
                        (false, _, _) => (None, false),
                        (true, 0, true) => (None, false),
                        (true, 0, false) => (Some((t.azimuth_min_rad, t.azimuth_max_rad)), false),
                        (true, 1, true) => {
                            let [from, to] = t.forbidden_sectors_rad[0];
                            // Allowed: from the sector's end, counter-clockwise, to its start.
                            let lo = wrap_to_pi(to);
                            let mut hi = wrap_to_pi(from);
                            while hi <= lo {
                                hi += 2.0 * PI;
                            }
                            (Some((lo, hi)), true)
                        }
                        (true, 1, false) => {
                            return Err(AllocationSetupError::SectorAndRange(t.name.clone()))
                        }
                        (true, _, _) => {
                            return Err(AllocationSetupError::TooManySectors(t.name.clone()))
                        }
                    };
                Ok(Self {
                    name: t.name.clone(),
                    x_m: t.x_m,
                    y_m: t.y_m,
                    rotatable: t.is_rotatable(),
                    max_thrust_n: t.max_thrust_n,
                    max_astern_thrust_n: t.max_astern_thrust_n,
                    thrust_rate_n_per_s: t.thrust_rate_n_per_s,
                    slew_rate_rad_per_s: t.slew_rate_rad_per_s,
                    time_constant_s: t.time_constant_s,
                    fixed_azimuth_rad: t.fixed_azimuth_rad,
                    azimuth_interval: interval,
                    has_forbidden_sector: sector,
                })
            })
            .collect()
    }

    /// `azimuth` expressed in this thruster's representation: wrapped for the full circle,
    /// unwrapped into the interval otherwise (an angle inside a forbidden sector goes to the
    /// nearer edge).
    pub fn normalise_azimuth(&self, azimuth_rad: f64) -> f64 {
        if !self.rotatable {
            return self.fixed_azimuth_rad;
        }
        match self.azimuth_interval {
            None => wrap_to_pi(azimuth_rad),
            Some((lo, hi)) => {
                let a = lo + (azimuth_rad - lo).rem_euclid(2.0 * PI);
                if a <= hi {
                    a
                } else if a - hi < lo + 2.0 * PI - a {
                    hi
                } else {
                    lo
                }
            }
        }
    }
}

/// Tunable settings of the allocators (validated by the parameter table).
#[derive(Debug, Clone, PartialEq)]
pub struct AllocationSettings {
    /// Q: weight of the squared slack per row [X, Y, N] (per kN², the moment row in kN after
    /// dividing by the largest lever arm). A higher weight gives that row priority when the
    /// demand cannot be met.
    pub slack_weight: [f64; 3],
    /// Weight of the squared thrust change per cycle (per kN²): penalises dither between
    /// cycles (Johansen et al. 2004).
    pub thrust_change_weight: f64,
    /// Ω: weight of the squared azimuth change per cycle (per rad²).
    pub azimuth_change_weight: f64,
    /// ρ and ε of the singularity-avoidance term ρ / (ε + det(B Bᵀ)).
    pub singularity_weight: f64,
    pub singularity_epsilon: f64,
    /// W_i of the power term W_i |u_i|^{3/2} (u in kN).
    pub power_weight: [f64; MAX_THRUSTERS],
    /// Operator thrust limit per thruster (N), at most the vessel file's.
    pub max_thrust_n: [f64; MAX_THRUSTERS],
}

impl AllocationSettings {
    /// The parameter table's defaults (declared there, once).
    pub fn defaults(thrusters: &[ThrusterGeometry]) -> Self {
        crate::params::ControllerParams::defaults(thrusters).allocation
    }

    /// These settings with the thrusters of `mask` (bit i = thruster i) deselected: their
    /// limit is zero, so their thrust goes to zero at its rate and the others take their
    /// share. A copy on the stack (no heap), fit for the loop.
    pub fn with_deselected(&self, mask: u32) -> Self {
        let mut s = self.clone();
        for (i, max) in s.max_thrust_n.iter_mut().enumerate() {
            if mask & (1 << i) != 0 {
                *max = 0.0;
            }
        }
        s
    }
}

/// Per-thruster thrust (N) and azimuth (rad, in each thruster's representation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    pub count: usize,
    pub thrust_n: [f64; MAX_THRUSTERS],
    pub azimuth_rad: [f64; MAX_THRUSTERS],
}

impl Actuation {
    /// Zero thrust, azimuths at their fixed (or neutral) angle.
    pub fn idle(thrusters: &[ThrusterGeometry]) -> Self {
        let mut a = Self {
            count: thrusters.len(),
            thrust_n: [0.0; MAX_THRUSTERS],
            azimuth_rad: [0.0; MAX_THRUSTERS],
        };
        for (i, t) in thrusters.iter().enumerate() {
            a.azimuth_rad[i] = t.normalise_azimuth(t.fixed_azimuth_rad);
        }
        a
    }

    /// τ = B(α)u in SI [X (N), Y (N), N (N·m)].
    pub fn force(&self, thrusters: &[ThrusterGeometry]) -> [f64; 3] {
        let mut tau = [0.0; 3];
        for (i, t) in thrusters.iter().enumerate() {
            let c = configuration_column(t.x_m, t.y_m, self.azimuth_rad[i]);
            for k in 0..3 {
                tau[k] += c[k] * self.thrust_n[i];
            }
        }
        tau
    }

    pub fn is_finite(&self) -> bool {
        self.thrust_n[..self.count]
            .iter()
            .chain(&self.azimuth_rad[..self.count])
            .all(|v| v.is_finite())
    }
}

/// Bounds of one cycle's change from the previous actuation (magnitude and rate together).
#[derive(Debug, Clone, Copy)]
pub struct StepBounds {
    pub du_min: [f64; MAX_THRUSTERS],
    pub du_max: [f64; MAX_THRUSTERS],
    pub da_min: [f64; MAX_THRUSTERS],
    pub da_max: [f64; MAX_THRUSTERS],
}

impl StepBounds {
    pub fn new(
        thrusters: &[ThrusterGeometry],
        settings: &AllocationSettings,
        previous: &Actuation,
        h_s: f64,
    ) -> Self {
        let mut b = Self {
            du_min: [0.0; MAX_THRUSTERS],
            du_max: [0.0; MAX_THRUSTERS],
            da_min: [0.0; MAX_THRUSTERS],
            da_max: [0.0; MAX_THRUSTERS],
        };
        for (i, t) in thrusters.iter().enumerate() {
            let u0 = previous.thrust_n[i];
            let max = settings.max_thrust_n[i].min(t.max_thrust_n);
            let min = -t.max_astern_thrust_n.min(max);
            let (lo, hi) = step_interval(u0, min, max, t.thrust_rate_n_per_s * h_s);
            b.du_min[i] = lo - u0;
            b.du_max[i] = hi - u0;
            if t.rotatable {
                let a0 = previous.azimuth_rad[i];
                let (amin, amax) = t
                    .azimuth_interval
                    .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                let (lo, hi) = step_interval(a0, amin, amax, t.slew_rate_rad_per_s * h_s);
                b.da_min[i] = lo - a0;
                b.da_max[i] = hi - a0;
            }
        }
        b
    }
}

/// Where a value now at `x0` may be after one step: within [min, max] and within `rate` of
/// `x0`. A value outside [min, max] (a limit was just lowered) is brought back at the rate, never
/// by a jump. The interval is never narrower than a hair, so the QP keeps a strict interior.
fn step_interval(x0: f64, min: f64, max: f64, rate: f64) -> (f64, f64) {
    const HAIR: f64 = 1e-6;
    let (mut lo, mut hi) = ((x0 - rate).max(min), (x0 + rate).min(max));
    if lo > hi {
        let target = if x0 > max {
            (x0 - rate).max(max)
        } else {
            (x0 + rate).min(min)
        };
        (lo, hi) = (target, target);
    }
    if hi - lo < HAIR {
        hi = lo + HAIR;
    }
    (lo, hi)
}

/// Result of one allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationOutcome {
    pub status: AllocationStatus,
    pub iterations: u32,
    /// τ_demanded − B(α)u (SI).
    pub error: [f64; 3],
    pub achieved: [f64; 3],
    /// Slack the QP chose (SI), or the error for the pseudo-inverse.
    pub slack: [f64; 3],
}

/// The allocators and the actuation they continue from.
pub struct Allocator {
    thrusters: Vec<ThrusterGeometry>,
    taylor: qp::QpAllocator,
    cone: qp::QpAllocator,
    pinv: pseudo_inverse::PseudoInverse,
    supervisor: supervisor::AzimuthSupervisor,
    current: Actuation,
    held_cycles: u32,
    pub counters: AllocationCounters,
}

impl Allocator {
    pub fn new(thrusters: Vec<ThrusterGeometry>) -> Result<Self, AllocationSetupError> {
        let taylor = qp::QpAllocator::new(&thrusters, qp::Formulation::TaylorQp)?;
        let cone = qp::QpAllocator::new(&thrusters, qp::Formulation::PowerCone)?;
        let pinv = pseudo_inverse::PseudoInverse::new(&thrusters);
        let supervisor = supervisor::AzimuthSupervisor::new(&thrusters);
        let current = Actuation::idle(&thrusters);
        Ok(Self {
            thrusters,
            taylor,
            cone,
            pinv,
            supervisor,
            current,
            held_cycles: 0,
            counters: Default::default(),
        })
    }

    pub fn thrusters(&self) -> &[ThrusterGeometry] {
        &self.thrusters
    }

    pub fn actuation(&self) -> &Actuation {
        &self.current
    }

    /// Edge-lock swings the azimuth supervisor has started.
    pub fn supervisor_swings(&self) -> u64 {
        self.supervisor.swings()
    }

    /// Continues from `a` (e.g. after a hold or a ramp-down elsewhere).
    pub fn set_actuation(&mut self, a: Actuation) {
        let mut a = a;
        for (i, t) in self.thrusters.iter().enumerate() {
            a.azimuth_rad[i] = t.normalise_azimuth(a.azimuth_rad[i]);
        }
        self.current = a;
    }

    /// Allocates `tau` (SI) for a cycle of `h_s` with the chosen allocator, and makes the
    /// result the new current actuation.
    pub fn allocate(
        &mut self,
        kind: AllocatorKind,
        tau: [f64; 3],
        h_s: f64,
        settings: &AllocationSettings,
    ) -> AllocationOutcome {
        if !tau.iter().all(|v| v.is_finite()) {
            self.counters.bad_demand += 1;
            return self.outcome(AllocationStatus::BadDemand, 0, tau, None);
        }
        // A demand beyond what all thrusters together could give in a DOF cannot be met more
        // than the envelope; clamping it keeps the QP's numbers in range (a 20 m position jump
        // under the paper's gains asks for giganewton-metres) without changing the answer.
        let demanded = tau;
        let envelope = self.envelope(settings);
        let tau = [0, 1, 2].map(|k| tau[k].clamp(-envelope[k], envelope[k]));
        let beyond = [0, 1, 2].map(|k| demanded[k] - tau[k]);
        let mut bounds = StepBounds::new(&self.thrusters, settings, &self.current, h_s);
        if kind == AllocatorKind::PseudoInverse {
            self.current =
                self.pinv
                    .allocate(&self.thrusters, tau, &self.current, &bounds, settings);
            self.counters.pseudo_inverse += 1;
            self.held_cycles = 0;
            return self.outcome(AllocationStatus::PseudoInverse, 0, demanded, None);
        }
        self.supervisor
            .constrain(&self.thrusters, &self.current, &mut bounds);
        let solver = if kind == AllocatorKind::PowerCone {
            &mut self.cone
        } else {
            &mut self.taylor
        };
        let result = solver.solve(&self.thrusters, tau, &self.current, &bounds, settings);
        let (status, iterations, slack) = match result {
            qp::QpResult::Solved {
                next,
                iterations,
                slack,
            }
            | qp::QpResult::Inexact {
                next,
                iterations,
                slack,
            } => {
                let solved = matches!(result, qp::QpResult::Solved { .. });
                self.current = next;
                self.held_cycles = 0;
                if solved {
                    self.counters.solved += 1;
                    (AllocationStatus::Solved, iterations, Some(slack))
                } else {
                    self.counters.accepted_inexact += 1;
                    (AllocationStatus::AcceptedInexact, iterations, Some(slack))
                }
            }
            qp::QpResult::Unusable { iterations } => {
                self.held_cycles += 1;
                if self.held_cycles > MAX_HELD_CYCLES {
                    self.current =
                        self.pinv
                            .allocate(&self.thrusters, tau, &self.current, &bounds, settings);
                    self.counters.fallback += 1;
                    (AllocationStatus::Fallback, iterations, None)
                } else {
                    self.counters.held += 1;
                    (AllocationStatus::Held, iterations, None)
                }
            }
        };
        let slack = slack.map(|s| [s[0] + beyond[0], s[1] + beyond[1], s[2] + beyond[2]]);
        let outcome = self.outcome(status, iterations, demanded, slack);
        self.supervisor
            .observe(&self.thrusters, &self.current, &outcome.error, settings);
        outcome
    }

    /// The thrust capacity in pure X (N), Y (N) and N (N·m): what this allocator reaches when
    /// asked for all it has in one DOF with the other two held at zero (their slack weighted
    /// 10⁴ × higher), from idle, in static steps (rates are no limit here). Forbidden sectors and
    /// the thrusters' layout count, unlike in [`Self::envelope`]. Consumes the allocator: it is
    /// meant for a spare one at start-up (≈ 600 solves).
    pub fn capacity(mut self, settings: &AllocationSettings) -> [f64; 3] {
        let mut s = settings.clone();
        s.thrust_change_weight = 0.0;
        s.azimuth_change_weight = 0.0;
        let envelope = self.envelope(&s);
        let mut cap = [0.0; 3];
        for k in 0..3 {
            s.slack_weight = [1e5; 3];
            s.slack_weight[k] = 10.0;
            self.current = Actuation::idle(&self.thrusters);
            let mut demand = [0.0; 3];
            demand[k] = envelope[k];
            let mut best: f64 = 0.0;
            for _ in 0..200 {
                let o = self.allocate(AllocatorKind::TaylorQp, demand, 1.0, &s);
                best = best.max(o.achieved[k].abs());
            }
            cap[k] = best;
        }
        cap
    }

    /// Largest |X|, |Y|, |N| the thrusters could give together, whatever their angles.
    fn envelope(&self, settings: &AllocationSettings) -> [f64; 3] {
        let mut e = [0.0; 3];
        for (i, t) in self.thrusters.iter().enumerate() {
            let u = settings.max_thrust_n[i]
                .min(t.max_thrust_n)
                .max(t.max_astern_thrust_n);
            let (sn, cs) = t.fixed_azimuth_rad.sin_cos();
            let (fx, fy) = if t.rotatable {
                (1.0, 1.0)
            } else {
                (cs.abs(), sn.abs())
            };
            e[0] += u * fx;
            e[1] += u * fy;
            e[2] += u * t.x_m.hypot(t.y_m);
        }
        e.map(|v| v.max(1.0))
    }

    fn outcome(
        &self,
        status: AllocationStatus,
        iterations: u32,
        tau: [f64; 3],
        slack: Option<[f64; 3]>,
    ) -> AllocationOutcome {
        let achieved = self.current.force(&self.thrusters);
        let error = [
            tau[0] - achieved[0],
            tau[1] - achieved[1],
            tau[2] - achieved[2],
        ];
        AllocationOutcome {
            status,
            iterations,
            error,
            achieved,
            slack: slack.unwrap_or(error),
        }
    }
}

/// The moment divisor (m): the largest thruster lever arm, so the moment row is in force units.
pub fn moment_scale_m(thrusters: &[ThrusterGeometry]) -> f64 {
    thrusters
        .iter()
        .map(|t| t.x_m.abs().max(t.y_m.abs()))
        .fold(1.0, f64::max)
}

/// Thrust capacity per DOF (N, N, N·m) in pure X, Y and N, as [`Allocator::capacity`] finds it:
/// intact, and with each single thruster deselected. About 600 solves per case, so it is found
/// once at start-up (and once per campaign variant: it depends on the thrusters and the
/// allocation settings only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustCapacity {
    pub intact: [f64; 3],
    pub without: [[f64; 3]; MAX_THRUSTERS],
}

impl ThrustCapacity {
    pub fn of(
        thrusters: &[ThrusterGeometry],
        settings: &AllocationSettings,
    ) -> Result<Self, AllocationSetupError> {
        let intact = Allocator::new(thrusters.to_vec())?.capacity(settings);
        let mut without = [[0.0; 3]; MAX_THRUSTERS];
        for (i, c) in without.iter_mut().enumerate().take(thrusters.len()) {
            *c = Allocator::new(thrusters.to_vec())?.capacity(&settings.with_deselected(1 << i));
        }
        Ok(Self { intact, without })
    }

    /// The capacity with the thrusters of `deselected` (bit i = thruster i) out: with two or
    /// more out, the least of their single failures (a bound from above).
    pub fn with_deselected(&self, deselected: u32) -> [f64; 3] {
        let mut c = self.intact;
        for (i, without) in self.without.iter().enumerate() {
            if deselected & (1 << i) != 0 {
                for k in 0..3 {
                    c[k] = c[k].min(without[k]);
                }
            }
        }
        c
    }
}
