//! A 3-DOF low-frequency (surge, sway, yaw) manoeuvring model: constant inertia including a
//! low-frequency added-mass estimate, linear damping, thrust and an external force.
//!
//! It is the plant's simple model, used until the 6-DOF Cummins model of the BEM data is in
//! place and afterwards as the cheap "quick" fidelity. It makes no claim of hydrodynamic
//! accuracy: the inertia and damping below are order-of-magnitude values for a tanker.
//!
//!   M ν̇ + D ν = τ_thr + τ_ext,   η̇ = R(ψ) ν

use shared_types::config::VesselConfig;
use shared_types::frames::{body_to_ned_planar, wrap_to_pi};

/// Low-frequency added mass as a fraction of the mass, per DOF (surge, sway, yaw inertia).
/// Sway 0.77 is the planning hull's BEM A(0)/M; the bundled database gives 0.81
/// (docs/hydrodynamics.md).
const ADDED_MASS_FRACTION: [f64; 3] = [0.05, 0.77, 0.6];
/// Decay time constants of the linear damping (s): surge, sway, yaw.
const DAMPING_TIME_CONSTANT_S: [f64; 3] = [120.0, 60.0, 40.0];

pub struct LowFrequencyModel {
    inertia: [f64; 3],
    damping: [f64; 3],
    /// η = [x, y, ψ] in {n}.
    pub eta: [f64; 3],
    /// ν = [u, v, r] in {b}.
    pub nu: [f64; 3],
}

impl LowFrequencyModel {
    pub fn new(vessel: &VesselConfig) -> Self {
        let m = vessel.mass.mass_kg;
        let r66 = vessel.mass.radii_of_gyration_m[2];
        let rigid = [m, m, m * r66 * r66];
        let mut inertia = [0.0; 3];
        let mut damping = [0.0; 3];
        for k in 0..3 {
            inertia[k] = rigid[k] * (1.0 + ADDED_MASS_FRACTION[k]);
            damping[k] = inertia[k] / DAMPING_TIME_CONSTANT_S[k];
        }
        Self {
            inertia,
            damping,
            eta: [0.0; 3],
            nu: [0.0; 3],
        }
    }

    /// Advances by `dt_s` under the body-frame force `tau` [X, Y, N] (semi-implicit Euler: the
    /// damping is integrated implicitly, so any dt is stable).
    pub fn step(&mut self, dt_s: f64, tau: [f64; 3]) {
        for k in 0..3 {
            self.nu[k] = (self.nu[k] + dt_s * tau[k] / self.inertia[k])
                / (1.0 + dt_s * self.damping[k] / self.inertia[k]);
        }
        let (n, e) = body_to_ned_planar(self.eta[2], self.nu[0], self.nu[1]);
        self.eta[0] += dt_s * n;
        self.eta[1] += dt_s * e;
        self.eta[2] = wrap_to_pi(self.eta[2] + dt_s * self.nu[2]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn steady_speed_is_force_over_damping() {
        let v = VesselConfig::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
        )
        .unwrap();
        let mut m = LowFrequencyModel::new(&v);
        let tau = [1e5, 0.0, 0.0];
        for _ in 0..20_000 {
            m.step(0.1, tau);
        }
        let expect = tau[0] / m.damping[0];
        assert!(
            (m.nu[0] - expect).abs() < 1e-6 * expect,
            "{} {}",
            m.nu[0],
            expect
        );
        assert!(m.eta[0] > 0.0 && m.eta[1].abs() < 1e-9);
    }
}
