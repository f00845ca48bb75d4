//! The fallback allocator: a weighted pseudo-inverse on the extended thrust vector, saturated.
//!
//! Each azimuth contributes two force components (F_x, F_y), each fixed thruster one along its
//! axis: τ = T f with T constant, so f = W⁻¹Tᵀ(T W⁻¹ Tᵀ)⁻¹ τ needs only a 3×3 solve and never
//! fails for a layout that spans the three DOFs. The result is then made feasible: azimuths get
//! |F| and atan2(F_y, F_x) (the nearer edge when inside a forbidden sector), and every thruster is
//! held within its thrust, rate and slew bounds. It ignores power optimality; it is what answers
//! when the QP cannot.

use nalgebra::{Matrix3, Vector3};
use shared_types::thrust::configuration_column;
use shared_types::MAX_THRUSTERS;

use super::{moment_scale_m, Actuation, AllocationSettings, StepBounds, ThrusterGeometry};

pub struct PseudoInverse {
    length_m: f64,
}

impl PseudoInverse {
    pub fn new(thrusters: &[ThrusterGeometry]) -> Self {
        Self {
            length_m: moment_scale_m(thrusters),
        }
    }

    pub fn allocate(
        &self,
        thrusters: &[ThrusterGeometry],
        tau: [f64; 3],
        prev: &Actuation,
        bounds: &StepBounds,
        settings: &AllocationSettings,
    ) -> Actuation {
        let l = self.length_m;
        // Columns of T (scaled moment row) and their weights 1/w: larger thrusters take more.
        let mut cols = [[0.0f64; 3]; 2 * MAX_THRUSTERS];
        let mut inv_w = [0.0f64; 2 * MAX_THRUSTERS];
        let mut n = 0;
        for (i, t) in thrusters.iter().enumerate() {
            let max = settings.max_thrust_n[i].min(t.max_thrust_n);
            let w = settings.power_weight[i].max(1e-9) / max.max(1.0);
            let angles: &[f64] = if t.rotatable {
                &[0.0, std::f64::consts::FRAC_PI_2]
            } else {
                &[t.fixed_azimuth_rad]
            };
            for &a in angles {
                let c = configuration_column(t.x_m, t.y_m, a);
                cols[n] = [c[0], c[1], c[2] / l];
                // A thruster limited to nothing (deselected) takes no share.
                inv_w[n] = if max > 0.0 { 1.0 / w } else { 0.0 };
                n += 1;
            }
        }
        let mut g = Matrix3::zeros();
        for j in 0..n {
            let c = Vector3::from(cols[j]);
            g += c * c.transpose() * inv_w[j];
        }
        let tau_s = Vector3::new(tau[0], tau[1], tau[2] / l);
        let lambda = g
            .try_inverse()
            .map(|gi| gi * tau_s)
            .unwrap_or_else(Vector3::zeros);
        let mut next = *prev;
        let mut j = 0;
        for (i, t) in thrusters.iter().enumerate() {
            let (u, a) = if t.rotatable {
                let fx = inv_w[j] * Vector3::from(cols[j]).dot(&lambda);
                let fy = inv_w[j + 1] * Vector3::from(cols[j + 1]).dot(&lambda);
                j += 2;
                let wanted = t.normalise_azimuth(fy.atan2(fx));
                // Turn toward the wanted angle within the slew bound (short way for a full circle).
                let mut turn = wanted - prev.azimuth_rad[i];
                if t.azimuth_interval.is_none() {
                    turn = shared_types::frames::wrap_to_pi(turn);
                }
                let a = t.normalise_azimuth(
                    prev.azimuth_rad[i] + turn.clamp(bounds.da_min[i], bounds.da_max[i]),
                );
                // Only the part of the wanted force along the actual direction is useful.
                let (sn, cs) = a.sin_cos();
                ((fx * cs + fy * sn).max(0.0), a)
            } else {
                let f = inv_w[j] * Vector3::from(cols[j]).dot(&lambda);
                j += 1;
                (f, t.fixed_azimuth_rad)
            };
            next.thrust_n[i] =
                prev.thrust_n[i] + (u - prev.thrust_n[i]).clamp(bounds.du_min[i], bounds.du_max[i]);
            next.azimuth_rad[i] = a;
        }
        next
    }
}
