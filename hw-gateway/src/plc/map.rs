//! The default register map (docs/plc-register-map.md), movable by configuration, and the
//! full-scale ↔ model-scale ↔ shaft-speed conversions.

use serde::Deserialize;
use shared_types::froude::{FroudeScale, Quantity};

/// Bits of the CONTROL register.
pub mod control {
    pub const SYS_ENABLE: u16 = 1 << 0;
    /// THR1..4_ENABLE are bits 1..=4.
    pub const fn thruster_enable(i: usize) -> u16 {
        1 << (1 + i)
    }
    pub const FAULT_RESET: u16 = 1 << 8;
}

/// Bits of the STATUS register.
pub mod status {
    pub const SYS_ENABLED: u16 = 1 << 0;
    pub const fn thruster_running(i: usize) -> u16 {
        1 << (1 + i)
    }
    pub const WATCHDOG_TRIPPED: u16 = 1 << 8;
    pub const ESTOP: u16 = 1 << 9;
    pub const CMD_CLAMPED: u16 = 1 << 10;
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegisterMap {
    #[serde(default)]
    pub command_start: u16,
    #[serde(default = "feedback_start")]
    pub feedback_start: u16,
}

fn feedback_start() -> u16 {
    100
}

impl Default for RegisterMap {
    fn default() -> Self {
        Self {
            command_start: 0,
            feedback_start: 100,
        }
    }
}

/// Offsets inside the blocks.
pub const COMMAND_LEN: u16 = 10;
pub const FEEDBACK_LEN: u16 = 12;
pub mod feedback {
    pub const HB_ECHO: usize = 0;
    pub const PLC_ALIVE: usize = 1;
    pub const STATUS: usize = 2;
    pub const FIRST_THRUSTER: usize = 3;
    pub const HB_AGE_MS: usize = 11;
}

/// Model-scale calibration of one thruster: T = K_T ρ n|n| D⁴ (n in rev/s), or a table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Thrust coefficient K_T (bollard).
    pub kt: f64,
    /// Model propeller diameter (m).
    pub diameter_m: f64,
    /// Largest |rpm| the drive accepts.
    pub max_rpm: f64,
    /// Optional measured table of (model thrust N, rpm), ascending in thrust, for thrust ≥ 0;
    /// negative thrust mirrors it. Replaces K_T when given.
    #[serde(default, deserialize_with = "shared_types::config::exact::arrays")]
    pub table: Vec<[f64; 2]>,
}

impl Calibration {
    /// Shaft speed (model rpm, signed) for model thrust (N, signed).
    pub fn rpm_for_thrust(&self, thrust_n: f64, water_density: f64) -> f64 {
        let sign = thrust_n.signum();
        let t = thrust_n.abs();
        let rpm = if self.table.len() >= 2 {
            interpolate(&self.table, t, 0, 1)
        } else {
            60.0 * (t / (self.kt * water_density * self.diameter_m.powi(4))).sqrt()
        };
        (sign * rpm).clamp(-self.max_rpm, self.max_rpm)
    }

    /// Model thrust (N, signed) for shaft speed (model rpm, signed).
    pub fn thrust_for_rpm(&self, rpm: f64, water_density: f64) -> f64 {
        let sign = rpm.signum();
        let r = rpm.abs();
        let t = if self.table.len() >= 2 {
            interpolate(&self.table, r, 1, 0)
        } else {
            let n = r / 60.0;
            self.kt * water_density * n * n * self.diameter_m.powi(4)
        };
        sign * t
    }
}

fn interpolate(table: &[[f64; 2]], x: f64, from: usize, to: usize) -> f64 {
    let n = table.len();
    if x <= table[0][from] {
        return table[0][to]
            * if table[0][from] > 0.0 {
                x / table[0][from]
            } else {
                1.0
            };
    }
    for k in 1..n {
        if x <= table[k][from] {
            let (a, b) = (table[k - 1], table[k]);
            return a[to] + (b[to] - a[to]) * (x - a[from]) / (b[from] - a[from]);
        }
    }
    table[n - 1][to]
}

/// Full-scale thrust (N) → model rpm.
pub fn command_rpm(
    scale: &FroudeScale,
    cal: &Calibration,
    full_thrust_n: f64,
    model_water_density: f64,
) -> f64 {
    cal.rpm_for_thrust(
        scale.to_model_scale(Quantity::Force, full_thrust_n),
        model_water_density,
    )
}

/// Angle (rad) → i16 in 0.01° over (−180°, 180°].
pub fn encode_azimuth(rad: f64) -> u16 {
    let deg = shared_types::frames::wrap_to_pi(rad).to_degrees();
    ((deg * 100.0).round().clamp(-18000.0, 18000.0) as i16) as u16
}

pub fn decode_azimuth(raw: u16) -> f64 {
    (raw as i16 as f64 / 100.0).to_radians()
}

pub fn encode_rpm(rpm: f64) -> u16 {
    (rpm.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16) as u16
}

pub fn decode_rpm(raw: u16) -> f64 {
    raw as i16 as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thrust_rpm_round_trip_and_known_value() {
        let cal = Calibration {
            kt: 0.4,
            diameter_m: 0.08,
            max_rpm: 4000.0,
            table: vec![],
        };
        // 2.146 N model thrust (a 275 kN azimuth at 1:50, γ 1.025): n = √(T/(K_T ρ D⁴)).
        let scale = FroudeScale::new(50.0, 1.025).unwrap();
        let rpm = command_rpm(&scale, &cal, 275e3, 1000.0);
        let expected =
            60.0 * (275e3 / (1.025 * 125_000.0) / (0.4 * 1000.0 * 0.08f64.powi(4))).sqrt();
        assert!((rpm - expected).abs() < 1e-9, "{rpm} vs {expected}");
        assert!((cal.thrust_for_rpm(rpm, 1000.0) - 275e3 / (1.025 * 125_000.0)).abs() < 1e-9);
        assert!(cal.rpm_for_thrust(-1.0, 1000.0) < 0.0);
        assert_eq!(cal.rpm_for_thrust(1e9, 1000.0), 4000.0);
        let table = Calibration {
            table: vec![[0.0, 0.0], [1.0, 1000.0], [4.0, 2000.0]],
            ..cal
        };
        assert!((table.rpm_for_thrust(2.5, 1000.0) - 1500.0).abs() < 1e-9);
        assert!((table.thrust_for_rpm(-1500.0, 1000.0) + 2.5).abs() < 1e-9);
    }

    #[test]
    fn azimuth_and_rpm_encoding() {
        assert_eq!(encode_azimuth(std::f64::consts::FRAC_PI_2) as i16, 9000);
        assert_eq!(encode_azimuth(-0.5f64.to_radians()) as i16, -50);
        assert!((decode_azimuth(encode_azimuth(1.234)) - 1.234).abs() < 1e-4);
        assert_eq!(decode_rpm(encode_rpm(-1234.4)), -1234.0);
        assert_eq!(decode_rpm(encode_rpm(1e9)), i16::MAX as f64);
    }
}
