//! The nonlinear passive observer of Fossen & Strand (1999), 3 DOF (surge, sway, yaw).
//!
//!   ỹ   = y − (η̂ + ξ̂₂)
//!   ξ̂̇₁ = ξ̂₂ + K₁ₐ ỹ
//!   ξ̂̇₂ = −ω₀² ξ̂₁ − 2λω₀ ξ̂₂ + K₁ᵦ ỹ
//!   η̂̇  = R(ψ) ν̂ + K₂ ỹ
//!   b̂̇  = −b̂ / T_b + K₃ ỹ
//!   M ν̂̇ = −D ν̂ + Rᵀ(ψ) b̂ + τ + Rᵀ(ψ) K₄ ỹ
//!
//! with the notch gains K₁ₐ = −2(ζₙ − λ) ω_c / ω₀, K₁ᵦ = 2ω₀(ζₙ − λ), K₂ = ω_c (per DOF): with
//! the kinetics left out, y → η̂ is ω_c (s² + 2λω₀s + ω₀²) / ((s + ω_c)(s² + 2ζₙω₀s + ω₀²)), a
//! low-pass with a notch at ω₀. R is taken at the measured heading (the observer is then
//! passive for any heading), at the estimated one while predicting. K₄ and K₃ are dimensionless
//! in the settings and made dimensional with the vessel's mass m, length L and g.

use super::{innovation, to_body, to_ned, Estimate, ObserverModel, ObserverSettings, Pose};
use shared_types::frames::wrap_to_pi;

const G: f64 = 9.81;

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassiveObserver {
    xi1: [f64; 3],
    xi2: [f64; 3],
    eta: [f64; 3],
    nu: [f64; 3],
    bias: [f64; 3],
    innovation: [f64; 3],
}

impl PassiveObserver {
    /// Continues from `e` (start-up at a measured pose, or a switch from another estimator).
    pub fn start_from(&mut self, e: &Estimate) {
        *self = Self {
            xi1: [0.0; 3],
            xi2: e.wave,
            eta: e.eta,
            nu: e.nu,
            bias: e.bias,
            innovation: [0.0; 3],
        };
    }

    pub fn estimate(&self, omega0: f64) -> Estimate {
        Estimate {
            eta: self.eta,
            nu: self.nu,
            bias: self.bias,
            wave: self.xi2,
            innovation: self.innovation,
            wave_omega_rad_s: omega0,
        }
    }

    /// One controller cycle of `h_s` in `settings.substeps` Euler steps.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        h_s: f64,
        y: Option<&Pose>,
        tau: [f64; 3],
        model: &ObserverModel,
        damping: &[f64; 3],
        omega0: f64,
        s: &ObserverSettings,
    ) -> Estimate {
        let n = s.substeps.max(1);
        let dt = h_s / n as f64;
        let wc = s.cutoff_ratio * omega0;
        let k1a = -2.0 * (s.notch_zeta - s.wave_damping) * wc / omega0;
        let k1b = 2.0 * omega0 * (s.notch_zeta - s.wave_damping);
        let mg = model.mass_kg * G;
        let l = model.length_m;
        let k4 = [s.k4[0] * mg / l, s.k4[1] * mg / l, s.k4[2] * mg * l];
        let t_l = (l / G).sqrt();
        let k3 = k4.map(|k| s.k3_ratio * k / t_l);
        for _ in 0..n {
            let yt = match y {
                Some(y) => innovation(y, &self.eta, &self.xi2),
                None => [0.0; 3],
            };
            let psi = y.map(|y| y[2]).unwrap_or(self.eta[2]);
            let eta_dot = to_ned(psi, self.nu);
            let bias_body = to_body(psi, self.bias);
            let inj_body = to_body(psi, [k4[0] * yt[0], k4[1] * yt[1], k4[2] * yt[2]]);
            for k in 0..3 {
                let xi1_dot = self.xi2[k] + k1a * yt[k];
                let xi2_dot = -omega0 * omega0 * self.xi1[k]
                    - 2.0 * s.wave_damping * omega0 * self.xi2[k]
                    + k1b * yt[k];
                let nu_dot = (-damping[k] * self.nu[k] + bias_body[k] + tau[k] + inj_body[k])
                    / model.inertia[k];
                let b_dot = -self.bias[k] / s.bias_time_constant_s + k3[k] * yt[k];
                self.xi1[k] += dt * xi1_dot;
                self.xi2[k] += dt * xi2_dot;
                self.eta[k] += dt * (eta_dot[k] + wc * yt[k]);
                self.nu[k] += dt * nu_dot;
                self.bias[k] += dt * b_dot;
            }
            self.eta[2] = wrap_to_pi(self.eta[2]);
            self.innovation = yt;
        }
        self.estimate(omega0)
    }
}
