//! Angles and frames: NED {n}, body {b} with x forward, y starboard, z down;
//! Euler zyx (Fossen): R = Rz(ψ)·Ry(θ)·Rx(φ) maps {b} vectors into {n}.

use std::f64::consts::PI;

/// Wraps an angle into (−π, π]. Non-finite input comes back unchanged (NaN stays NaN).
pub fn wrap_to_pi(angle_rad: f64) -> f64 {
    if !angle_rad.is_finite() {
        return angle_rad;
    }
    let mut a = angle_rad % (2.0 * PI);
    if a <= -PI {
        a += 2.0 * PI;
    } else if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// Shortest signed angle from `from_rad` to `to_rad`, in (−π, π].
pub fn angle_difference(to_rad: f64, from_rad: f64) -> f64 {
    wrap_to_pi(to_rad - from_rad)
}

/// Rotates a horizontal vector given in {n} into {b} for heading ψ.
pub fn ned_to_body_planar(psi_rad: f64, north: f64, east: f64) -> (f64, f64) {
    let (s, c) = psi_rad.sin_cos();
    (c * north + s * east, -s * north + c * east)
}

/// Rotates a horizontal vector given in {b} into {n} for heading ψ.
pub fn body_to_ned_planar(psi_rad: f64, x: f64, y: f64) -> (f64, f64) {
    let (s, c) = psi_rad.sin_cos();
    (c * x - s * y, s * x + c * y)
}

/// Row-major rotation matrix {b} → {n} for Euler zyx angles (φ, θ, ψ).
pub fn rotation_zyx(phi: f64, theta: f64, psi: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    [
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ]
}

/// Euler zyx angles (φ, θ, ψ) of a row-major rotation matrix {b} → {n}. θ is clamped into
/// [−π/2, π/2] so a slightly non-orthogonal measured matrix cannot produce NaN.
pub fn euler_zyx_from_rotation(r: &[[f64; 3]; 3]) -> (f64, f64, f64) {
    let theta = (-r[2][0]).clamp(-1.0, 1.0).asin();
    let phi = r[2][1].atan2(r[2][2]);
    let psi = r[1][0].atan2(r[0][0]);
    (phi, theta, wrap_to_pi(psi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_range_is_half_open() {
        assert_eq!(wrap_to_pi(PI), PI);
        assert!((wrap_to_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_to_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_to_pi(2.0 * PI + 0.1) - 0.1).abs() < 1e-12);
        assert!((wrap_to_pi(-2.0 * PI - 0.1) + 0.1).abs() < 1e-12);
        assert!(wrap_to_pi(f64::NAN).is_nan());
        for i in -1000..1000 {
            let a = wrap_to_pi(i as f64 * 0.37);
            assert!(a > -PI && a <= PI, "{a}");
        }
    }

    #[test]
    fn shortest_angle_crosses_the_seam() {
        let d = angle_difference((-179.0f64).to_radians(), 179.0f64.to_radians());
        assert!((d - 2.0f64.to_radians()).abs() < 1e-12);
        let d = angle_difference(179.0f64.to_radians(), (-179.0f64).to_radians());
        assert!((d + 2.0f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn planar_rotation_heading_east() {
        // Heading east (ψ = 90°): a northward force is a port (−y) force in {b}.
        let (x, y) = ned_to_body_planar(PI / 2.0, 1.0, 0.0);
        assert!(x.abs() < 1e-12 && (y + 1.0).abs() < 1e-12);
        // Surge ahead while heading east moves the vessel east.
        let (n, e) = body_to_ned_planar(PI / 2.0, 1.0, 0.0);
        assert!(n.abs() < 1e-12 && (e - 1.0).abs() < 1e-12);
        let (bx, by) = ned_to_body_planar(0.7, 3.0, -2.0);
        let (n, e) = body_to_ned_planar(0.7, bx, by);
        assert!((n - 3.0).abs() < 1e-12 && (e + 2.0).abs() < 1e-12);
    }

    #[test]
    fn rotation_round_trip_and_orthogonality() {
        for &(phi, theta, psi) in &[(0.1, -0.2, 2.5), (-0.3, 0.05, -3.0), (0.0, 0.0, 0.0)] {
            let r = rotation_zyx(phi, theta, psi);
            for i in 0..3 {
                for j in 0..3 {
                    let dot: f64 = (0..3).map(|k| r[k][i] * r[k][j]).sum();
                    assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
                }
            }
            let (a, b, c) = euler_zyx_from_rotation(&r);
            assert!((a - phi).abs() < 1e-12 && (b - theta).abs() < 1e-12);
            assert!(angle_difference(c, psi).abs() < 1e-12);
        }
        // Pure yaw matches the planar rotation.
        let r = rotation_zyx(0.0, 0.0, 0.4);
        let (n, e) = body_to_ned_planar(0.4, 1.0, 2.0);
        assert!((r[0][0] + 2.0 * r[0][1] - n).abs() < 1e-12);
        assert!((r[1][0] + 2.0 * r[1][1] - e).abs() < 1e-12);
    }
}
