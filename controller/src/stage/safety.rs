//! The safety layer: what an allocator proposes is checked against every thruster's limits for
//! this cycle before it becomes the command. Not replaceable; it applies to built-in and
//! plug-in allocators alike.
//!
//! - A proposal with a non-finite thrust or azimuth is refused whole: the previous command is
//!   held ([`Verdict::Invalid`]).
//! - A thrust or azimuth step outside [`StepBounds`] (thrust limit, astern limit, deselected
//!   thruster at zero, thrust rate, slew rate, forbidden sector) is clamped to it
//!   ([`Verdict::Clamped`]). A fixed thruster keeps its fixed azimuth.
//!
//! Steps within a hair of the bounds (what a QP's tolerance leaves) are passed bit for bit, so
//! the built-in allocators' commands are unchanged by this layer.

use shared_types::frames::wrap_to_pi;

use crate::allocation::{Actuation, StepBounds, ThrusterGeometry};

/// Thrust tolerance (N) beyond the bounds before a step counts as a violation.
pub const THRUST_TOLERANCE_N: f64 = 1.0;
/// Azimuth tolerance (rad) beyond the bounds before a step counts as a violation.
pub const AZIMUTH_TOLERANCE_RAD: f64 = 1e-4;

/// What the safety layer did to a proposal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Within every limit: passed as it is.
    Passed,
    /// Some thrust or azimuth step was beyond its bounds and was clamped.
    Clamped,
    /// Not finite (or the wrong thruster count): the previous command is held.
    Invalid,
}

/// The command to send for `proposed`, given the command in force `previous` and this cycle's
/// `bounds`.
pub fn enforce(
    thrusters: &[ThrusterGeometry],
    bounds: &StepBounds,
    previous: &Actuation,
    proposed: &Actuation,
) -> (Actuation, Verdict) {
    if proposed.count != thrusters.len() || !proposed.is_finite() {
        return (*previous, Verdict::Invalid);
    }
    let mut out = *proposed;
    let mut verdict = Verdict::Passed;
    for (i, t) in thrusters.iter().enumerate() {
        let u0 = previous.thrust_n[i];
        let du = proposed.thrust_n[i] - u0;
        if du < bounds.du_min[i] - THRUST_TOLERANCE_N || du > bounds.du_max[i] + THRUST_TOLERANCE_N
        {
            out.thrust_n[i] = u0 + du.clamp(bounds.du_min[i], bounds.du_max[i]);
            verdict = Verdict::Clamped;
        }
        if !t.rotatable {
            if proposed.azimuth_rad[i] != t.fixed_azimuth_rad {
                out.azimuth_rad[i] = t.fixed_azimuth_rad;
                if wrap_to_pi(proposed.azimuth_rad[i] - t.fixed_azimuth_rad).abs()
                    > AZIMUTH_TOLERANCE_RAD
                {
                    verdict = Verdict::Clamped;
                }
            }
            continue;
        }
        let a0 = previous.azimuth_rad[i];
        // The step the proposal asks for: the short way round on a full circle; within the
        // allowed interval (unwrapped) where a forbidden sector or a limited range applies.
        let da = match t.azimuth_interval {
            None => wrap_to_pi(proposed.azimuth_rad[i] - a0),
            Some((lo, _)) => {
                let a = lo + (proposed.azimuth_rad[i] - lo).rem_euclid(2.0 * std::f64::consts::PI);
                a - a0
            }
        };
        if da < bounds.da_min[i] - AZIMUTH_TOLERANCE_RAD
            || da > bounds.da_max[i] + AZIMUTH_TOLERANCE_RAD
        {
            out.azimuth_rad[i] =
                t.normalise_azimuth(a0 + da.clamp(bounds.da_min[i], bounds.da_max[i]));
            verdict = Verdict::Clamped;
        }
    }
    (out, verdict)
}
