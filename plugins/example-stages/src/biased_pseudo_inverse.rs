//! A weighted pseudo-inverse on extended thrust, with a null-space bias.
//!
//! Each azimuth thruster i contributes two columns (its x and y thrust), a fixed one a single
//! column along its fixed azimuth, so τ = B f is linear. With weights W = diag(1/u_max²):
//!
//!   f = W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹ τ + (I − W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹B) f_b
//!
//! where the bias f_b asks the first azimuth thruster for `bias_n` forward and every further one
//! for `bias_n` aft; projected into B's null space it changes no force, only how the thrusters
//! share it. Then each thruster's azimuth turns towards its thrust vector by at most this
//! step's slew, its thrust is the vector's component along the new azimuth, within this step's
//! thrust bounds. Deselected thrusters (limit 0) get no column. Nothing is allocated per cycle.

use controller::allocation::Actuation;
use controller::stage::{
    AllocationInput, AllocationPlugin, AllocationStage, StageParam, StageSetup,
};
use nalgebra::{Matrix3, Vector3};
use shared_types::frames::wrap_to_pi;
use shared_types::thrust::configuration_column;
use shared_types::MAX_THRUSTERS;

/// The biased pseudo-inverse allocator.
pub struct BiasedPseudoInverse;

const COLUMNS: usize = 2 * MAX_THRUSTERS;

impl AllocationPlugin for BiasedPseudoInverse {
    const NAME: &'static str = "biased-pseudo-inverse";
    const DESCRIPTION: &'static str = "weighted pseudo-inverse with a null-space azimuth bias";
    const PARAMS: &'static [StageParam] = &[StageParam {
        name: "bias_n",
        unit: "N",
        min: 0.0,
        max: 1e6,
        default: 20e3,
        description: "opposing surge thrust asked of the azimuth thrusters (null-space bias)",
    }];

    fn configure(_: &StageSetup<'_>) -> Self {
        Self
    }
}

impl AllocationStage for BiasedPseudoInverse {
    fn activate(&mut self, _: &Actuation) {}

    fn update(&mut self, input: &AllocationInput<'_>, p: &[f64]) -> Actuation {
        let bias_n = p[0];
        let mut columns = [[0.0; 3]; COLUMNS];
        let mut weight_inv = [0.0; COLUMNS];
        let mut bias = [0.0; COLUMNS];
        // Column of thruster i: (first column, azimuth thruster).
        let mut owner = [(0usize, false); MAX_THRUSTERS];
        let mut n = 0;
        let mut azimuths = 0;
        for (i, t) in input.thrusters.iter().enumerate() {
            let max = input.settings.max_thrust_n[i].min(t.max_thrust_n);
            let w = max * max / input.settings.power_weight[i];
            owner[i] = (n, t.rotatable);
            if t.rotatable {
                columns[n] = [1.0, 0.0, -t.y_m];
                columns[n + 1] = [0.0, 1.0, t.x_m];
                weight_inv[n] = w;
                weight_inv[n + 1] = w;
                bias[n] = if azimuths == 0 { bias_n } else { -bias_n };
                azimuths += 1;
                n += 2;
            } else {
                columns[n] = configuration_column(t.x_m, t.y_m, t.fixed_azimuth_rad);
                weight_inv[n] = w;
                n += 1;
            }
        }
        let mut bwb = Matrix3::zeros();
        for j in 0..n {
            let c = Vector3::from(columns[j]);
            bwb += c * c.transpose() * weight_inv[j];
        }
        let Some(inv) = bwb.try_inverse() else {
            return *input.previous;
        };
        // f = W⁻¹Bᵀ λ with λ = (BW⁻¹Bᵀ)⁻¹ (τ − B f_b), plus f_b.
        let mut b_fb = Vector3::zeros();
        for j in 0..n {
            b_fb += Vector3::from(columns[j]) * bias[j];
        }
        let lambda = inv * (Vector3::from(input.demand) - b_fb);
        let mut f = [0.0; COLUMNS];
        for j in 0..n {
            f[j] = bias[j] + weight_inv[j] * Vector3::from(columns[j]).dot(&lambda);
        }
        let mut out = *input.previous;
        let b = input.bounds;
        for (i, t) in input.thrusters.iter().enumerate() {
            let (j, rotatable) = owner[i];
            let u0 = input.previous.thrust_n[i];
            let thrust = if rotatable {
                let a0 = input.previous.azimuth_rad[i];
                let wanted = f[j + 1].atan2(f[j]);
                let step = wrap_to_pi(wanted - a0).clamp(b.da_min[i], b.da_max[i]);
                let a = t.normalise_azimuth(a0 + step);
                out.azimuth_rad[i] = a;
                f[j] * a.cos() + f[j + 1] * a.sin()
            } else {
                f[j]
            };
            out.thrust_n[i] = u0 + (thrust - u0).clamp(b.du_min[i], b.du_max[i]);
        }
        out
    }
}
