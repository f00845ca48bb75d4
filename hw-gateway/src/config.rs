//! The gateway file (`config/gateway/*.toml`): QTM session, basin frame, scale, loss handling,
//! PLC link and thruster calibrations.

use std::path::Path;

use serde::Deserialize;
use shared_types::config::{load_toml, ConfigError};

use crate::plc::map::{Calibration, RegisterMap};
use crate::pose::BasinFrame;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QtmConfig {
    pub host: String,
    #[serde(default = "qtm_port")]
    pub port: u16,
    /// Rigid-body name in QTM's 6D settings.
    pub body: String,
    #[serde(default = "qtm_rate")]
    pub rate_hz: u32,
    #[serde(default = "connect_timeout")]
    pub connect_timeout_ms: u64,
}

fn qtm_port() -> u16 {
    22223
}
fn qtm_rate() -> u32 {
    100
}
fn connect_timeout() -> u64 {
    1000
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleConfig {
    /// λ = L_full / L_model.
    pub lambda: f64,
    /// γ = ρ_full / ρ_model.
    pub gamma: f64,
    /// Basin water density (kg/m³), for the thrust calibration.
    #[serde(default = "fresh_water")]
    pub model_water_density_kg_m3: f64,
}

fn fresh_water() -> f64 {
    1000.0
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossConfig {
    /// A gap longer than this (wall ms) flags the held pose stale.
    pub stale_after_ms: u64,
    /// A gap longer than this marks the state invalid.
    pub invalid_after_ms: u64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityConfig {
    /// Low-pass time constant of the velocity estimate (full-scale s).
    pub filter_s: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlcConfig {
    pub host: String,
    #[serde(default = "modbus_port")]
    pub port: u16,
    #[serde(default = "unit")]
    pub unit: u8,
    #[serde(default = "plc_timeout")]
    pub timeout_ms: u64,
    /// PLC cycles per wall second.
    #[serde(default = "plc_rate")]
    pub rate_hz: f64,
    /// A thrust command older than this (wall ms) is replaced by zero rpm.
    #[serde(default = "command_timeout")]
    pub command_timeout_ms: u64,
    #[serde(default)]
    pub map: RegisterMap,
    /// One per vessel thruster, in the vessel file's order.
    pub thruster: Vec<Calibration>,
    /// When a thruster that does not follow its command is reported failed.
    #[serde(default)]
    pub follow: crate::plc::follow::FollowConfig,
}

fn modbus_port() -> u16 {
    502
}
fn unit() -> u8 {
    1
}
fn plc_timeout() -> u64 {
    100
}
fn plc_rate() -> f64 {
    50.0
}
fn command_timeout() -> u64 {
    500
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GatewayConfig {
    pub qtm: QtmConfig,
    pub basin_frame: BasinFrame,
    pub scale: ScaleConfig,
    pub loss: LossConfig,
    pub velocity: VelocityConfig,
    pub plc: PlcConfig,
}

impl GatewayConfig {
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        Self::validate(file, load_toml(file)?)
    }

    /// Parses `text` as if read from `file` (e.g. a recording's attached gateway file).
    pub fn parse(file: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::validate(file, shared_types::config::parse_toml(file, text)?)
    }

    fn validate(file: &Path, c: Self) -> Result<Self, ConfigError> {
        let err = |k: &str, r: String| ConfigError::new(file, k, r);
        shared_types::froude::FroudeScale::new(c.scale.lambda, c.scale.gamma)
            .map_err(|e| err("scale", e.to_string()))?;
        crate::pose::FrameMap::new(&c.basin_frame)
            .map_err(|e| err("basin_frame", e.to_string()))?;
        if !(1..=1000).contains(&c.qtm.rate_hz) {
            return Err(err(
                "qtm.rate_hz",
                format!("must be within 1..=1000, got {}", c.qtm.rate_hz),
            ));
        }
        if c.loss.stale_after_ms == 0 || c.loss.invalid_after_ms <= c.loss.stale_after_ms {
            return Err(err(
                "loss.invalid_after_ms",
                format!("must exceed stale_after_ms ({}) > 0", c.loss.stale_after_ms),
            ));
        }
        if !(c.plc.rate_hz > 0.0 && c.plc.rate_hz <= 1000.0) {
            return Err(err(
                "plc.rate_hz",
                format!("must be within (0, 1000], got {}", c.plc.rate_hz),
            ));
        }
        c.plc.follow.check().map_err(|(key, why)| err(key, why))?;
        for (i, t) in c.plc.thruster.iter().enumerate() {
            if !(t.kt > 0.0 && t.diameter_m > 0.0 && t.max_rpm > 0.0) && t.table.len() < 2 {
                return Err(err(
                    &format!("plc.thruster[{i}]"),
                    "needs kt, diameter_m and max_rpm > 0 (or a table)".into(),
                ));
            }
        }
        for (key, host) in [("qtm.host", &c.qtm.host), ("plc.host", &c.plc.host)] {
            if host.trim().is_empty() {
                return Err(err(key, "must name a host (a name or an address)".into()));
            }
        }
        for (key, ms) in [
            ("qtm.connect_timeout_ms", c.qtm.connect_timeout_ms),
            ("plc.timeout_ms", c.plc.timeout_ms),
            ("plc.command_timeout_ms", c.plc.command_timeout_ms),
        ] {
            if ms == 0 {
                return Err(err(key, "must be > 0 ms".into()));
            }
        }
        // The command block is written and the feedback block read every cycle: they must not
        // share a register.
        let (cs, fs) = (
            c.plc.map.command_start as u32,
            c.plc.map.feedback_start as u32,
        );
        let (cl, fl) = (
            crate::plc::map::COMMAND_LEN as u32,
            crate::plc::map::FEEDBACK_LEN as u32,
        );
        if cs < fs + fl && fs < cs + cl {
            return Err(err(
                "plc.map",
                format!(
                    "the command block (HR {cs}..{}) and the feedback block (HR {fs}..{}) overlap",
                    cs + cl - 1,
                    fs + fl - 1
                ),
            ));
        }
        if !(c.velocity.filter_s.is_finite() && c.velocity.filter_s >= 0.0) {
            return Err(err(
                "velocity.filter_s",
                format!("must be ≥ 0, got {}", c.velocity.filter_s),
            ));
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_with(replace: (&str, &str)) -> Result<GatewayConfig, ConfigError> {
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/gateway/basin.toml");
        let text = std::fs::read_to_string(&base).unwrap();
        assert!(text.contains(replace.0), "{}", replace.0);
        let dir = std::env::temp_dir().join(format!("hf_gw_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("gateway.toml");
        std::fs::write(&f, text.replacen(replace.0, replace.1, 1)).unwrap();
        GatewayConfig::load(&f)
    }

    #[test]
    fn empty_hosts_zero_timeouts_and_overlapping_maps_are_refused() {
        assert!(load_with(("command_start = 0", "command_start = 0")).is_ok());
        let e = load_with(("host = \"plc.basin.lan\"", "host = \" \"")).unwrap_err();
        assert_eq!(e.key, "plc.host", "{e}");
        let e = load_with(("command_timeout_ms = 500", "command_timeout_ms = 0")).unwrap_err();
        assert_eq!(e.key, "plc.command_timeout_ms", "{e}");
        let e = load_with(("feedback_start = 100", "feedback_start = 5")).unwrap_err();
        assert!(e.key == "plc.map" && e.reason.contains("overlap"), "{e}");
        let e = load_with(("origin_mm = [0.0, 0.0, 0.0]", "origin_mm = [0.0, 0.0]")).unwrap_err();
        assert!(
            e.key.ends_with("origin_mm") && e.reason.contains("exactly 3"),
            "{e}"
        );
    }
}
