//! The environment: waves (first-order and slowly varying drift loads), wind and current.
//! Directions in configuration are where each goes *towards*, in {n}, degrees from north.

pub mod current;
pub mod gust;
pub mod waves;

use serde::Deserialize;

#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WaveConditions {
    pub hs_m: f64,
    pub tp_s: f64,
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Propagation direction (towards), degrees from north.
    pub direction_deg: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "default_components")]
    pub components: usize,
    /// Include the slowly varying drift (Newman's approximation).
    #[serde(default = "yes")]
    pub drift: bool,
    /// Include the first-order (wave-frequency) loads.
    #[serde(default = "yes")]
    pub first_order: bool,
}

fn default_gamma() -> f64 {
    3.3
}
fn default_components() -> usize {
    200
}
fn yes() -> bool {
    true
}

#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct WindConditions {
    /// Mean speed at 10 m (m/s).
    pub speed_m_s: f64,
    /// Direction the wind blows towards, degrees from north.
    pub direction_deg: f64,
    /// Gusts on top of the mean: `"npd"` (the NPD/API spectrum, see `gust`), or none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gust: Option<GustKind>,
    /// Seed of the gust realisation.
    #[serde(default)]
    pub gust_seed: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GustKind {
    Npd,
}

/// What happens to one thruster, from `at_s` on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultKind {
    /// Zero thrust.
    Lost,
    /// Thrust and azimuth stay where they are.
    Stuck,
    /// At most `fraction` of the rated thrust.
    Degraded,
}

/// A scheduled thruster fault (`[[thruster_fault]]`).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterFault {
    /// Vessel time (s) the fault starts.
    pub at_s: f64,
    /// Thruster number as in the vessel file, from 1.
    pub thruster: usize,
    pub kind: FaultKind,
    /// For `degraded`: the fraction of the rating left, in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fraction: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentConditions {
    pub speed_m_s: f64,
    /// Direction the current sets towards, degrees from north.
    pub direction_deg: f64,
}

/// An environment file (`config/environments/*.toml`): everything that happens to the vessel
/// in a run — sea state, wind, current, and scheduled thruster faults. Any section may be left
/// out.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentConfig {
    pub waves: Option<WaveConditions>,
    pub wind: Option<WindConditions>,
    pub current: Option<CurrentConditions>,
    #[serde(
        default,
        rename = "thruster_fault",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub thruster_faults: Vec<ThrusterFault>,
}

impl EnvironmentConfig {
    pub fn load(file: &std::path::Path) -> Result<Self, shared_types::config::ConfigError> {
        let e: Self = shared_types::config::load_toml(file)?;
        e.validate(file)?;
        Ok(e)
    }

    pub fn validate(
        &self,
        file: &std::path::Path,
    ) -> Result<(), shared_types::config::ConfigError> {
        use shared_types::config::ConfigError;
        let bad = |k: &str, r: String| ConfigError::new(file, k, r);
        if let Some(w) = &self.waves {
            if !(w.hs_m.is_finite() && w.hs_m >= 0.0 && w.hs_m <= 30.0) {
                return Err(bad(
                    "waves.hs_m",
                    format!("must be within [0, 30] m, got {}", w.hs_m),
                ));
            }
            if !(w.tp_s.is_finite() && w.tp_s >= 2.0 && w.tp_s <= 30.0) {
                return Err(bad(
                    "waves.tp_s",
                    format!("must be within [2, 30] s, got {}", w.tp_s),
                ));
            }
            if !(w.gamma.is_finite() && (1.0..=10.0).contains(&w.gamma)) {
                return Err(bad(
                    "waves.gamma",
                    format!("must be within [1, 10], got {}", w.gamma),
                ));
            }
            if !w.direction_deg.is_finite() {
                return Err(bad("waves.direction_deg", "must be finite".into()));
            }
            if !(10..=5000).contains(&w.components) {
                return Err(bad(
                    "waves.components",
                    format!("must be within [10, 5000], got {}", w.components),
                ));
            }
        }
        if let Some(w) = &self.wind {
            if !(w.speed_m_s.is_finite()
                && (0.0..=80.0).contains(&w.speed_m_s)
                && w.direction_deg.is_finite())
            {
                return Err(bad(
                    "wind",
                    format!(
                        "speed must be within [0, 80] m/s and direction finite, got {} m/s, {}°",
                        w.speed_m_s, w.direction_deg
                    ),
                ));
            }
        }
        for (i, f) in self.thruster_faults.iter().enumerate() {
            let key = |k: &str| format!("thruster_fault[{i}].{k}");
            if !(f.at_s.is_finite() && f.at_s >= 0.0) {
                return Err(bad(
                    &key("at_s"),
                    format!("must be a time ≥ 0 s, got {}", f.at_s),
                ));
            }
            if f.thruster == 0 {
                return Err(bad(
                    &key("thruster"),
                    "thrusters are numbered from 1".into(),
                ));
            }
            match (f.kind, f.fraction) {
                (FaultKind::Degraded, Some(x)) if (0.0..=1.0).contains(&x) => {}
                (FaultKind::Degraded, other) => {
                    return Err(bad(
                        &key("fraction"),
                        format!("a degraded thruster needs fraction within [0, 1], got {other:?}"),
                    ))
                }
                (_, Some(_)) => {
                    return Err(bad(&key("fraction"), "only for kind = \"degraded\"".into()))
                }
                (_, None) => {}
            }
        }
        if let Some(c) = &self.current {
            if !(c.speed_m_s.is_finite()
                && (0.0..=5.0).contains(&c.speed_m_s)
                && c.direction_deg.is_finite())
            {
                return Err(bad(
                    "current",
                    format!(
                        "speed must be within [0, 5] m/s and direction finite, got {} m/s, {}°",
                        c.speed_m_s, c.direction_deg
                    ),
                ));
            }
        }
        Ok(())
    }
}
