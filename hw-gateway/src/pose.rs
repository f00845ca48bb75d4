//! From a QTM rigid body to a full-scale `VesselState`:
//! QTM global frame → basin NED by a configured axis map, origin and heading offset; mm → m;
//! rotation matrix → zyx Euler; model → full scale (positions × λ, vessel time × √λ);
//! velocities from pose differences over QTM timestamps, low-pass filtered.

use serde::Deserialize;
use shared_types::frames::{angle_difference, euler_zyx_from_rotation, wrap_to_pi};
use shared_types::froude::{FroudeScale, Quantity};
use shared_types::{validity, StateSource, VesselState};

use crate::qtm::packet::Body6d;

/// A signed axis name: "+x", "-y", …
pub fn axis(name: &str) -> Option<[f64; 3]> {
    let (sign, a) = match name.as_bytes() {
        [b'+', a] => (1.0, *a),
        [b'-', a] => (-1.0, *a),
        _ => return None,
    };
    let mut v = [0.0; 3];
    v[match a {
        b'x' => 0,
        b'y' => 1,
        b'z' => 2,
        _ => return None,
    }] = sign;
    Some(v)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasinFrame {
    /// QTM global axis pointing basin north, and east ("+x", "-y", …); down is north × east.
    pub north_axis: String,
    pub east_axis: String,
    /// QTM coordinates (mm) of the basin NED origin.
    #[serde(default, deserialize_with = "shared_types::config::exact::array")]
    pub origin_mm: [f64; 3],
    /// Rigid-body local axes pointing to the model's bow and starboard.
    pub body_forward_axis: String,
    pub body_starboard_axis: String,
    /// Added to the measured heading (deg): corrects a rigid body defined a little off the keel.
    #[serde(default)]
    pub heading_offset_deg: f64,
}

/// A validated frame map.
#[derive(Debug, Clone, Copy)]
pub struct FrameMap {
    /// Rows: NED axes in QTM global coordinates.
    global: [[f64; 3]; 3],
    /// Columns: vessel body axes in rigid-body local coordinates.
    body: [[f64; 3]; 3],
    origin_mm: [f64; 3],
    heading_offset_rad: f64,
}

/// A basin frame that does not make a frame map.
#[derive(Debug, thiserror::Error)]
pub enum FrameMapError {
    #[error("{key}: `{value}` is not one of +x -x +y -y +z -z")]
    NotAnAxis { key: &'static str, value: String },
    #[error("north_axis `{0}` and east_axis `{1}` must differ")]
    SameGlobalAxes(String, String),
    #[error("body axes `{0}` and `{1}` must differ")]
    SameBodyAxes(String, String),
    #[error("origin_mm and heading_offset_deg must be finite")]
    NotFinite,
}

impl FrameMap {
    pub fn new(f: &BasinFrame) -> Result<Self, FrameMapError> {
        let get = |key: &'static str, v: &str| {
            axis(v).ok_or_else(|| FrameMapError::NotAnAxis {
                key,
                value: v.to_string(),
            })
        };
        let n = get("north_axis", &f.north_axis)?;
        let e = get("east_axis", &f.east_axis)?;
        let fw = get("body_forward_axis", &f.body_forward_axis)?;
        let sb = get("body_starboard_axis", &f.body_starboard_axis)?;
        let d = cross(n, e);
        let dn = cross(fw, sb);
        if d.iter().all(|v| *v == 0.0) {
            return Err(FrameMapError::SameGlobalAxes(
                f.north_axis.clone(),
                f.east_axis.clone(),
            ));
        }
        if dn.iter().all(|v| *v == 0.0) {
            return Err(FrameMapError::SameBodyAxes(
                f.body_forward_axis.clone(),
                f.body_starboard_axis.clone(),
            ));
        }
        if !f.heading_offset_deg.is_finite() || f.origin_mm.iter().any(|v| !v.is_finite()) {
            return Err(FrameMapError::NotFinite);
        }
        let body = [
            [fw[0], sb[0], dn[0]],
            [fw[1], sb[1], dn[1]],
            [fw[2], sb[2], dn[2]],
        ];
        Ok(Self {
            global: [n, e, d],
            body,
            origin_mm: f.origin_mm,
            heading_offset_rad: f.heading_offset_deg.to_radians(),
        })
    }

    /// Position (m, model scale, NED) and Euler angles of a body; None if not seen.
    pub fn pose(&self, b: &Body6d) -> Option<([f64; 3], [f64; 3])> {
        if !b.is_seen() {
            return None;
        }
        let r = b.rotation?;
        let p = [0, 1, 2].map(|i| b.position_mm[i] as f64 - self.origin_mm[i]);
        let pos = [0, 1, 2].map(|i| (0..3).map(|k| self.global[i][k] * p[k]).sum::<f64>() * 1e-3);
        // Column-major on the wire: R[i][j] = r[3j + i].
        let q = |i: usize, j: usize| r[3 * j + i] as f64;
        let mut tr = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                tr[i][j] = (0..3).map(|k| self.global[i][k] * q(k, j)).sum();
            }
        }
        let mut ned = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                ned[i][j] = (0..3).map(|k| tr[i][k] * self.body[k][j]).sum();
            }
        }
        let (phi, theta, psi) = euler_zyx_from_rotation(&ned);
        let angles = [phi, theta, wrap_to_pi(psi + self.heading_offset_rad)];
        if pos.iter().chain(&angles).all(|v| v.is_finite()) {
            Some((pos, angles))
        } else {
            None
        }
    }
}

impl FrameMap {
    /// The inverse of [`FrameMap::pose`]: what QTM reports (global position in mm, column-major
    /// rotation of the rigid body) for a model-scale NED position (m) and Euler angles. An
    /// emulated body driven by a plant streams this.
    pub fn qtm_pose(&self, position_m: [f64; 3], angles: [f64; 3]) -> ([f32; 3], [f32; 9]) {
        // The axis maps are signed permutations, so each inverse is the transpose.
        let g = &self.global;
        let p = [0, 1, 2].map(|k| {
            (0..3).map(|i| g[i][k] * position_m[i]).sum::<f64>() * 1e3 + self.origin_mm[k]
        });
        let ned = shared_types::frames::rotation_zyx(
            angles[0],
            angles[1],
            angles[2] - self.heading_offset_rad,
        );
        // QTM's rotation Q = Gᵀ · R_ned · Bᵀ.
        let mut gr = [[0.0; 3]; 3];
        for k in 0..3 {
            for j in 0..3 {
                gr[k][j] = (0..3).map(|i| g[i][k] * ned[i][j]).sum();
            }
        }
        let mut q = [0.0f32; 9];
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| gr[i][k] * self.body[j][k]).sum();
                q[3 * j + i] = v as f32;
            }
        }
        (p.map(|v| v as f32), q)
    }
}

/// Turns successive model-scale poses into full-scale states.
pub struct PoseTracker {
    map: FrameMap,
    scale: FroudeScale,
    /// Low-pass time constant of the velocity estimate (full-scale s).
    filter_s: f64,
    last: Option<(f64, [f64; 6])>,
    velocity: [f64; 6],
}

impl PoseTracker {
    pub fn new(map: FrameMap, scale: FroudeScale, filter_s: f64) -> Self {
        Self {
            map,
            scale,
            filter_s,
            last: None,
            velocity: [0.0; 6],
        }
    }

    /// Vessel (full-scale) time of a QTM timestamp (QTM's clock × √λ).
    pub fn vessel_time_s(&self, timestamp_us: u64) -> f64 {
        self.scale
            .to_full_scale(Quantity::Time, timestamp_us as f64 * 1e-6)
    }

    /// The full-scale state for one frame's body, or None when the body is not seen.
    pub fn update(&mut self, timestamp_us: u64, body: &Body6d) -> Option<VesselState> {
        let t = self.vessel_time_s(timestamp_us);
        let (pos, ang) = self.map.pose(body)?;
        let l = self.scale.to_full_scale(Quantity::Length, 1.0);
        let eta = [pos[0] * l, pos[1] * l, pos[2] * l, ang[0], ang[1], ang[2]];
        let mut flags = validity::POSITION | validity::ATTITUDE;
        if let Some((t_prev, prev)) = self.last {
            let dt = t - t_prev;
            if dt > 0.0 {
                let mut d = [0.0; 6];
                for k in 0..6 {
                    d[k] = if k >= 3 {
                        angle_difference(eta[k], prev[k])
                    } else {
                        eta[k] - prev[k]
                    } / dt;
                }
                // Linear velocity into {b} (with the full attitude), angular rates ≈ Euler rates.
                let r = shared_types::frames::rotation_zyx(eta[3], eta[4], eta[5]);
                let body_v = [0, 1, 2].map(|i| (0..3).map(|k| r[k][i] * d[k]).sum::<f64>());
                let raw = [body_v[0], body_v[1], body_v[2], d[3], d[4], d[5]];
                let a = if self.filter_s > 0.0 {
                    1.0 - (-dt / self.filter_s).exp()
                } else {
                    1.0
                };
                for k in 0..6 {
                    self.velocity[k] += a * (raw[k] - self.velocity[k]);
                }
                flags |= validity::VELOCITY;
            }
        }
        self.last = Some((t, eta));
        let mut s = VesselState {
            eta,
            nu: self.velocity,
            validity: flags,
            source: StateSource::Basin as u32,
            ..Default::default()
        };
        s.header.vessel_time_s = t;
        Some(s)
    }

    /// Forgets the velocity history (after a gap, differences would be meaningless).
    pub fn reset_velocity(&mut self) {
        self.last = None;
        self.velocity = [0.0; 6];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn z_up_map() -> FrameMap {
        // A typical basin: QTM x along the basin (north), y to port (west), z up; the rigid body
        // defined with x to the bow and y to port.
        FrameMap::new(&BasinFrame {
            north_axis: "+x".into(),
            east_axis: "-y".into(),
            origin_mm: [1000.0, 2000.0, 0.0],
            body_forward_axis: "+x".into(),
            body_starboard_axis: "-y".into(),
            heading_offset_deg: 0.0,
        })
        .unwrap()
    }

    /// Column-major rotation of a yaw by `deg` about QTM's z (up), i.e. towards QTM +y.
    fn yaw_about_z_up(deg: f64) -> [f32; 9] {
        let (s, c) = deg.to_radians().sin_cos();
        // R = [[c, -s, 0], [s, c, 0], [0, 0, 1]], column-major.
        [
            c as f32, s as f32, 0.0, -s as f32, c as f32, 0.0, 0.0, 0.0, 1.0,
        ]
    }

    #[test]
    fn qtm_z_up_to_ned() {
        let m = z_up_map();
        // 3 m along QTM x and 1 m along QTM +y (port = west) from the origin, 0.1 m up.
        let b = Body6d {
            position_mm: [4000.0, 3000.0, 100.0],
            rotation: Some(yaw_about_z_up(30.0)),
            euler_deg: None,
            residual: None,
        };
        let (p, a) = m.pose(&b).unwrap();
        assert!(
            (p[0] - 3.0).abs() < 1e-9 && (p[1] + 1.0).abs() < 1e-9 && (p[2] + 0.1).abs() < 1e-9,
            "{p:?}"
        );
        // Turning towards port (QTM +y, z up) is a negative NED heading.
        assert!(
            (a[2] + 30f64.to_radians()).abs() < 1e-6 && a[0].abs() < 1e-6 && a[1].abs() < 1e-6,
            "{a:?}"
        );
        let unseen = Body6d {
            position_mm: [f32::NAN; 3],
            ..b
        };
        assert!(m.pose(&unseen).is_none());
    }

    #[test]
    fn full_scale_and_velocities() {
        let mut t = PoseTracker::new(z_up_map(), FroudeScale::new(50.0, 1.025).unwrap(), 0.0);
        let b0 = Body6d {
            position_mm: [1000.0, 2000.0, 0.0],
            rotation: Some(yaw_about_z_up(0.0)),
            euler_deg: None,
            residual: None,
        };
        let s0 = t.update(1_000_000, &b0).unwrap();
        assert!((s0.header.vessel_time_s - 50f64.sqrt()).abs() < 1e-12);
        // 10 ms later (model), 1 mm further north: 0.1 m/s model = 0.707 m/s full scale.
        let b1 = Body6d {
            position_mm: [1001.0, 2000.0, 0.0],
            ..b0
        };
        let s1 = t.update(1_010_000, &b1).unwrap();
        assert!((s1.header.vessel_time_s - 1.01 * 50f64.sqrt()).abs() < 1e-12);
        assert!(
            (s1.eta[0] - 0.05).abs() < 1e-9,
            "1 mm × 50 = 5 cm: {}",
            s1.eta[0]
        );
        assert!((s1.nu[0] - 0.1 * 50f64.sqrt()).abs() < 1e-6, "{}", s1.nu[0]);
        assert!(s1.is_usable(validity::ALL));
    }

    #[test]
    fn qtm_pose_is_the_inverse_of_pose() {
        // A map with every part non-trivial: permuted and flipped axes, an origin, an offset.
        let m = FrameMap::new(&BasinFrame {
            north_axis: "-y".into(),
            east_axis: "+x".into(),
            origin_mm: [1200.0, -300.0, 45.0],
            body_forward_axis: "+y".into(),
            body_starboard_axis: "+x".into(),
            heading_offset_deg: 2.5,
        })
        .unwrap();
        for (pos, ang) in [
            ([3.0, -1.5, 0.02], [0.01, -0.02, 0.7]),
            ([-0.4, 2.0, -0.01], [-0.03, 0.015, -2.9]),
            ([0.0, 0.0, 0.0], [0.0, 0.0, 3.1]),
        ] {
            let (p_mm, r) = m.qtm_pose(pos, ang);
            let b = Body6d {
                position_mm: p_mm,
                rotation: Some(r),
                euler_deg: None,
                residual: None,
            };
            let (p, a) = m.pose(&b).unwrap();
            for k in 0..3 {
                // f32 on the wire: ~0.1 µm at metres, ~1e-7 rad.
                assert!((p[k] - pos[k]).abs() < 1e-6, "{p:?} vs {pos:?}");
                assert!(
                    angle_difference(a[k], ang[k]).abs() < 1e-6,
                    "{a:?} vs {ang:?}"
                );
            }
        }
        // And against the hand-made z-up case above: 30° towards port is QTM yaw +30°.
        let (p_mm, r) = z_up_map().qtm_pose([3.0, -1.0, -0.1], [0.0, 0.0, -30f64.to_radians()]);
        assert_eq!(p_mm, [4000.0, 3000.0, 100.0]);
        for (x, y) in r.iter().zip(yaw_about_z_up(30.0)) {
            assert!((x - y).abs() < 1e-6, "{r:?}");
        }
    }

    #[test]
    fn bad_axes_are_refused() {
        let mut f = BasinFrame {
            north_axis: "+x".into(),
            east_axis: "+x".into(),
            origin_mm: [0.0; 3],
            body_forward_axis: "+x".into(),
            body_starboard_axis: "-y".into(),
            heading_offset_deg: 0.0,
        };
        assert!(FrameMap::new(&f)
            .unwrap_err()
            .to_string()
            .contains("must differ"));
        f.east_axis = "sideways".into();
        assert!(FrameMap::new(&f)
            .unwrap_err()
            .to_string()
            .contains("east_axis"));
    }
}
