//! Backstepping station keeping on the low-frequency model M ν̇ + D ν = τ + b (per DOF, {b}).
//!
//!   z₁ = Rᵀ(ψ)(η − η_d)                      pose error in {b} (heading on the short way)
//!   α  = Rᵀ(ψ) η̇_d − Λ z₁                   virtual velocity
//!   z₂ = ν − α                               velocity error
//!   τ  = M α̇ + D α − M Λ K z₁ − M K z₂ − f Rᵀ(ψ) b̂
//!
//! With V = ½ z₁ᵀ(MΛK)z₁ + ½ z₂ᵀ M z₂ this gives V̇ = −z₁ᵀ(MΛ²K)z₁ − z₂ᵀ(D + MK)z₂ < 0 for a
//! constant bias that is fed forward (f = 1). Near the setpoint the law is a PD with
//! K_P = 2MΛK and K_D = M K + D, so Λ and K read as 1/s rates. ν and b̂ come from the estimator;
//! with `algorithm.estimator = none` ν is the finite difference of the pose and there is no
//! bias feed-forward (then a constant load leaves an offset: use an estimator).
//! α̇ is the finite difference of α over one step (zero on the first step after activation).

use controller::stage::{
    MotionControlPlugin, MotionControlStage, MotionInput, StageParam, StageSetup,
};
use shared_types::frames::{angle_difference, ned_to_body_planar};

/// The backstepping motion controller.
pub struct Backstepping {
    inertia: [f64; 3],
    previous_alpha: Option<[f64; 3]>,
    previous_pose: Option<[f64; 3]>,
}

const fn rate(name: &'static str, default: f64, description: &'static str) -> StageParam {
    StageParam {
        name,
        unit: "1/s",
        min: 0.0,
        max: 1.0,
        default,
        description,
    }
}

const fn time_constant(name: &'static str, description: &'static str) -> StageParam {
    StageParam {
        name,
        unit: "s",
        min: 10.0,
        max: 1e6,
        default: 1000.0,
        description,
    }
}

/// Parameter positions in [`Backstepping::PARAMS`].
const LAMBDA: usize = 0;
const K: usize = 3;
const DAMPING_T: usize = 6;
const BIAS_FF: usize = 9;

impl MotionControlPlugin for Backstepping {
    const NAME: &'static str = "backstepping";
    const DESCRIPTION: &'static str = "backstepping on the low-frequency model (Fossen 2011)";
    const PARAMS: &'static [StageParam] = &[
        rate(
            "lambda_x",
            0.04,
            "Λ, position-error rate of the virtual velocity, surge",
        ),
        rate(
            "lambda_y",
            0.04,
            "Λ, position-error rate of the virtual velocity, sway",
        ),
        rate(
            "lambda_psi",
            0.04,
            "Λ, heading-error rate of the virtual velocity, yaw",
        ),
        rate("k_x", 0.144, "K, velocity-error rate, surge (K_D = M K)"),
        rate("k_y", 0.144, "K, velocity-error rate, sway"),
        rate("k_psi", 0.144, "K, velocity-error rate, yaw"),
        time_constant(
            "damping_time_constant_x",
            "T of the model's linear damping D = M/T, surge",
        ),
        time_constant(
            "damping_time_constant_y",
            "T of the model's linear damping D = M/T, sway",
        ),
        time_constant(
            "damping_time_constant_psi",
            "T of the model's linear damping D = M/T, yaw",
        ),
        StageParam {
            name: "bias_feedforward",
            unit: "-",
            min: 0.0,
            max: 1.0,
            default: 1.0,
            description: "fraction of the estimated bias fed forward",
        },
    ];

    fn configure(setup: &StageSetup<'_>) -> Self {
        Self {
            inertia: setup.model.inertia,
            previous_alpha: None,
            previous_pose: None,
        }
    }
}

impl MotionControlStage for Backstepping {
    fn activate(&mut self) {
        self.previous_alpha = None;
        self.previous_pose = None;
    }

    fn resume(&mut self) {
        self.activate();
    }

    fn update(&mut self, input: &MotionInput<'_>, p: &[f64]) -> [f64; 3] {
        let h = input.step_s;
        let (eta, nu, bias) = match input.estimate {
            Some(e) => (e.eta, e.nu, Some(e.bias)),
            None => {
                let pose = input.pose;
                let last = self.previous_pose.unwrap_or(pose);
                let (u, v) =
                    ned_to_body_planar(pose[2], (pose[0] - last[0]) / h, (pose[1] - last[1]) / h);
                (pose, [u, v, angle_difference(pose[2], last[2]) / h], None)
            }
        };
        self.previous_pose = Some(input.pose);
        let psi = eta[2];
        let (ex, ey) = ned_to_body_planar(
            psi,
            eta[0] - input.reference_position[0],
            eta[1] - input.reference_position[1],
        );
        let z1 = [ex, ey, angle_difference(psi, input.reference_position[2])];
        let v = input.reference_velocity;
        let (ud, vd) = ned_to_body_planar(psi, v[0], v[1]);
        let desired = [ud, vd, v[2]];
        let alpha = [0, 1, 2].map(|k| desired[k] - p[LAMBDA + k] * z1[k]);
        let alpha_dot = match self.previous_alpha {
            Some(a) => [0, 1, 2].map(|k| (alpha[k] - a[k]) / h),
            None => [0.0; 3],
        };
        self.previous_alpha = Some(alpha);
        let b = bias.map(|b| {
            let (bx, by) = ned_to_body_planar(psi, b[0], b[1]);
            [bx, by, b[2]]
        });
        [0, 1, 2].map(|k| {
            let m = self.inertia[k];
            let d = m / p[DAMPING_T + k];
            let (lambda, gain) = (p[LAMBDA + k], p[K + k]);
            let z2 = nu[k] - alpha[k];
            let mut tau =
                m * alpha_dot[k] + d * alpha[k] - m * lambda * gain * z1[k] - m * gain * z2;
            if let Some(b) = b {
                tau -= p[BIAS_FF] * b[k];
            }
            tau
        })
    }
}
