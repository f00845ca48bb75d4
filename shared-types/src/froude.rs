//! Froude scaling between a basin model and the full-scale vessel (seed paper §4).
//!
//! λ = L_full / L_model, γ = ρ_full / ρ_model (e.g. 1025/1000). With the Froude number kept
//! equal: length λ, angle 1, linear velocity √λ, angular velocity 1/√λ, time √λ,
//! force γλ³, moment γλ⁴, mass γλ³, shaft speed (rpm) 1/√λ.
//! Model-scale numbers enter and leave the platform only at the gateway.

use thiserror::Error;

/// A physical quantity with its Froude scaling law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Length,
    Angle,
    Velocity,
    AngularVelocity,
    Acceleration,
    AngularAcceleration,
    Time,
    Frequency,
    Force,
    Moment,
    Mass,
    Rpm,
}

#[derive(Debug, Error, PartialEq)]
pub enum FroudeError {
    #[error("scale ratio lambda must be finite and > 1e-6, got {0}")]
    BadLambda(f64),
    #[error("density ratio gamma must be finite and > 0, got {0}")]
    BadGamma(f64),
}

/// A validated pair (λ, γ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FroudeScale {
    lambda: f64,
    gamma: f64,
}

impl FroudeScale {
    pub fn new(lambda: f64, gamma: f64) -> Result<Self, FroudeError> {
        if !(lambda.is_finite() && lambda > 1e-6) {
            return Err(FroudeError::BadLambda(lambda));
        }
        if !(gamma.is_finite() && gamma > 0.0) {
            return Err(FroudeError::BadGamma(gamma));
        }
        Ok(Self { lambda, gamma })
    }

    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// full-scale value / model-scale value for `q`.
    pub fn factor(&self, q: Quantity) -> f64 {
        let (l, g) = (self.lambda, self.gamma);
        match q {
            Quantity::Length => l,
            Quantity::Angle | Quantity::Acceleration => 1.0,
            Quantity::Velocity | Quantity::Time => l.sqrt(),
            Quantity::AngularVelocity | Quantity::Frequency | Quantity::Rpm => 1.0 / l.sqrt(),
            Quantity::AngularAcceleration => 1.0 / l,
            Quantity::Force | Quantity::Mass => g * l.powi(3),
            Quantity::Moment => g * l.powi(4),
        }
    }

    pub fn to_full_scale(&self, q: Quantity, model_value: f64) -> f64 {
        model_value * self.factor(q)
    }

    pub fn to_model_scale(&self, q: Quantity, full_value: f64) -> f64 {
        full_value / self.factor(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Quantity::*;

    const ALL: [Quantity; 12] = [
        Length,
        Angle,
        Velocity,
        AngularVelocity,
        Acceleration,
        AngularAcceleration,
        Time,
        Frequency,
        Force,
        Moment,
        Mass,
        Rpm,
    ];

    #[test]
    fn each_law() {
        let s = FroudeScale::new(16.0, 2.0).unwrap();
        let expect = [
            16.0,
            1.0,
            4.0,
            0.25,
            1.0,
            1.0 / 16.0,
            4.0,
            0.25,
            8192.0,
            131072.0,
            8192.0,
            0.25,
        ];
        for (q, e) in ALL.iter().zip(expect) {
            assert!(
                (s.factor(*q) - e).abs() < 1e-12 * e,
                "{q:?}: {} vs {e}",
                s.factor(*q)
            );
        }
    }

    #[test]
    fn round_trip_every_quantity() {
        let s = FroudeScale::new(50.0, 1.025).unwrap();
        for q in ALL {
            let v = 3.7;
            assert!((s.to_model_scale(q, s.to_full_scale(q, v)) - v).abs() < 1e-12);
        }
    }

    /// The seed tanker at 1:50 (paper table 1): Lpp 134.6 m ↔ 2.692 m; 21 402 t ↔ 167.04 kg
    /// (fresh basin water, γ = 1.025); a 275 kN azimuth ↔ 2.146 N; h = 0.1 s ↔ 14.14 ms.
    #[test]
    fn known_one_to_fifty_example() {
        let s = FroudeScale::new(50.0, 1.025).unwrap();
        assert!((s.to_model_scale(Length, 134.6) - 2.692).abs() < 1e-9);
        assert!((s.to_model_scale(Mass, 21_402e3) - 167.04).abs() < 0.01);
        assert!((s.to_model_scale(Force, 275e3) - 2.14634).abs() < 1e-4);
        assert!((s.to_model_scale(Time, 0.1) - 0.0141421).abs() < 1e-6);
        assert!((s.to_full_scale(Velocity, 0.1) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6);
        // 1°/s of yaw rate in the basin is 0.1414 °/s at full scale.
        assert!((s.to_full_scale(AngularVelocity, 1.0) - 0.141421).abs() < 1e-6);
        assert!((s.to_full_scale(Moment, 1.0) - 1.025 * 6.25e6).abs() < 1e-3);
        assert!((s.to_model_scale(Rpm, 100.0) - 707.107).abs() < 1e-3);
    }

    #[test]
    fn rejects_bad_ratios() {
        assert_eq!(FroudeScale::new(0.0, 1.0), Err(FroudeError::BadLambda(0.0)));
        assert!(FroudeScale::new(f64::NAN, 1.0).is_err());
        assert_eq!(
            FroudeScale::new(50.0, -1.0),
            Err(FroudeError::BadGamma(-1.0))
        );
    }
}
