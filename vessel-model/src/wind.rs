//! Wind loads by Blendermann's (1994) coefficient model ("Parameter identification of wind
//! loads on ships", J. Wind Eng. Ind. Aerodyn. 51), with his published parameters for a loaded
//! tanker: CD_t 0.70, CD_l,AF(0) 0.90, CD_l,AF(π) 0.55, δ 0.40, κ 3.1.
//!
//!   CX = −CD_l,AF cos γ / D,  CY = CD_t sin γ / D,  CN = (s_L/L_oa − 0.18(γ − π/2)) CY,
//!   D = 1 − ½δ(1 − CD_l/CD_t) sin²2γ,  CD_l = CD_l,AF A_F / A_L,
//!   X = ½ρ_a V² A_F CX,  Y = ½ρ_a V² A_L CY,  N = ½ρ_a V² A_L L_oa CN,  K = κ (s_H/H_m) Y-arm
//!
//! γ is the angle of attack: 0 for wind from ahead, positive for wind from port... computed as
//! γ = −atan2(v_rw, u_rw) from the ship's velocity relative to the air (Fossen's convention).

use serde::Deserialize;

pub const AIR_DENSITY_KG_M3: f64 = 1.224;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindModel {
    pub frontal_area_m2: f64,
    pub lateral_area_m2: f64,
    pub length_overall_m: f64,
    /// Horizontal distance of the lateral area's centroid forward of the reference point (m).
    pub lateral_centroid_x_m: f64,
    /// Height of the lateral area's centroid above the waterline (m).
    pub lateral_centroid_height_m: f64,
    #[serde(default = "tanker_cdt")]
    pub cd_t: f64,
    #[serde(default = "tanker_cdl_bow")]
    pub cd_l_af_bow: f64,
    #[serde(default = "tanker_cdl_stern")]
    pub cd_l_af_stern: f64,
    #[serde(default = "tanker_delta")]
    pub delta: f64,
    #[serde(default = "tanker_kappa")]
    pub kappa: f64,
}

fn tanker_cdt() -> f64 {
    0.70
}
fn tanker_cdl_bow() -> f64 {
    0.90
}
fn tanker_cdl_stern() -> f64 {
    0.55
}
fn tanker_delta() -> f64 {
    0.40
}
fn tanker_kappa() -> f64 {
    3.1
}

impl WindModel {
    /// Load [X, Y, K, N] (N, N·m) in {b} for relative velocity (u_rw, v_rw) of the ship
    /// through the air in {b}.
    pub fn load(&self, u_rw: f64, v_rw: f64) -> [f64; 4] {
        let v2 = u_rw * u_rw + v_rw * v_rw;
        if v2 == 0.0 {
            return [0.0; 4];
        }
        let gamma = -v_rw.atan2(u_rw);
        let cdl_af = if gamma.abs() <= std::f64::consts::FRAC_PI_2 {
            self.cd_l_af_bow
        } else {
            self.cd_l_af_stern
        };
        let cdl = cdl_af * self.frontal_area_m2 / self.lateral_area_m2;
        let den = 1.0 - 0.5 * self.delta * (1.0 - cdl / self.cd_t) * (2.0 * gamma).sin().powi(2);
        let cx = -cdl_af * gamma.cos() / den;
        let cy = self.cd_t * gamma.sin() / den;
        let hm = self.lateral_area_m2 / self.length_overall_m;
        let ck = self.kappa * (self.lateral_centroid_height_m / hm) * cy;
        // Blendermann's moment arm about the midship section; γ − π/2 uses |γ| with the sign of
        // CY, so port and starboard winds mirror.
        let cn = (self.lateral_centroid_x_m / self.length_overall_m
            - 0.18 * (gamma.abs() - std::f64::consts::FRAC_PI_2))
            * cy;
        let q = 0.5 * AIR_DENSITY_KG_M3 * v2;
        [
            q * self.frontal_area_m2 * cx,
            q * self.lateral_area_m2 * cy,
            q * self.lateral_area_m2 * hm * ck,
            q * self.lateral_area_m2 * self.length_overall_m * cn,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tanker() -> WindModel {
        WindModel {
            frontal_area_m2: 320.0,
            lateral_area_m2: 830.0,
            length_overall_m: 137.0,
            lateral_centroid_x_m: -10.0,
            lateral_centroid_height_m: 5.0,
            cd_t: 0.7,
            cd_l_af_bow: 0.9,
            cd_l_af_stern: 0.55,
            delta: 0.4,
            kappa: 3.1,
        }
    }

    #[test]
    fn head_beam_and_mirror() {
        let w = tanker();
        // Head wind 10 m/s (ship moves into still air at 10 m/s): pushes aft, X = −½ρV²A_F·0.9.
        let head = w.load(10.0, 0.0);
        assert!((head[0] + 0.5 * 1.224 * 100.0 * 320.0 * 0.9).abs() < 1e-6 && head[1].abs() < 1e-6);
        // Wind from starboard: the ship moves to starboard through the air (v_rw > 0), pushed to port.
        let beam = w.load(0.0, 5.0);
        assert!(
            (beam[1] + 0.5 * 1.224 * 25.0 * 830.0 * 0.7).abs() < 1e-6,
            "{beam:?}"
        );
        // 5 m/s beam wind on this tanker is about 9 kN (docs/hydrodynamics.md).
        assert!((beam[1].abs() - 8.9e3).abs() < 0.3e3);
        let a = w.load(3.0, 4.0);
        let b = w.load(3.0, -4.0);
        assert!(
            (a[0] - b[0]).abs() < 1e-9 && (a[1] + b[1]).abs() < 1e-9 && (a[3] + b[3]).abs() < 1e-6
        );
    }
}
