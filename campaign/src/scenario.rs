//! Scenario and campaign files (TOML). Unknown keys are errors naming the file and the key.
//!
//! A scenario: duration, environment (as in `config/environments`), a setpoint schedule, and
//! optional controller parameter overrides. A campaign: a base scenario run once per
//! environment direction of a sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plant_sim::environment::EnvironmentConfig;
use serde::Deserialize;
use shared_types::config::{load_toml, ConfigError};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetpointStep {
    /// Vessel time (s) from which this setpoint holds.
    pub at_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub psi_deg: f64,
}

impl SetpointStep {
    /// The position-hold setpoint message of this step (header left to the publisher).
    pub fn to_setpoint(&self) -> shared_types::Setpoint {
        shared_types::Setpoint {
            x_m: self.x_m,
            y_m: self.y_m,
            psi_rad: self.psi_deg.to_radians(),
            mode: shared_types::SetpointMode::PositionHold as u32,
            ..Default::default()
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub duration_s: f64,
    #[serde(default)]
    pub environment: EnvironmentConfig,
    /// Empty: hold the start position.
    #[serde(default, rename = "setpoint")]
    pub setpoints: Vec<SetpointStep>,
    /// Controller parameter file the scenario is meant for (relative to the scenario file;
    /// resolved on load). `holdfast run` starts the sim set with it; a campaign's own file
    /// takes precedence.
    #[serde(default)]
    pub controller_params: Option<PathBuf>,
    /// Controller parameter overrides by name (`pid.kp_x = 5e5`, `algorithm.allocator = "qp"`).
    #[serde(default)]
    pub controller: BTreeMap<String, toml::Value>,
    /// Seconds at the start left out of the metrics (transient).
    #[serde(default = "transient")]
    pub transient_s: f64,
    /// Parameter changes at given vessel times (`[[parameter_change]]`), in time order:
    /// applied before the first controller cycle at or after `at_s`, and recorded as the
    /// controller process records an operator's change (so a replay repeats them).
    #[serde(default, rename = "parameter_change")]
    pub parameter_changes: Vec<TimedParameterChange>,
    /// Where the vessel starts, at rest (default: the origin, heading north).
    #[serde(default)]
    pub start: Option<StartPose>,
    /// The controller's step h (vessel s); the plant steps at most 0.05 s, an integer number of
    /// times per h. A twin takes its recording's h (a basin set's may be one QTM frame).
    #[serde(default = "controller_step")]
    pub controller_step_s: f64,
}

fn controller_step() -> f64 {
    shared_types::config::DEFAULT_CONTROLLER_STEP_S
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    pub x_m: f64,
    pub y_m: f64,
    pub psi_deg: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedParameterChange {
    pub at_s: f64,
    pub name: String,
    pub value: toml::Value,
}

fn transient() -> f64 {
    300.0
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub from_deg: f64,
    pub to_deg: f64,
    pub step_deg: f64,
}

/// One controller configuration a campaign runs every direction with.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantFile {
    pub name: String,
    /// Parameter file (relative to the campaign file); default: the campaign's.
    pub controller_params: Option<PathBuf>,
    /// Overrides by name, applied after the file (and before the scenario's own overrides).
    #[serde(default)]
    pub controller: BTreeMap<String, toml::Value>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    pub name: String,
    /// The scenario every run starts from.
    pub scenario: PathBuf,
    /// The controller parameter file of the runs (relative to the campaign file); default:
    /// the scenario's.
    pub controller_params: Option<PathBuf>,
    /// Environment directions: waves, wind and current all turned to each.
    pub directions: Sweep,
    /// Overrides the scenario's duration (s).
    pub duration_s: Option<f64>,
    /// Controller configurations to compare; none: one run per direction with
    /// `controller_params`.
    #[serde(default, rename = "variant")]
    pub variants: Vec<VariantFile>,
}

/// A campaign's variant, resolved: its folder name, parameter file and overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    pub name: String,
    /// Folder under `recordings/` (empty for a campaign without variants).
    pub folder: String,
    pub controller_params: PathBuf,
    pub controller: BTreeMap<String, toml::Value>,
}

impl Scenario {
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        let mut s: Self = load_toml(file)?;
        s.validate(file)?;
        let base = file.parent().unwrap_or(Path::new("."));
        s.controller_params = s.controller_params.map(|p| base.join(p));
        Ok(s)
    }

    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        if !(self.duration_s.is_finite()
            && self.duration_s > 0.0
            && self.duration_s <= 7.0 * 86400.0)
        {
            return Err(ConfigError::new(
                file,
                "duration_s",
                format!("must be within (0, 1 week], got {}", self.duration_s),
            ));
        }
        if !(self.transient_s >= 0.0 && self.transient_s < self.duration_s) {
            return Err(ConfigError::new(
                file,
                "transient_s",
                format!("must be within [0, duration_s), got {}", self.transient_s),
            ));
        }
        for (i, s) in self.setpoints.iter().enumerate() {
            if ![s.at_s, s.x_m, s.y_m, s.psi_deg]
                .iter()
                .all(|v| v.is_finite())
                || s.at_s < 0.0
            {
                return Err(ConfigError::new(
                    file,
                    format!("setpoint[{i}]"),
                    "needs finite at_s ≥ 0, x_m, y_m, psi_deg",
                ));
            }
            if i > 0 && s.at_s < self.setpoints[i - 1].at_s {
                return Err(ConfigError::new(
                    file,
                    format!("setpoint[{i}].at_s"),
                    "setpoints must be in time order",
                ));
            }
        }
        if !(self.controller_step_s > 0.0 && self.controller_step_s <= 10.0) {
            return Err(ConfigError::new(
                file,
                "controller_step_s",
                format!("must be within (0, 10] s, got {}", self.controller_step_s),
            ));
        }
        if let Some(p) = &self.start {
            if ![p.x_m, p.y_m, p.psi_deg].iter().all(|v| v.is_finite()) {
                return Err(ConfigError::new(
                    file,
                    "start",
                    "needs finite x_m, y_m, psi_deg",
                ));
            }
        }
        for (i, c) in self.parameter_changes.iter().enumerate() {
            if !(c.at_s.is_finite() && c.at_s >= 0.0) {
                return Err(ConfigError::new(
                    file,
                    format!("parameter_change[{i}].at_s"),
                    format!("must be finite and ≥ 0, got {}", c.at_s),
                ));
            }
            if i > 0 && c.at_s < self.parameter_changes[i - 1].at_s {
                return Err(ConfigError::new(
                    file,
                    format!("parameter_change[{i}].at_s"),
                    "parameter changes must be in time order",
                ));
            }
        }
        // A fault after the end would never be applied, and the run would report on a fault
        // it never saw.
        for (i, f) in self.environment.thruster_faults.iter().enumerate() {
            if f.at_s >= self.duration_s {
                return Err(ConfigError::new(
                    file,
                    format!("thruster_fault[{i}].at_s"),
                    format!(
                        "{} s is not within the run (duration_s = {} s): the fault would never happen",
                        f.at_s, self.duration_s
                    ),
                ));
            }
        }
        self.environment.validate(file)
    }

    /// The same scenario with waves, wind and current all going towards `direction_deg`.
    pub fn towards(&self, direction_deg: f64) -> Self {
        let mut s = self.clone();
        if let Some(w) = &mut s.environment.waves {
            w.direction_deg = direction_deg;
        }
        if let Some(w) = &mut s.environment.wind {
            w.direction_deg = direction_deg;
        }
        if let Some(c) = &mut s.environment.current {
            c.direction_deg = direction_deg;
        }
        s.name = format!("{} towards {direction_deg:.0}°", self.name);
        s
    }

    /// The setpoint in force at vessel time `t`.
    pub fn setpoint_at(&self, t: f64) -> Option<&SetpointStep> {
        self.setpoints.iter().rev().find(|s| s.at_s <= t)
    }
}

impl CampaignFile {
    pub fn load(file: &Path) -> Result<(Self, Scenario), ConfigError> {
        let c: Self = load_toml(file)?;
        let d = &c.directions;
        if !(d.step_deg > 0.0
            && d.to_deg >= d.from_deg
            && (d.to_deg - d.from_deg) / d.step_deg <= 3600.0)
        {
            return Err(ConfigError::new(
                file,
                "directions",
                "needs step_deg > 0 and to_deg ≥ from_deg",
            ));
        }
        let base = file.parent().unwrap_or(Path::new("."));
        let mut scenario = Scenario::load(&base.join(&c.scenario))?;
        if let Some(d) = c.duration_s {
            scenario.duration_s = d;
            scenario.validate(file)?;
        }
        Ok((c, scenario))
    }

    /// The variants to run, with paths resolved against the campaign file `file`. Errors when
    /// no parameter file is named anywhere, or two variants share a folder.
    pub fn resolved_variants(
        &self,
        file: &Path,
        scenario: &Scenario,
    ) -> Result<Vec<Variant>, ConfigError> {
        let base = file.parent().unwrap_or(Path::new("."));
        let default = self
            .controller_params
            .as_ref()
            .map(|p| base.join(p))
            .or_else(|| scenario.controller_params.clone());
        let need = |key: &str| {
            ConfigError::new(
                file,
                key,
                "name the controller parameter file the runs use (controller_params), here or in the scenario",
            )
        };
        if self.variants.is_empty() {
            return Ok(vec![Variant {
                name: self.name.clone(),
                folder: String::new(),
                controller_params: default.ok_or_else(|| need("controller_params"))?,
                controller: BTreeMap::new(),
            }]);
        }
        let mut out: Vec<Variant> = Vec::new();
        for (i, v) in self.variants.iter().enumerate() {
            let folder = format!("{:02}-{}", i + 1, slug(&v.name));
            let params = match &v.controller_params {
                Some(p) => base.join(p),
                None => default
                    .clone()
                    .ok_or_else(|| need(&format!("variant[{i}].controller_params")))?,
            };
            out.push(Variant {
                name: v.name.clone(),
                folder,
                controller_params: params,
                controller: v.controller.clone(),
            });
        }
        Ok(out)
    }

    pub fn directions(&self) -> Vec<f64> {
        let d = &self.directions;
        let n = ((d.to_deg - d.from_deg) / d.step_deg).floor() as usize;
        (0..=n)
            .map(|k| d.from_deg + k as f64 * d.step_deg)
            .collect()
    }
}

/// A folder-safe form of a name: lowercase letters, digits and dashes.
pub fn slug(name: &str) -> String {
    let mut s = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
    }
    s.trim_end_matches('-').to_string()
}

#[cfg(test)]
mod tests {
    use super::Scenario;

    #[test]
    fn a_thruster_fault_after_the_run_is_refused() {
        let dir = std::env::temp_dir().join(format!("hf_scn_fault_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("s.toml");
        let text = |at_s: f64| {
            format!(
                "name = \"f\"\nduration_s = 100.0\ntransient_s = 0.0\n\
                 [[environment.thruster_fault]]\nat_s = {at_s:?}\nthruster = 2\nkind = \"lost\"\n"
            )
        };
        std::fs::write(&file, text(50.0)).unwrap();
        Scenario::load(&file).unwrap();
        std::fs::write(&file, text(150.0)).unwrap();
        let e = Scenario::load(&file).unwrap_err().to_string();
        assert!(
            e.contains("thruster_fault[0].at_s") && e.contains("never happen"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
