//! What each thruster can give in a capability analysis: DNV-ST-0111's nominal thrust
//! [3.1.9.2], its losses (β_misc and ventilation, 2016 edition [3.1.9.3–4]) and the forbidden
//! sectors of thruster-thruster interaction [3.1.11].

use std::f64::consts::PI;

use shared_types::config::{
    DnvThruster, Pitch, PropellerType, Thruster, ThrusterKind, TunnelInlet, VesselConfig,
};
use shared_types::frames::wrap_to_pi;

use crate::beaufort::SeaState;
use crate::error::CapabilityError;

/// β_misc: in-line and cross-flow losses, fouling, anodes, ice [3.1.9.3].
pub const BETA_MISC: f64 = 0.9;

/// Where a thruster's thrust ratings come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rating {
    /// Level 1: η1 η2 (D P_B η_M)^(2/3) from the `[thruster.dnv]` data.
    Nominal,
    /// Level 2: the vessel file's `max_thrust_n` and `max_astern_thrust_n`.
    VesselFile,
}

/// One thruster's thrust before losses (N) ahead and astern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustRating {
    pub ahead_n: f64,
    pub astern_n: f64,
}

fn dnv_of<'a>(vessel: &VesselConfig, t: &'a Thruster) -> Result<&'a DnvThruster, CapabilityError> {
    t.dnv
        .as_ref()
        .ok_or_else(|| CapabilityError::NoThrusterData {
            file: vessel.source.clone(),
            thruster: t.name.clone(),
        })
}

/// T_nom = η1 η2 (D P)^(2/3) with P = P_B η_M, in N (D in m, P in kW).
pub fn nominal_thrust_n(kind: ThrusterKind, d: &DnvThruster, astern: bool) -> f64 {
    let eta1 = match (kind, d.propeller) {
        (ThrusterKind::Tunnel, _) => 900.0,
        (_, PropellerType::Open) => 800.0,
        (_, PropellerType::Ducted) => 1200.0,
        (_, PropellerType::ContraRotating) => 950.0,
    };
    let eta_m = match kind {
        ThrusterKind::Tunnel | ThrusterKind::Azimuth => 0.93,
        ThrusterKind::Propeller => 0.97,
    };
    let eta2 = match (kind, astern) {
        (ThrusterKind::Tunnel, _) => match d.tunnel_inlet {
            Some(TunnelInlet::Broken) | None => 1.0,
            Some(TunnelInlet::Rounded) => 1.07,
            Some(TunnelInlet::Other) => 0.93,
        },
        (_, false) => 1.0,
        (_, true) => match (d.pitch, d.propeller) {
            (Pitch::Fixed, PropellerType::Ducted) => 0.7,
            (Pitch::Fixed, _) => 0.9,
            (Pitch::Controllable, PropellerType::Ducted) => 0.5,
            (Pitch::Controllable, _) => 0.65,
        },
    };
    eta1 * eta2 * (d.diameter_m * d.brake_power_kw * eta_m).powf(2.0 / 3.0)
}

/// Each thruster's rating before losses. An azimuth gives no astern thrust when the vessel
/// file gives it none (it turns instead).
pub fn ratings(
    vessel: &VesselConfig,
    rating: Rating,
) -> Result<Vec<ThrustRating>, CapabilityError> {
    vessel
        .thrusters
        .iter()
        .map(|t| {
            let d = dnv_of(vessel, t)?;
            Ok(match rating {
                Rating::VesselFile => ThrustRating {
                    ahead_n: t.max_thrust_n,
                    astern_n: t.max_astern_thrust_n,
                },
                Rating::Nominal => ThrustRating {
                    ahead_n: nominal_thrust_n(t.kind, d, false),
                    astern_n: if t.max_astern_thrust_n > 0.0 {
                        nominal_thrust_n(t.kind, d, true)
                    } else {
                        0.0
                    },
                },
            })
        })
        .collect()
}

/// The standard normal CDF Φ (Abramowitz & Stegun 7.1.26 for erf; |error| < 1.5·10⁻⁷).
pub fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-z * z).exp();
    if x >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

/// β_vent (2016): Φ((ξ − 0.75 D) / σ), σ = 0.25 Hs A min(T′, 1), A = B·C, with
/// C = 1 forward of midships, 1 + 0.4 x / Lpp aft; B = 1 + |β|/π to the beam, 2 − |β|/π past
/// it; T′ = 0.64 √Lpp / Tz. x is taken from the reference point, β from the bow.
pub fn ventilation_factor(
    x_m: f64,
    lpp_m: f64,
    d: &DnvThruster,
    sea: &SeaState,
    beta_rad: f64,
) -> f64 {
    if sea.hs_m <= 0.0 {
        return 1.0;
    }
    let c = if x_m >= 0.0 {
        1.0
    } else {
        1.0 + 0.4 * x_m / lpp_m
    };
    let b = wrap_to_pi(beta_rad).abs();
    let bf = if b <= 0.5 * PI {
        1.0 + b / PI
    } else {
        2.0 - b / PI
    };
    let t = 0.64 * lpp_m.sqrt() / sea.tz_s();
    let sigma = 0.25 * sea.hs_m * bf * c * t.min(1.0);
    normal_cdf((d.shaft_submergence_m - 0.75 * d.diameter_m) / sigma)
}

/// β_T = β_misc β_vent of every thruster in `sea` from `beta_rad`.
pub fn loss_factors(
    vessel: &VesselConfig,
    sea: &SeaState,
    beta_rad: f64,
) -> Result<Vec<f64>, CapabilityError> {
    vessel
        .thrusters
        .iter()
        .map(|t| {
            let d = dnv_of(vessel, t)?;
            Ok(BETA_MISC
                * ventilation_factor(t.x_m, vessel.main_dimensions.lpp_m, d, sea, beta_rad))
        })
        .collect()
}

/// Forbidden azimuth sectors [from, to] (rad, increasing) of thruster-thruster interaction for
/// every azimuth thruster, beside those of the vessel file: an azimuth whose jet would flush
/// another working non-tunnel thruster closer than 15 D gets a sector of half-angle
/// atan(0.1 + D/s) about that direction. Flushing a dead thruster (in `lost`) closer than
/// 8 D (open) or 4 D (ducted) reduces its thrust within atan(0.6 D/s) (open) or
/// atan(0.35 D/s) (ducted); Holdfast forbids that narrower sector (the allocator has no
/// angle-dependent limit), which is conservative. Several sectors of one thruster become the
/// smallest arc covering them all (the allocator takes one per thruster).
pub fn interaction_sectors(
    vessel: &VesselConfig,
    lost: &[bool],
) -> Result<Vec<Vec<[f64; 2]>>, CapabilityError> {
    let mut out = Vec::with_capacity(vessel.thrusters.len());
    for (i, t) in vessel.thrusters.iter().enumerate() {
        let mut sectors = t.forbidden_sectors_rad.clone();
        if t.is_rotatable() && !lost[i] {
            let d = dnv_of(vessel, t)?;
            let ducted = d.propeller == PropellerType::Ducted;
            for (j, o) in vessel.thrusters.iter().enumerate() {
                if j == i || o.kind == ThrusterKind::Tunnel {
                    continue;
                }
                let s = (o.x_m - t.x_m).hypot(o.y_m - t.y_m);
                let dm = d.diameter_m;
                let half = if !lost[j] {
                    (s < 15.0 * dm).then(|| (0.1 + dm / s).atan())
                } else if ducted {
                    (s < 4.0 * dm).then(|| (0.35 * dm / s).atan())
                } else {
                    (s < 8.0 * dm).then(|| (0.6 * dm / s).atan())
                };
                if let Some(half) = half {
                    // The jet leaves against the thrust: it reaches j when the thrust points away.
                    let centre = wrap_to_pi((o.y_m - t.y_m).atan2(o.x_m - t.x_m) + PI);
                    sectors.push([centre - half, centre + half]);
                }
            }
        }
        out.push(covering_arc(&sectors).into_iter().collect());
    }
    Ok(out)
}

/// The smallest arc [from, to] covering every sector (None for none): the circle less the
/// largest gap between them.
fn covering_arc(sectors: &[[f64; 2]]) -> Option<[f64; 2]> {
    if sectors.len() <= 1 {
        return sectors.first().copied();
    }
    let two_pi = 2.0 * PI;
    let mut arcs: Vec<(f64, f64)> = sectors
        .iter()
        .map(|s| {
            let from = s[0].rem_euclid(two_pi);
            (from, from + (s[1] - s[0]).clamp(0.0, two_pi))
        })
        .collect();
    arcs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Merge in order; the largest gap between merged arcs (cyclically) is what stays allowed.
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (a, b) in arcs {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    let first = merged[0];
    if let Some(last) = merged.last_mut() {
        if last.1 >= first.0 + two_pi {
            return Some([0.0, two_pi]);
        }
    }
    let n = merged.len();
    let (mut best_gap, mut best_end) = (f64::MIN, 0);
    for k in 0..n {
        let next_start = if k + 1 < n {
            merged[k + 1].0
        } else {
            merged[0].0 + two_pi
        };
        let gap = next_start - merged[k].1;
        if gap > best_gap {
            (best_gap, best_end) = (gap, k);
        }
    }
    // Forbidden: from the arc after the gap to the end of the arc before it.
    let start = merged[(best_end + 1) % n].0;
    let mut end = merged[best_end].1;
    while end < start {
        end += two_pi;
    }
    Some([start, end])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dnv(propeller: PropellerType, pitch: Pitch, d: f64, p: f64) -> DnvThruster {
        DnvThruster {
            propeller,
            pitch,
            diameter_m: d,
            brake_power_kw: p,
            shaft_submergence_m: 5.0,
            tunnel_inlet: None,
        }
    }

    #[test]
    fn nominal_thrust_by_hand() {
        // 800 × (4 m × 2000 kW × 0.97)^(2/3) = 800 × 7760^(2/3).
        let d = dnv(PropellerType::Open, Pitch::Fixed, 4.0, 2000.0);
        let ahead = nominal_thrust_n(ThrusterKind::Propeller, &d, false);
        assert!((ahead - 800.0 * 7760f64.powf(2.0 / 3.0)).abs() < 1e-6);
        assert!((nominal_thrust_n(ThrusterKind::Propeller, &d, true) - 0.9 * ahead).abs() < 1e-6);
        let ducted = dnv(PropellerType::Ducted, Pitch::Controllable, 4.0, 2000.0);
        let a = nominal_thrust_n(ThrusterKind::Azimuth, &ducted, false);
        assert!((a - 1200.0 * (4.0f64 * 2000.0 * 0.93).powf(2.0 / 3.0)).abs() < 1e-6);
        assert!((nominal_thrust_n(ThrusterKind::Azimuth, &ducted, true) - 0.5 * a).abs() < 1e-6);
        let mut tunnel = dnv(PropellerType::Open, Pitch::Controllable, 2.0, 1000.0);
        tunnel.tunnel_inlet = Some(TunnelInlet::Rounded);
        let t = nominal_thrust_n(ThrusterKind::Tunnel, &tunnel, false);
        assert!((t - 900.0 * 1.07 * 1860f64.powf(2.0 / 3.0)).abs() < 1e-6);
        assert_eq!(t, nominal_thrust_n(ThrusterKind::Tunnel, &tunnel, true));
    }

    #[test]
    fn normal_cdf_values() {
        // Tabulated Φ: 0.5, 0.841345, 0.977250, 0.158655.
        for (x, p) in [
            (0.0, 0.5),
            (1.0, 0.841_345),
            (2.0, 0.977_250),
            (-1.0, 0.158_655),
        ] {
            assert!((normal_cdf(x) - p).abs() < 1e-6, "Φ({x})");
        }
    }

    #[test]
    fn ventilation_by_hand() {
        let d = dnv(PropellerType::Open, Pitch::Fixed, 4.0, 2000.0);
        let sea = SeaState::of_number(8);
        // Aft (x = −50 of Lpp 100: C = 0.8), beam seas (B = 1.5), Tz = 10/1.4049 s,
        // T′ = 0.64 √100 / Tz = 0.8991: σ = 0.25 × 5.7 × 1.2 × 0.8991 = 1.5375; Φ((5 − 3)/σ).
        let v = ventilation_factor(-50.0, 100.0, &d, &sea, PI / 2.0);
        let sigma: f64 = 0.25 * 5.7 * 1.2 * (6.4 * 1.4049 / 10.0);
        assert!((sigma - 1.5375).abs() < 1e-4);
        assert!((v - normal_cdf(2.0 / sigma)).abs() < 1e-12, "{v}");
        assert_eq!(
            ventilation_factor(0.0, 100.0, &d, &SeaState::of_number(0), 0.0),
            1.0
        );
    }

    #[test]
    fn covering_arcs() {
        let deg = |d: f64| d.to_radians();
        let one = covering_arc(&[[deg(-10.0), deg(10.0)]]).unwrap();
        assert_eq!(one, [deg(-10.0), deg(10.0)]);
        // Two sectors around 0°: the arc from 350° to 30° (the big gap stays allowed).
        let two = covering_arc(&[[deg(-10.0), deg(5.0)], [deg(20.0), deg(30.0)]]).unwrap();
        assert!(
            (two[0] - deg(350.0)).abs() < 1e-12 && (two[1] - deg(390.0)).abs() < 1e-12,
            "{two:?}"
        );
        assert!(covering_arc(&[]).is_none());
    }
}
