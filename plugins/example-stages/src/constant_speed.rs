//! A reference that travels to the setpoint at constant speed: straight towards it in {n} at
//! `speed_m_s` and turns at `yaw_rate_deg_s` (each at most the reference limits' velocity),
//! with that velocity as the feed-forward and no acceleration. The simplest alternative to the
//! third-order filter, e.g. for box manoeuvres at a stated speed.

use controller::stage::{
    Reference, ReferenceInput, ReferencePlugin, ReferenceStage, StageParam, StageSetup,
};
use shared_types::frames::angle_difference;

/// The constant-speed reference.
pub struct ConstantSpeed {
    position: [f64; 3],
}

impl ReferencePlugin for ConstantSpeed {
    const NAME: &'static str = "constant-speed";
    const DESCRIPTION: &'static str = "straight to the setpoint at constant speed and turn rate";
    const PARAMS: &'static [StageParam] = &[
        StageParam {
            name: "speed_m_s",
            unit: "m/s",
            min: 0.01,
            max: 5.0,
            default: 0.3,
            description: "speed towards the setpoint",
        },
        StageParam {
            name: "yaw_rate_deg_s",
            unit: "deg/s",
            min: 0.01,
            max: 10.0,
            default: 0.5,
            description: "turn rate towards the setpoint's heading",
        },
    ];

    fn configure(_: &StageSetup<'_>) -> Self {
        Self { position: [0.0; 3] }
    }
}

impl ReferenceStage for ConstantSpeed {
    fn activate(&mut self, pose: [f64; 3]) {
        self.position = pose;
    }

    fn update(&mut self, input: &ReferenceInput<'_>, p: &[f64]) -> Reference {
        let h = input.step_s;
        let speed = p[0]
            .min(input.limits[0].max_velocity)
            .min(input.limits[1].max_velocity);
        let rate = p[1].to_radians().min(input.limits[2].max_velocity);
        let (dx, dy) = (
            input.setpoint[0] - self.position[0],
            input.setpoint[1] - self.position[1],
        );
        let distance = dx.hypot(dy);
        let mut velocity = [0.0; 3];
        if distance > 0.0 {
            let step = (speed * h).min(distance);
            self.position[0] += step * dx / distance;
            self.position[1] += step * dy / distance;
            if step < distance {
                velocity[0] = speed * dx / distance;
                velocity[1] = speed * dy / distance;
            }
        }
        let turn = angle_difference(input.setpoint[2], self.position[2]);
        let step = (rate * h).min(turn.abs());
        self.position[2] =
            shared_types::frames::wrap_to_pi(self.position[2] + step * turn.signum());
        if step < turn.abs() {
            velocity[2] = rate * turn.signum();
        }
        Reference {
            position: self.position,
            velocity,
            acceleration: [0.0; 3],
        }
    }
}
