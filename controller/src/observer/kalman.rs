//! A linear time-varying Kalman filter on the same wave + low-frequency + bias model as the
//! passive observer (Fossen 2011, ch. 11.3), linearised about the measured heading: R(ψ) is
//! taken at the measurement, so the model is linear in the 15 states
//!
//!   x = [ξ₁ (3), ξ₂ (3), η (3), b (3), ν (3)],   y = η + ξ₂.
//!
//! Discretised each cycle with Φ = I + Ah + (Ah)²/2; covariance in Joseph form, so it stays
//! symmetric and positive definite. Noise intensities are per DOF, the heading's made
//! dimensional with the vessel length. Fixed-size matrices: nothing is allocated.

use nalgebra::{SMatrix, SVector};
use shared_types::frames::wrap_to_pi;

use super::{innovation, Estimate, ObserverModel, ObserverSettings, Pose};

type M15 = SMatrix<f64, 15, 15>;
type V15 = SVector<f64, 15>;
type M3x15 = SMatrix<f64, 3, 15>;
type M15x3 = SMatrix<f64, 15, 3>;
type M3 = SMatrix<f64, 3, 3>;

const XI1: usize = 0;
const XI2: usize = 3;
const ETA: usize = 6;
const BIAS: usize = 9;
const NU: usize = 12;

#[derive(Debug, Clone, PartialEq)]
pub struct KalmanObserver {
    x: V15,
    p: M15,
    h: M3x15,
    innovation: [f64; 3],
}

/// Initial standard deviations: wave motion (m), pose (m), bias (N), velocity (m/s).
const INITIAL_SD: [f64; 4] = [1.0, 1.0, 1e5, 0.05];

impl KalmanObserver {
    pub fn new(_settings: &ObserverSettings) -> Self {
        let mut h = M3x15::zeros();
        for k in 0..3 {
            h[(k, XI2 + k)] = 1.0;
            h[(k, ETA + k)] = 1.0;
        }
        let mut s = Self {
            x: V15::zeros(),
            p: M15::identity(),
            h,
            innovation: [0.0; 3],
        };
        s.reset_covariance();
        s
    }

    fn reset_covariance(&mut self) {
        self.p = M15::zeros();
        for k in 0..3 {
            let yaw = if k == 2 { 0.01 } else { 1.0 };
            self.p[(XI1 + k, XI1 + k)] = (INITIAL_SD[0] * yaw).powi(2);
            self.p[(XI2 + k, XI2 + k)] = (INITIAL_SD[0] * yaw).powi(2);
            self.p[(ETA + k, ETA + k)] = (INITIAL_SD[1] * yaw).powi(2);
            self.p[(BIAS + k, BIAS + k)] =
                (INITIAL_SD[2] * if k == 2 { 100.0 } else { 1.0 }).powi(2);
            self.p[(NU + k, NU + k)] = (INITIAL_SD[3] * yaw).powi(2);
        }
    }

    /// Continues from `e` with the initial covariance.
    pub fn start_from(&mut self, e: &Estimate, _settings: &ObserverSettings) {
        self.x = V15::zeros();
        for k in 0..3 {
            self.x[XI2 + k] = e.wave[k];
            self.x[ETA + k] = e.eta[k];
            self.x[BIAS + k] = e.bias[k];
            self.x[NU + k] = e.nu[k];
        }
        self.innovation = [0.0; 3];
        self.reset_covariance();
    }

    pub fn estimate(&self, omega0: f64) -> Estimate {
        let v = |o: usize| [self.x[o], self.x[o + 1], self.x[o + 2]];
        Estimate {
            eta: v(ETA),
            nu: v(NU),
            bias: v(BIAS),
            wave: v(XI2),
            innovation: self.innovation,
            wave_omega_rad_s: omega0,
        }
    }

    /// One controller cycle: predict over `h_s` under `tau` ({b}), correct with `y`.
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
        let psi = y.map(|y| y[2]).unwrap_or(self.x[ETA + 2]);
        let (sn, cs) = psi.sin_cos();
        // Continuous-time system matrix at this heading.
        let mut a = M15::zeros();
        for k in 0..3 {
            a[(XI1 + k, XI2 + k)] = 1.0;
            a[(XI2 + k, XI1 + k)] = -omega0 * omega0;
            a[(XI2 + k, XI2 + k)] = -2.0 * s.wave_damping * omega0;
            a[(BIAS + k, BIAS + k)] = -1.0 / s.bias_time_constant_s;
            a[(NU + k, NU + k)] = -damping[k] / model.inertia[k];
        }
        // η̇ = R ν
        a[(ETA, NU)] = cs;
        a[(ETA, NU + 1)] = -sn;
        a[(ETA + 1, NU)] = sn;
        a[(ETA + 1, NU + 1)] = cs;
        a[(ETA + 2, NU + 2)] = 1.0;
        // ν̇ ∋ M⁻¹ Rᵀ b
        a[(NU, BIAS)] = cs / model.inertia[0];
        a[(NU, BIAS + 1)] = sn / model.inertia[0];
        a[(NU + 1, BIAS)] = -sn / model.inertia[1];
        a[(NU + 1, BIAS + 1)] = cs / model.inertia[1];
        a[(NU + 2, BIAS + 2)] = 1.0 / model.inertia[2];
        let ah = a * h_s;
        let phi = M15::identity() + ah + ah * ah * 0.5;
        let mut u = V15::zeros();
        for k in 0..3 {
            u[NU + k] = h_s * tau[k] / model.inertia[k];
        }
        // The force enters through the (Φ-weighted) mean over the step: first order is enough.
        self.x = phi * self.x + u;
        self.x[ETA + 2] = wrap_to_pi(self.x[ETA + 2]);
        // Process noise (white, intensity × h), heading terms scaled by the length.
        let l = model.length_m;
        let mut q = M15::zeros();
        for k in 0..3 {
            let per = if k == 2 { 1.0 / l } else { 1.0 };
            q[(XI2 + k, XI2 + k)] = (s.kalman_wave_noise * per).powi(2) * h_s;
            let b_scale = if k == 2 { l } else { 1.0 };
            q[(BIAS + k, BIAS + k)] = (s.kalman_bias_noise * b_scale).powi(2) * h_s;
            q[(NU + k, NU + k)] = (s.kalman_velocity_noise * per).powi(2) * h_s;
        }
        self.p = phi * self.p * phi.transpose() + q;
        match y {
            Some(y) => {
                let eta = [self.x[ETA], self.x[ETA + 1], self.x[ETA + 2]];
                let wave = [self.x[XI2], self.x[XI2 + 1], self.x[XI2 + 2]];
                let yt = innovation(y, &eta, &wave);
                let mut r = M3::zeros();
                r[(0, 0)] = s.kalman_position_noise_m.powi(2);
                r[(1, 1)] = s.kalman_position_noise_m.powi(2);
                r[(2, 2)] = s.kalman_heading_noise_rad.powi(2);
                let ph: M15x3 = self.p * self.h.transpose();
                let sm = self.h * ph + r;
                if let Some(si) = sm.try_inverse() {
                    let k: M15x3 = ph * si;
                    self.x += k * SVector::<f64, 3>::from(yt);
                    self.x[ETA + 2] = wrap_to_pi(self.x[ETA + 2]);
                    let ikh = M15::identity() - k * self.h;
                    self.p = ikh * self.p * ikh.transpose() + k * r * k.transpose();
                }
                self.innovation = yt;
            }
            None => self.innovation = [0.0; 3],
        }
        self.estimate(omega0)
    }
}
