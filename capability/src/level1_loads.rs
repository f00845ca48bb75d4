//! DNV-ST-0111 Level 1 environmental loads [3.1.5–3.1.7], prescriptive: fixed coefficients on
//! projected areas and main dimensions. In the standard's frame: x forward, y to port, z up;
//! β is where the environment comes from, clockwise from the bow (90° = from starboard).
//! [`DnvLoads::to_body`] turns a load into Holdfast's body frame (x forward, y starboard,
//! z down).

use std::f64::consts::PI;

use serde::Serialize;
use shared_types::config::VesselConfig;
use vessel_model::WindModel;

use crate::beaufort::SeaState;
use crate::error::CapabilityError;

/// The standard's densities (kg/m³) and the g it implies (m/s²).
pub const AIR_DENSITY_KG_M3: f64 = 1.226;
pub const WATER_DENSITY_KG_M3: f64 = 1026.0;
pub const G_M_S2: f64 = 9.81;

/// The hull inputs of the Level 1 formulas. Lengths in m, areas in m², x forward of the
/// vessel's reference point (the moments are about it, like the thrusters').
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Level1Hull {
    pub lpp_m: f64,
    pub beam_m: f64,
    pub draught_m: f64,
    pub submerged_length_m: f64,
    pub submerged_length_centre_x_m: f64,
    pub frontal_wind_area_m2: f64,
    pub lateral_wind_area_m2: f64,
    pub lateral_wind_centroid_x_m: f64,
    pub lateral_underwater_area_m2: f64,
    pub lateral_underwater_centroid_x_m: f64,
    pub aft_waterplane_area_m2: f64,
    pub bow_angle_rad: f64,
}

impl Level1Hull {
    /// From the vessel file's main dimensions and `[hull]`, and the plant file's wind areas.
    pub fn from_vessel(vessel: &VesselConfig, wind: &WindModel) -> Result<Self, CapabilityError> {
        let h = vessel
            .hull
            .as_ref()
            .ok_or_else(|| CapabilityError::NoHull {
                file: vessel.source.clone(),
            })?;
        let d = &vessel.main_dimensions;
        Ok(Self {
            lpp_m: d.lpp_m,
            beam_m: d.beam_m,
            draught_m: d.draught_m,
            submerged_length_m: h.submerged_length_m,
            submerged_length_centre_x_m: h.submerged_length_centre_x_m,
            frontal_wind_area_m2: wind.frontal_area_m2,
            lateral_wind_area_m2: wind.lateral_area_m2,
            lateral_wind_centroid_x_m: wind.lateral_centroid_x_m,
            lateral_underwater_area_m2: h.lateral_underwater_area_m2,
            lateral_underwater_centroid_x_m: h.lateral_underwater_centroid_x_m,
            aft_waterplane_area_m2: h.aft_waterplane_area_m2,
            bow_angle_rad: h.bow_angle_deg.to_radians(),
        })
    }

    /// C_WLaft = A_WLaft / (Lpp/2 · B), held to the formula's range [0.85, 1.15].
    pub fn aft_waterplane_coefficient(&self) -> f64 {
        (self.aft_waterplane_area_m2 / (0.5 * self.lpp_m * self.beam_m)).clamp(0.85, 1.15)
    }
}

/// Unfactored loads [Fx (N), Fy (N), Mz (N·m)] in the standard's frame, per source.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DnvLoads {
    pub wind: [f64; 3],
    pub current: [f64; 3],
    pub waves: [f64; 3],
}

impl DnvLoads {
    pub fn total(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.wind[k] + self.current[k] + self.waves[k])
    }

    /// A load in the standard's frame (y port, z up) as [X, Y, N] in Holdfast's body frame
    /// (y starboard, z down).
    pub fn to_body(v: [f64; 3]) -> [f64; 3] {
        [v[0], -v[1], -v[2]]
    }
}

/// f(T′) of the wave-drift formulas: 1 below T′ = 1, else T′⁻³ exp(1 − T′⁻³).
fn period_factor(t: f64) -> f64 {
    if t < 1.0 {
        1.0
    } else {
        let i = t.powi(-3);
        i * (1.0 - i).exp()
    }
}

/// The Level 1 loads of `sea` from `beta_rad` (from, clockwise from the bow, any angle).
pub fn prescriptive_loads(h: &Level1Hull, sea: &SeaState, beta_rad: f64) -> DnvLoads {
    let beta = beta_rad.rem_euclid(2.0 * PI);
    // The lever-arm and h terms use the angle off the bow either side; sin β keeps the side.
    let dir = if beta <= PI { beta } else { 2.0 * PI - beta };
    let (sb, cb) = beta.sin_cos();
    let mut out = DnvLoads::default();

    let q = 0.5 * AIR_DENSITY_KG_M3 * sea.wind_m_s * sea.wind_m_s;
    let fy = q * h.lateral_wind_area_m2 * 0.9 * sb;
    out.wind = [
        q * h.frontal_wind_area_m2 * (-0.7 * cb),
        fy,
        fy * (h.lateral_wind_centroid_x_m + 0.3 * (1.0 - 2.0 * dir / PI) * h.lpp_m),
    ];

    let q = 0.5 * WATER_DENSITY_KG_M3 * sea.current_m_s * sea.current_m_s;
    let fy = q * h.lateral_underwater_area_m2 * 0.6 * sb;
    let arm = (0.4 * (1.0 - 2.0 * dir / PI)).clamp(-0.2, 0.25);
    out.current = [
        q * h.beam_m * h.draught_m * (-0.07 * cb),
        fy,
        fy * (h.lateral_underwater_centroid_x_m + arm * h.lpp_m),
    ];

    if sea.hs_m > 0.0 {
        let q = 0.5 * WATER_DENSITY_KG_M3 * G_M_S2 * sea.hs_m * sea.hs_m;
        let tz = sea.tz_s();
        let h1a = 0.8 * h.bow_angle_rad.powf(0.45);
        let h1b = 0.7 * h.aft_waterplane_coefficient().powi(2);
        let h1 = h1a + dir / PI * (h1b - h1a);
        let h2 = 0.05 + 0.95 * (1.45 * (dir - 1.75)).atan();
        let t_surge = tz / (0.9 * h.lpp_m.powf(0.33));
        let t_sway = tz / (0.75 * h.beam_m.sqrt());
        let fy = q * h.submerged_length_m * 0.09 * sb * period_factor(t_sway);
        out.waves = [
            q * h.beam_m * 0.09 * h1 * h2 * period_factor(t_surge),
            fy,
            fy * (h.submerged_length_centre_x_m + (0.05 - 0.14 * dir / PI) * h.submerged_length_m),
        ];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The check vector's fictional hull (docs/dnv-st-0111.md).
    fn check_hull() -> Level1Hull {
        Level1Hull {
            lpp_m: 80.0,
            beam_m: 18.0,
            draught_m: 6.0,
            submerged_length_m: 86.0,
            submerged_length_centre_x_m: -1.0,
            frontal_wind_area_m2: 280.0,
            lateral_wind_area_m2: 700.0,
            lateral_wind_centroid_x_m: 12.0,
            lateral_underwater_area_m2: 490.0,
            lateral_underwater_centroid_x_m: -1.5,
            aft_waterplane_area_m2: 648.0,
            bow_angle_rad: 0.45f64.atan(),
        }
    }

    fn factored_kn(beta_deg: f64) -> [f64; 3] {
        let l = prescriptive_loads(
            &check_hull(),
            &SeaState::of_number(6),
            beta_deg.to_radians(),
        );
        l.total().map(|v| 1.25 * v / 1e3)
    }

    /// The published check vector: Beaufort 6, factored by 1.25, to the printed digits.
    #[test]
    fn check_vector_to_the_printed_digits() {
        let beam = factored_kn(90.0);
        assert_eq!(format!("{:.1}", beam[0]), "-5.5");
        assert_eq!(format!("{:.1}", beam[1]), "358.0");
        assert_eq!(format!("{:.1}", beam[2]), "509.0");
        let head = factored_kn(0.0);
        assert_eq!(format!("{:.1}", head[0]), "-62.1");
        assert!(head[1].abs() < 1e-9 && head[2].abs() < 1e-9, "{head:?}");
    }

    #[test]
    fn mirror_sides_and_body_frame() {
        let h = check_hull();
        let sea = SeaState::of_number(5);
        let a = prescriptive_loads(&h, &sea, 60f64.to_radians()).total();
        let b = prescriptive_loads(&h, &sea, 300f64.to_radians()).total();
        assert!(
            (a[0] - b[0]).abs() < 1e-6 && (a[1] + b[1]).abs() < 1e-6 && (a[2] + b[2]).abs() < 1e-3
        );
        // From starboard, pushed to port: negative Y in the body frame.
        let beam = DnvLoads::to_body(prescriptive_loads(&h, &sea, PI / 2.0).total());
        assert!(beam[1] < 0.0);
    }
}
