//! Motion controller: discrete PID on the body-frame error (seed paper).
//!
//!   e(k) = Rᵀ(ψ)(η(k) − η_d(k))  (heading error on the shortest angle)
//!   τ(k) = −[K_P e(k) + Σ K_I(i) h e(i) + K_D ė(k)]
//!
//! ė is the estimator's body velocity minus the reference's (`rate_error`), or without an
//! estimator the finite difference (e(k) − e(k−1)) / h. The gains are continuous-time (N/m,
//! N/(m·s), N·s/m; N·m/rad, …) and turned into discrete terms with the controller step h here,
//! so a change of h does not change the control law. The sign makes τ push against the error.
//! The integrator accumulates the integral *term* K_I h e, so a live change of K_I changes only
//! what is added from then on: the command does not jump (bumpless). Anti-windup: the term is
//! clamped and is frozen in a DOF while the allocator reports that DOF saturated. The
//! integrator is reset on a mode change and after a long loss of the position reference.

use shared_types::frames::{angle_difference, ned_to_body_planar};

/// Gains of one DOF, continuous-time, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Largest magnitude of the integral term (N or N·m).
    pub integral_limit: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pid {
    /// Σ K_I(i)·e(i)·h per DOF: the integral term itself (N, N·m).
    integral: [f64; 3],
    previous_error: Option<[f64; 3]>,
}

/// The body-frame error [surge (m), sway (m), yaw (rad)] of `eta` = [x, y, ψ] from `eta_d`.
pub fn body_error(eta: [f64; 3], eta_d: [f64; 3]) -> [f64; 3] {
    let (ex, ey) = ned_to_body_planar(eta[2], eta[0] - eta_d[0], eta[1] - eta_d[1]);
    [ex, ey, angle_difference(eta[2], eta_d[2])]
}

impl Pid {
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// One step: returns τ = [X (N), Y (N), N (N·m)] in {b}. `rate_error` is ė when an
    /// estimator gives it (else the finite difference is used). `saturated[k]` freezes the
    /// integrator of DOF k (the allocator could not deliver last cycle's demand there).
    pub fn step(
        &mut self,
        h_s: f64,
        error: [f64; 3],
        rate_error: Option<[f64; 3]>,
        gains: &[PidGains; 3],
        saturated: [bool; 3],
    ) -> [f64; 3] {
        let previous = self.previous_error.unwrap_or(error);
        let mut tau = [0.0; 3];
        for k in 0..3 {
            let g = &gains[k];
            // Integrate unless saturated, and only where it would not push further into the
            // saturation.
            let candidate = self.integral[k] + g.ki * error[k] * h_s;
            if !saturated[k] || candidate.abs() < self.integral[k].abs() {
                self.integral[k] = candidate;
            }
            self.integral[k] = self.integral[k].clamp(-g.integral_limit, g.integral_limit);
            let derivative = match rate_error {
                Some(r) => r[k],
                None => (error[k] - previous[k]) / h_s,
            };
            tau[k] = -(g.kp * error[k] + self.integral[k] + g.kd * derivative);
        }
        self.previous_error = Some(error);
        tau
    }

    /// Forgets the previous error (the finite difference restarts) but keeps the integral: a
    /// short loss of the position reference must not throw away the learned offset.
    pub fn restart_derivative(&mut self) {
        self.previous_error = None;
    }

    /// The integral term per DOF (N, N·m).
    pub fn integral(&self) -> [f64; 3] {
        self.integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seed paper's gains, converted from kN, m, rad to SI (×1000).
    fn paper_gains() -> [PidGains; 3] {
        [
            PidGains {
                kp: 400e3,
                ki: 50.0,
                kd: 2000e3,
                integral_limit: 1e5,
            },
            PidGains {
                kp: 400e3,
                ki: 50.0,
                kd: 2000e3,
                integral_limit: 1e5,
            },
            PidGains {
                kp: 400e6,
                ki: 2e3,
                kd: 200e6,
                integral_limit: 1e7,
            },
        ]
    }

    #[test]
    fn pushes_against_a_positive_error_in_every_dof_at_any_heading() {
        for deg in (0..360).step_by(15) {
            let psi = (deg as f64).to_radians();
            for dof in 0..3 {
                // Displace the vessel by +1 in DOF `dof` of its own body frame.
                let mut body = [0.0; 3];
                body[dof] = 1.0;
                let (dn, de) = shared_types::frames::body_to_ned_planar(psi, body[0], body[1]);
                let eta_d = [100.0, -50.0, psi];
                let eta = [eta_d[0] + dn, eta_d[1] + de, psi + body[2] * 0.1];
                let e = body_error(eta, eta_d);
                assert!(
                    e[dof] > 0.0
                        && e.iter()
                            .enumerate()
                            .all(|(k, v)| k == dof || v.abs() < 1e-9),
                    "{e:?}"
                );
                let mut pid = Pid::default();
                let tau = pid.step(0.1, e, None, &paper_gains(), [false; 3]);
                assert!(tau[dof] < 0.0, "heading {deg}°, DOF {dof}: τ = {tau:?}");
                for k in 0..3 {
                    if k != dof {
                        assert!(tau[k].abs() < 1e-6 * tau[dof].abs());
                    }
                }
            }
        }
    }

    #[test]
    fn discrete_terms_follow_the_step() {
        let g = [PidGains {
            kp: 0.0,
            ki: 2.0,
            kd: 0.0,
            integral_limit: 1e9,
        }; 3];
        for h in [0.05f64, 0.1, 0.2] {
            let mut pid = Pid::default();
            let mut tau = [0.0; 3];
            for _ in 0..(10.0 / h).round() as usize {
                tau = pid.step(h, [1.0, 1.0, 1.0], None, &g, [false; 3]);
            }
            // Ki ∫ e dt over 10 s = 20, whatever h.
            assert!((tau[0] + 20.0).abs() < 1e-9, "h {h}: {tau:?}");
        }
        // A ramp error of slope 1 gives a derivative term of Kd, whatever h.
        let g = [PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 3.0,
            integral_limit: 1.0,
        }; 3];
        let mut pid = Pid::default();
        pid.step(0.05, [0.0; 3], None, &g, [false; 3]);
        let tau = pid.step(0.05, [0.05; 3], None, &g, [false; 3]);
        assert!((tau[0] + 3.0).abs() < 1e-9);
    }

    #[test]
    fn anti_windup_clamps_and_freezes() {
        let g = [PidGains {
            kp: 0.0,
            ki: 10.0,
            kd: 0.0,
            integral_limit: 50.0,
        }; 3];
        let mut pid = Pid::default();
        for _ in 0..1000 {
            pid.step(0.1, [1.0; 3], None, &g, [false; 3]);
        }
        assert!((pid.integral()[0] - 50.0).abs() < 1e-9);
        let mut pid = Pid::default();
        pid.step(0.1, [1.0; 3], None, &g, [false; 3]);
        let before = pid.integral();
        pid.step(0.1, [1.0; 3], None, &g, [true, false, false]);
        assert_eq!(pid.integral()[0], before[0]);
        assert!(pid.integral()[1] > before[1]);
        // Unwinding is allowed while saturated.
        pid.step(0.1, [-1.0; 3], None, &g, [true, false, false]);
        assert!(pid.integral()[0] < before[0]);
        pid.reset();
        assert_eq!(pid.integral(), [0.0; 3]);
    }

    #[test]
    fn a_live_ki_change_keeps_the_command_continuous() {
        let mut g = [PidGains {
            kp: 1e5,
            ki: 50.0,
            kd: 1e6,
            integral_limit: 1e9,
        }; 3];
        let mut pid = Pid::default();
        let e = [2.0, -1.0, 0.05];
        let mut before = [0.0; 3];
        for _ in 0..5000 {
            before = pid.step(0.1, e, Some([0.0; 3]), &g, [false; 3]);
        }
        for gk in g.iter_mut() {
            gk.ki *= 20.0;
        }
        let after = pid.step(0.1, e, Some([0.0; 3]), &g, [false; 3]);
        for k in 0..3 {
            // One cycle's new integration is all that may change: K_I' h e.
            let allowed = g[k].ki * 0.1 * e[k].abs() * 1.0001;
            assert!(
                (after[k] - before[k]).abs() <= allowed,
                "DOF {k}: {} → {}",
                before[k],
                after[k]
            );
        }
    }

    #[test]
    fn the_rate_error_replaces_the_finite_difference() {
        let g = [PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 3.0,
            integral_limit: 1.0,
        }; 3];
        let mut pid = Pid::default();
        pid.step(0.1, [0.0; 3], Some([0.0; 3]), &g, [false; 3]);
        let tau = pid.step(0.1, [5.0; 3], Some([0.2, -0.1, 0.0]), &g, [false; 3]);
        for (t, want) in tau.iter().zip([-0.6, 0.3, 0.0]) {
            assert!((t - want).abs() < 1e-12, "{tau:?}");
        }
    }
}
