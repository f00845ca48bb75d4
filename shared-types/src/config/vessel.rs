//! The vessel file: main dimensions, mass properties and the thruster table.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::dnv::{self, RedundancyGroupFile};
use super::{
    load_toml, parse_toml, Checker, ConfigError, DnvThruster, HullParticulars, RedundancyGroup,
};
use crate::messages::MAX_THRUSTERS;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThrusterKind {
    /// Fixed transverse tunnel thruster, bidirectional.
    Tunnel,
    /// Rotatable azimuth thruster (thrust ahead only, unless astern is configured).
    Azimuth,
    /// Fixed main propeller, bidirectional.
    Propeller,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MainDimensions {
    pub lpp_m: f64,
    pub beam_m: f64,
    pub draught_m: f64,
    pub displacement_kg: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    pub mass_kg: f64,
    /// Centre of gravity relative to the reference point, in {b} (m).
    #[serde(deserialize_with = "super::exact::array")]
    pub cog_m: [f64; 3],
    /// Radii of gyration about the CoG: roll, pitch, yaw (m).
    #[serde(deserialize_with = "super::exact::array")]
    pub radii_of_gyration_m: [f64; 3],
}

/// One thruster as written in the file (angles in degrees).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThrusterFile {
    name: String,
    kind: ThrusterKind,
    /// Position of the thrust's point of action in {b} relative to the reference point: x, y (m).
    #[serde(deserialize_with = "super::exact::array")]
    position_m: [f64; 2],
    max_thrust_n: f64,
    /// Largest thrust astern (N, ≥ 0). Tunnels and propellers: default = max_thrust_n;
    /// azimuths: default 0 (they turn instead).
    max_astern_thrust_n: Option<f64>,
    /// How fast thrust may change (N/s).
    thrust_rate_n_per_s: f64,
    /// First-order lag of the thrust response (s), for the plant.
    #[serde(default = "default_time_constant")]
    time_constant_s: f64,
    /// Fixed thrust direction (tunnel default 90°, propeller default 0°). Not for azimuths.
    azimuth_deg: Option<f64>,
    /// Azimuth only: angle range and slew rate.
    azimuth_min_deg: Option<f64>,
    azimuth_max_deg: Option<f64>,
    slew_rate_deg_per_s: Option<f64>,
    /// Azimuth only: sectors [from, to] (deg, counter-clockwise from `from`) where thrust is
    /// not allowed (e.g. wash onto a neighbour or the hull).
    #[serde(default, deserialize_with = "super::exact::arrays")]
    forbidden_sectors_deg: Vec<[f64; 2]>,
    /// Propeller data for DP capability analysis (`holdfast capability`).
    dnv: Option<DnvThruster>,
}

fn default_time_constant() -> f64 {
    1.0
}

/// A validated thruster, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    pub name: String,
    pub kind: ThrusterKind,
    pub x_m: f64,
    pub y_m: f64,
    pub max_thrust_n: f64,
    pub max_astern_thrust_n: f64,
    pub thrust_rate_n_per_s: f64,
    pub time_constant_s: f64,
    /// Fixed direction for tunnels and propellers; the neutral direction for azimuths.
    pub fixed_azimuth_rad: f64,
    pub azimuth_min_rad: f64,
    pub azimuth_max_rad: f64,
    /// 0 for fixed thrusters.
    pub slew_rate_rad_per_s: f64,
    pub forbidden_sectors_rad: Vec<[f64; 2]>,
    /// DNV-ST-0111 inputs (needed by `holdfast capability` only).
    pub dnv: Option<DnvThruster>,
}

impl Thruster {
    pub fn is_rotatable(&self) -> bool {
        self.kind == ThrusterKind::Azimuth
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct VesselFile {
    name: String,
    main_dimensions: MainDimensions,
    mass: MassProperties,
    #[serde(rename = "thruster")]
    thrusters: Vec<ThrusterFile>,
    hull: Option<HullParticulars>,
    #[serde(default, rename = "redundancy_group")]
    redundancy_groups: Vec<RedundancyGroupFile>,
}

/// A validated vessel.
#[derive(Debug, Clone, PartialEq)]
pub struct VesselConfig {
    pub name: String,
    pub source: PathBuf,
    pub main_dimensions: MainDimensions,
    pub mass: MassProperties,
    pub thrusters: Vec<Thruster>,
    /// DNV-ST-0111 Level 1 hull particulars (needed by `holdfast capability` only).
    pub hull: Option<HullParticulars>,
    /// What one single failure loses: the file's groups, or one group per thruster.
    pub redundancy_groups: Vec<RedundancyGroup>,
}

impl VesselConfig {
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        Self::validate(file, load_toml(file)?)
    }

    pub fn parse(file: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::validate(file, parse_toml(file, text)?)
    }

    fn validate(file: &Path, raw: VesselFile) -> Result<Self, ConfigError> {
        let c = Checker { file };
        let d = &raw.main_dimensions;
        c.positive("main_dimensions.lpp_m", d.lpp_m)?;
        c.positive("main_dimensions.beam_m", d.beam_m)?;
        c.positive("main_dimensions.draught_m", d.draught_m)?;
        c.positive("main_dimensions.displacement_kg", d.displacement_kg)?;
        c.positive("mass.mass_kg", raw.mass.mass_kg)?;
        // Floating bodies at full scale, from a 5 m workboat to a 500 m VLCC and a 200 m-wide
        // semi-submersible: outside that a number is a unit mix-up (model scale, mm), not a
        // vessel. Proportions are not judged: a barge, a semi-submersible and a ship all float.
        c.in_range("main_dimensions.lpp_m", d.lpp_m, 5.0, 500.0)?;
        c.in_range("main_dimensions.beam_m", d.beam_m, 1.0, 200.0)?;
        c.in_range("main_dimensions.draught_m", d.draught_m, 0.3, 40.0)?;
        // A floating body displaces at most its Lpp × B × T box (a little more with a bulb or
        // flare below the waterline); a semi-submersible's columns and pontoons fill ~0.15 of
        // it. Tonnes written for kilograms give 0.001.
        let block = d.displacement_kg / (1025.0 * d.lpp_m * d.beam_m * d.draught_m);
        if !(0.05..=1.05).contains(&block) {
            return Err(c.err(
                "main_dimensions.displacement_kg",
                format!(
                    "gives a block coefficient of {block:.3} with Lpp × B × T (a floating body fills 0.05–1.05 of that box: a semi-submersible ~0.15, a ship 0.35–0.9, a barge ~0.95): check the units (kg, m)"
                ),
            ));
        }
        let ratio = raw.mass.mass_kg / d.displacement_kg;
        if !(0.9..=1.1).contains(&ratio) {
            return Err(c.err(
                "mass.mass_kg",
                format!(
                    "is {ratio:.2} × the displacement: a floating ship weighs what it displaces"
                ),
            ));
        }
        for (i, v) in raw.mass.cog_m.iter().enumerate() {
            c.finite(format!("mass.cog_m[{i}]"), *v)?;
        }
        c.in_range(
            "mass.cog_m[0]",
            raw.mass.cog_m[0],
            -0.5 * d.lpp_m,
            0.5 * d.lpp_m,
        )?;
        c.in_range(
            "mass.cog_m[1]",
            raw.mass.cog_m[1],
            -0.5 * d.beam_m,
            0.5 * d.beam_m,
        )?;
        for (i, v) in raw.mass.radii_of_gyration_m.iter().enumerate() {
            c.positive(format!("mass.radii_of_gyration_m[{i}]"), *v)?;
        }
        c.in_range(
            "mass.radii_of_gyration_m[0]",
            raw.mass.radii_of_gyration_m[0],
            0.1 * d.beam_m,
            d.beam_m,
        )?;
        for i in 1..3 {
            c.in_range(
                format!("mass.radii_of_gyration_m[{i}]"),
                raw.mass.radii_of_gyration_m[i],
                0.1 * d.lpp_m,
                0.5 * d.lpp_m,
            )?;
        }
        if raw.thrusters.is_empty() {
            return Err(c.err("thruster", "at least one [[thruster]] is required"));
        }
        if raw.thrusters.len() > MAX_THRUSTERS {
            return Err(c.err(
                "thruster",
                format!(
                    "{} thrusters given, at most {MAX_THRUSTERS} are supported",
                    raw.thrusters.len()
                ),
            ));
        }
        let mut thrusters = Vec::with_capacity(raw.thrusters.len());
        for (i, t) in raw.thrusters.into_iter().enumerate() {
            let key = |k: &str| format!("thruster[{i}].{k}");
            if t.name.trim().is_empty() {
                return Err(c.err(key("name"), "must not be empty"));
            }
            if let Some(j) = thrusters.iter().position(|o: &Thruster| o.name == t.name) {
                return Err(c.err(
                    key("name"),
                    format!("duplicate thruster name `{}` (also thruster[{j}])", t.name),
                ));
            }
            c.finite(key("position_m[0]"), t.position_m[0])?;
            c.finite(key("position_m[1]"), t.position_m[1])?;
            // On the hull: within the length and beam (plus a little for a stern propeller).
            c.in_range(
                key("position_m[0]"),
                t.position_m[0],
                -0.6 * d.lpp_m,
                0.6 * d.lpp_m,
            )?;
            c.in_range(
                key("position_m[1]"),
                t.position_m[1],
                -0.5 * d.beam_m,
                0.5 * d.beam_m,
            )?;
            c.positive(key("max_thrust_n"), t.max_thrust_n)?;
            // The largest DP thrusters give a few MN; more is a unit mix-up.
            c.in_range(key("max_thrust_n"), t.max_thrust_n, 1.0, 1e7)?;
            c.positive(key("thrust_rate_n_per_s"), t.thrust_rate_n_per_s)?;
            c.positive(key("time_constant_s"), t.time_constant_s)?;
            let rotatable = t.kind == ThrusterKind::Azimuth;
            let default_astern = if rotatable { 0.0 } else { t.max_thrust_n };
            let astern = t.max_astern_thrust_n.unwrap_or(default_astern);
            c.non_negative(key("max_astern_thrust_n"), astern)?;
            let (fixed, min, max, slew, sectors);
            if rotatable {
                if t.azimuth_deg.is_some() {
                    return Err(c.err(
                        key("azimuth_deg"),
                        "is for fixed thrusters; an azimuth uses azimuth_min_deg/azimuth_max_deg",
                    ));
                }
                let min_deg = t.azimuth_min_deg.unwrap_or(-180.0);
                let max_deg = t.azimuth_max_deg.unwrap_or(180.0);
                c.in_range(key("azimuth_min_deg"), min_deg, -360.0, 360.0)?;
                c.in_range(key("azimuth_max_deg"), max_deg, -360.0, 360.0)?;
                if max_deg <= min_deg {
                    return Err(c.err(
                        key("azimuth_max_deg"),
                        format!("must exceed azimuth_min_deg ({min_deg}), got {max_deg}"),
                    ));
                }
                let slew_deg = t.slew_rate_deg_per_s.ok_or_else(|| {
                    c.err(
                        key("slew_rate_deg_per_s"),
                        "is required for an azimuth thruster",
                    )
                })?;
                c.positive(key("slew_rate_deg_per_s"), slew_deg)?;
                for (k, s) in t.forbidden_sectors_deg.iter().enumerate() {
                    c.finite(key(&format!("forbidden_sectors_deg[{k}][0]")), s[0])?;
                    c.finite(key(&format!("forbidden_sectors_deg[{k}][1]")), s[1])?;
                }
                fixed = 0.0;
                min = min_deg.to_radians();
                max = max_deg.to_radians();
                slew = slew_deg.to_radians();
                sectors = t
                    .forbidden_sectors_deg
                    .iter()
                    .map(|s| [s[0].to_radians(), s[1].to_radians()])
                    .collect();
            } else {
                for (k, present) in [
                    ("azimuth_min_deg", t.azimuth_min_deg.is_some()),
                    ("azimuth_max_deg", t.azimuth_max_deg.is_some()),
                    ("slew_rate_deg_per_s", t.slew_rate_deg_per_s.is_some()),
                    ("forbidden_sectors_deg", !t.forbidden_sectors_deg.is_empty()),
                ] {
                    if present {
                        return Err(c.err(key(k), "is only for azimuth thrusters"));
                    }
                }
                let deg = t.azimuth_deg.unwrap_or(if t.kind == ThrusterKind::Tunnel {
                    90.0
                } else {
                    0.0
                });
                c.in_range(key("azimuth_deg"), deg, -180.0, 180.0)?;
                fixed = deg.to_radians();
                min = fixed;
                max = fixed;
                slew = 0.0;
                sectors = Vec::new();
            }
            if let Some(d) = &t.dnv {
                d.validate(&c, &key, t.kind == ThrusterKind::Tunnel)?;
            }
            let dnv = t.dnv;
            thrusters.push(Thruster {
                dnv,
                name: t.name,
                kind: t.kind,
                x_m: t.position_m[0],
                y_m: t.position_m[1],
                max_thrust_n: t.max_thrust_n,
                max_astern_thrust_n: astern,
                thrust_rate_n_per_s: t.thrust_rate_n_per_s,
                time_constant_s: t.time_constant_s,
                fixed_azimuth_rad: fixed,
                azimuth_min_rad: min,
                azimuth_max_rad: max,
                slew_rate_rad_per_s: slew,
                forbidden_sectors_rad: sectors,
            });
        }
        if let Some(h) = &raw.hull {
            h.validate(&c, d.lpp_m)?;
        }
        let names: Vec<String> = thrusters.iter().map(|t| t.name.clone()).collect();
        let redundancy_groups = dnv::redundancy_groups(&c, raw.redundancy_groups, &names)?;
        Ok(Self {
            name: raw.name,
            source: file.to_path_buf(),
            main_dimensions: raw.main_dimensions,
            mass: raw.mass,
            thrusters,
            hull: raw.hull,
            redundancy_groups,
        })
    }
}
