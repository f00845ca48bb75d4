//! The vessel file's inputs for DP capability analysis (DNV-ST-0111): each thruster's
//! propeller data, the hull particulars of the Level 1 load formulas, and the redundancy groups
//! (which thrusters fail together in the worst-case single failure).

use serde::Deserialize;

use super::{Checker, ConfigError};

/// Propeller type, for η1 of the nominal thrust T = η1 η2 (D P)^(2/3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PropellerType {
    /// Open propeller (azimuth, pod or shaft): η1 = 800.
    Open,
    /// Ducted (nozzle) propeller: η1 = 1200.
    Ducted,
    /// Contra-rotating propellers: η1 = 950.
    ContraRotating,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pitch {
    Fixed,
    Controllable,
}

/// Tunnel inlet shape, for the tunnel's η2 (both directions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TunnelInlet {
    /// Broken (sharp-cornered) inlet: η2 = 1.0.
    Broken,
    /// Rounded inlet: η2 = 1.07.
    Rounded,
    /// Anything else: η2 = 0.93.
    Other,
}

/// A thruster's `[thruster.dnv]` table (checked when the vessel file is loaded).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DnvThruster {
    pub propeller: PropellerType,
    pub pitch: Pitch,
    pub diameter_m: f64,
    /// Brake power available in DP (kW); 50 % of MCR where torque limits are not documented.
    pub brake_power_kw: f64,
    /// Depth of the shaft centre below the calm waterline (m), for ventilation.
    pub shaft_submergence_m: f64,
    /// Tunnel thrusters only.
    pub tunnel_inlet: Option<TunnelInlet>,
}

impl DnvThruster {
    pub(super) fn validate(
        &self,
        c: &Checker<'_>,
        key: &dyn Fn(&str) -> String,
        tunnel: bool,
    ) -> Result<(), ConfigError> {
        c.in_range(key("dnv.diameter_m"), self.diameter_m, 0.1, 15.0)?;
        c.in_range(
            key("dnv.brake_power_kw"),
            self.brake_power_kw,
            1.0,
            50_000.0,
        )?;
        c.in_range(
            key("dnv.shaft_submergence_m"),
            self.shaft_submergence_m,
            0.0,
            50.0,
        )?;
        match (tunnel, self.tunnel_inlet) {
            (true, None) => Err(c.err(
                key("dnv.tunnel_inlet"),
                "is required for a tunnel thruster: \"broken\", \"rounded\" or \"other\"",
            )),
            (false, Some(_)) => Err(c.err(key("dnv.tunnel_inlet"), "is only for tunnel thrusters")),
            _ => Ok(()),
        }
    }
}

/// `[hull]`: the particulars of DNV-ST-0111's Level 1 current and wave-drift formulas (the
/// wind areas are the plant file's `[wind]`). x is in the vessel's reference frame (forward +).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HullParticulars {
    /// Los: length of the submerged body (m).
    pub submerged_length_m: f64,
    /// x of the middle of Los (m).
    pub submerged_length_centre_x_m: f64,
    /// A_L,current: lateral projected area under water (m²).
    pub lateral_underwater_area_m2: f64,
    /// x_L,current: its centroid (m).
    pub lateral_underwater_centroid_x_m: f64,
    /// A_WLaft: waterplane area aft of Lpp/2 (m²).
    pub aft_waterplane_area_m2: f64,
    /// Bow angle atan((B/4) / (x_max − x_B/4)) (degrees): how fine the bow's waterline is.
    pub bow_angle_deg: f64,
}

impl HullParticulars {
    pub(super) fn validate(&self, c: &Checker<'_>, lpp_m: f64) -> Result<(), ConfigError> {
        c.in_range(
            "hull.submerged_length_m",
            self.submerged_length_m,
            0.5 * lpp_m,
            1.3 * lpp_m,
        )?;
        c.in_range(
            "hull.submerged_length_centre_x_m",
            self.submerged_length_centre_x_m,
            -0.5 * lpp_m,
            0.5 * lpp_m,
        )?;
        c.positive(
            "hull.lateral_underwater_area_m2",
            self.lateral_underwater_area_m2,
        )?;
        c.in_range(
            "hull.lateral_underwater_centroid_x_m",
            self.lateral_underwater_centroid_x_m,
            -0.5 * lpp_m,
            0.5 * lpp_m,
        )?;
        c.positive("hull.aft_waterplane_area_m2", self.aft_waterplane_area_m2)?;
        c.in_range("hull.bow_angle_deg", self.bow_angle_deg, 1.0, 89.0)?;
        Ok(())
    }
}

/// `[[redundancy_group]]` as written: thrusters by their number in the file, from 1.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RedundancyGroupFile {
    pub name: String,
    pub thrusters: Vec<usize>,
}

/// Thrusters lost together by one single failure (a switchboard, an engine room).
#[derive(Debug, Clone, PartialEq)]
pub struct RedundancyGroup {
    pub name: String,
    /// Thruster indices (from 0).
    pub thrusters: Vec<usize>,
}

/// The groups of the file, validated; one per thruster when the file names none.
pub(super) fn redundancy_groups(
    c: &Checker<'_>,
    groups: Vec<RedundancyGroupFile>,
    thruster_names: &[String],
) -> Result<Vec<RedundancyGroup>, ConfigError> {
    if groups.is_empty() {
        return Ok(thruster_names
            .iter()
            .enumerate()
            .map(|(i, n)| RedundancyGroup {
                name: format!("loss of {n}"),
                thrusters: vec![i],
            })
            .collect());
    }
    let mut out: Vec<RedundancyGroup> = Vec::with_capacity(groups.len());
    for (g, raw) in groups.into_iter().enumerate() {
        let key = |k: &str| format!("redundancy_group[{g}].{k}");
        if raw.name.trim().is_empty() {
            return Err(c.err(key("name"), "must not be empty"));
        }
        if out.iter().any(|o| o.name == raw.name) {
            return Err(c.err(key("name"), format!("duplicate group name `{}`", raw.name)));
        }
        if raw.thrusters.is_empty() {
            return Err(c.err(key("thrusters"), "names no thruster"));
        }
        let mut thrusters = Vec::with_capacity(raw.thrusters.len());
        for &n in &raw.thrusters {
            if n == 0 || n > thruster_names.len() {
                return Err(c.err(
                    key("thrusters"),
                    format!(
                        "thruster {n} does not exist (numbers from 1 to {})",
                        thruster_names.len()
                    ),
                ));
            }
            if thrusters.contains(&(n - 1)) {
                return Err(c.err(key("thrusters"), format!("thruster {n} is listed twice")));
            }
            thrusters.push(n - 1);
        }
        if thrusters.len() == thruster_names.len() {
            return Err(c.err(
                key("thrusters"),
                "holds every thruster: a single failure that loses them all leaves nothing to analyse",
            ));
        }
        out.push(RedundancyGroup {
            name: raw.name,
            thrusters,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::config::VesselConfig;

    fn bundled() -> String {
        std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
        )
        .unwrap()
    }

    fn error(text: &str) -> String {
        VesselConfig::parse(Path::new("v.toml"), text)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn groups_default_to_one_per_thruster_and_bad_ones_are_named() {
        let v = VesselConfig::parse(Path::new("v.toml"), &bundled()).unwrap();
        assert_eq!(v.redundancy_groups.len(), 4);
        assert_eq!(v.redundancy_groups[2].thrusters, vec![2]);
        assert!(v.hull.is_some() && v.thrusters.iter().all(|t| t.dnv.is_some()));
        let with = |g: &str| format!("{}\n{g}", bundled());
        let e = error(&with(
            "[[redundancy_group]]\nname = \"A\"\nthrusters = [1, 5]\n",
        ));
        assert!(
            e.contains("redundancy_group[0].thrusters") && e.contains("thruster 5"),
            "{e}"
        );
        let e = error(&with(
            "[[redundancy_group]]\nname = \"all\"\nthrusters = [1, 2, 3, 4]\n",
        ));
        assert!(e.contains("every thruster"), "{e}");
        let ok = VesselConfig::parse(
            Path::new("v.toml"),
            &with("[[redundancy_group]]\nname = \"port\"\nthrusters = [1, 3]\n"),
        )
        .unwrap();
        assert_eq!(ok.redundancy_groups[0].thrusters, vec![0, 2]);
    }

    #[test]
    fn thruster_and_hull_data_are_checked() {
        let e = error(&bundled().replacen("tunnel_inlet = \"broken\"\n", "", 1));
        assert!(e.contains("thruster[0].dnv.tunnel_inlet"), "{e}");
        let e = error(&bundled().replacen("diameter_m = 2.8", "diameter_m = 280.0", 1));
        assert!(e.contains("thruster[1].dnv.diameter_m"), "{e}");
        let e = error(&bundled().replace("bow_angle_deg = 32.85", "bow_angle_deg = 95.0"));
        assert!(e.contains("hull.bow_angle_deg"), "{e}");
    }
}
