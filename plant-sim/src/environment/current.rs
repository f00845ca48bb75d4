//! Current (and low-speed manoeuvring) loads from the velocity relative to the water:
//! cross-flow drag in sway and yaw by strip theory with Hoerner's 2-D coefficient
//! (≈ 0.76 at B/2T = 1.31), skin friction in surge by the ITTC-1957 line, and the Munk moment of
//! ideal flow past the hull (Faltinsen 1990, ch. 6; Fossen 2011, eq. 6.50: the added-mass
//! Coriolis term), with the zero-frequency added masses of the BEM database:
//!
//!   Y = −½ρ C_D T ∫ |v_r + x r| (v_r + x r) dx,   N = −½ρ C_D T ∫ x |v_r + x r| (v_r + x r) dx
//!   X = −½ρ S C_F u_r |u_r|,   C_F = 0.075 / (log₁₀ Re − 2)²
//!   N_Munk = −(A₂₂(0) − A₁₁(0)) u_r v_r
//!
//! The strip drag alone gives no moment in a uniform current; the Munk moment does, and it
//! changes sign with the relative angle: it turns the hull broadside to the flow (unstable).

use serde::Deserialize;

const WATER_KINEMATIC_VISCOSITY_M2_S: f64 = 1.19e-6;
const STRIPS: usize = 24;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentModel {
    pub length_m: f64,
    pub draught_m: f64,
    pub wetted_surface_m2: f64,
    pub cross_flow_drag: f64,
    /// A₂₂(0) − A₁₁(0) (kg) of the BEM database: set by the plant from its data, not a key.
    #[serde(skip)]
    pub munk_added_mass_kg: f64,
}

impl CurrentModel {
    /// [X, Y, N] in {b} for the hull's velocity relative to the water (u_r, v_r) and yaw rate r.
    pub fn load(&self, rho: f64, u_r: f64, v_r: f64, r: f64) -> [f64; 3] {
        let re = (u_r.abs() * self.length_m / WATER_KINEMATIC_VISCOSITY_M2_S).max(1e5);
        let cf = 0.075 / (re.log10() - 2.0).powi(2);
        let x = -0.5 * rho * self.wetted_surface_m2 * cf * u_r * u_r.abs();
        let dx = self.length_m / STRIPS as f64;
        let (mut y, mut n) = (0.0, 0.0);
        for s in 0..STRIPS {
            let xs = -0.5 * self.length_m + (s as f64 + 0.5) * dx;
            let vl = v_r + xs * r;
            let f = -0.5 * rho * self.cross_flow_drag * self.draught_m * vl * vl.abs() * dx;
            y += f;
            n += xs * f;
        }
        [x, y, n + self.munk_moment(u_r, v_r)]
    }

    /// N_Munk = −(A₂₂(0) − A₁₁(0)) u_r v_r (N·m).
    pub fn munk_moment(&self, u_r: f64, v_r: f64) -> f64 {
        -self.munk_added_mass_kg * u_r * v_r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beam_current_matches_hand_calculation() {
        let c = CurrentModel {
            length_m: 134.6,
            draught_m: 8.655,
            wetted_surface_m2: 5000.0,
            cross_flow_drag: 0.76,
            munk_added_mass_kg: 0.0,
        };
        // A 0.5 m/s current from port (the hull moves to port through the water: v_r = +0.5 means
        // the hull moves to starboard relative to the water).
        let f = c.load(1025.0, 0.0, 0.5, 0.0);
        let hand = -0.5 * 1025.0 * 0.76 * 8.655 * 0.25 * 134.6;
        assert!((f[1] - hand).abs() < 1e-6 * hand.abs(), "{f:?} vs {hand}");
        assert!((hand.abs() - 113e3).abs() < 2e3, "about 113 kN: {hand}");
        assert!(f[2].abs() < 1e-3 && f[0] == 0.0);
        // Yaw rotation alone: no net sway force, a moment against the rotation.
        let f = c.load(1025.0, 0.0, 0.0, 0.01);
        assert!(f[1].abs() < 1e-6 && f[2] < 0.0);
        assert!(c.load(1025.0, 1.0, 0.0, 0.0)[0] < 0.0);
    }

    #[test]
    fn munk_moment_turns_the_hull_broadside_and_changes_sign_with_the_angle() {
        let c = CurrentModel {
            length_m: 134.6,
            draught_m: 8.655,
            wetted_surface_m2: 5000.0,
            cross_flow_drag: 0.76,
            munk_added_mass_kg: 1.9e7,
        };
        // Moving ahead and to starboard through the water: the bow is turned to port (N < 0),
        // away from the flow; mirrored angle, mirrored moment; along or across the flow, none.
        assert!(c.munk_moment(0.35, 0.35) < 0.0);
        assert!(c.munk_moment(0.35, -0.35) > 0.0);
        assert!(c.munk_moment(-0.35, 0.35) > 0.0);
        assert_eq!(c.munk_moment(0.5, 0.0), 0.0);
        assert_eq!(c.munk_moment(0.0, 0.5), 0.0);
        let n = c.load(1025.0, 0.35, 0.35, 0.0)[2];
        assert!((n - (-1.9e7 * 0.35 * 0.35)).abs() < 1.0, "{n}");
    }
}
