//! The thrusters as the plant sees them: each follows its command through a first-order lag
//! with a thrust-rate limit, and turns toward its commanded azimuth no faster than its slew
//! rate. Commands are clamped to the thruster's limits; a non-finite command is rejected,
//! counted, and the previous one kept.

use std::f64::consts::PI;

use shared_types::config::{Thruster, VesselConfig};
use shared_types::frames::{angle_difference, wrap_to_pi};
use shared_types::thrust::generalised_force;
use shared_types::{ThrustCommand, ThrusterFeedback, MAX_THRUSTERS};

pub struct ThrusterBank {
    thrusters: Vec<Thruster>,
    positions_m: Vec<[f64; 2]>,
    commanded_thrust_n: [f64; MAX_THRUSTERS],
    commanded_azimuth_rad: [f64; MAX_THRUSTERS],
    thrust_n: [f64; MAX_THRUSTERS],
    azimuth_rad: [f64; MAX_THRUSTERS],
    rejected_commands: u64,
    clamped: bool,
    faults: [Option<Fault>; MAX_THRUSTERS],
}

/// A thruster's failure mode in the plant (scheduled by scenarios).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// Zero thrust at once.
    Lost,
    /// Thrust and azimuth frozen where they were when it struck.
    Stuck,
    /// At most this fraction of the rated thrust (ahead and astern).
    Degraded(f64),
}

impl ThrusterBank {
    pub fn new(vessel: &VesselConfig) -> Self {
        let mut azimuth = [0.0; MAX_THRUSTERS];
        for (a, t) in azimuth.iter_mut().zip(&vessel.thrusters) {
            *a = t.fixed_azimuth_rad;
        }
        Self {
            thrusters: vessel.thrusters.clone(),
            positions_m: vessel.thrusters.iter().map(|t| [t.x_m, t.y_m]).collect(),
            commanded_thrust_n: [0.0; MAX_THRUSTERS],
            commanded_azimuth_rad: azimuth,
            thrust_n: [0.0; MAX_THRUSTERS],
            azimuth_rad: azimuth,
            rejected_commands: 0,
            clamped: false,
            faults: [None; MAX_THRUSTERS],
        }
    }

    /// Puts thruster `index` (from 0) into `fault` from now on.
    pub fn fail(&mut self, index: usize, fault: Fault) {
        if index < self.count() {
            self.faults[index] = Some(fault);
            if fault == Fault::Lost {
                self.thrust_n[index] = 0.0;
            }
        }
    }

    pub fn fault(&self, index: usize) -> Option<Fault> {
        self.faults.get(index).copied().flatten()
    }

    pub fn count(&self) -> usize {
        self.thrusters.len()
    }

    /// Takes a new command. Returns false (and keeps the previous command) when the command does
    /// not fit this vessel or holds a non-finite value.
    pub fn command(&mut self, cmd: &ThrustCommand) -> bool {
        let n = self.count();
        let fits = cmd.thruster_count as usize == n
            && cmd.thrust_n[..n]
                .iter()
                .chain(&cmd.azimuth_rad[..n])
                .all(|v| v.is_finite());
        if !fits {
            self.rejected_commands += 1;
            return false;
        }
        self.clamped = false;
        for (i, t) in self.thrusters.iter().enumerate() {
            let u = cmd.thrust_n[i].clamp(-t.max_astern_thrust_n, t.max_thrust_n);
            let a = if t.is_rotatable() {
                clamp_azimuth(t, cmd.azimuth_rad[i])
            } else {
                t.fixed_azimuth_rad
            };
            self.clamped |= u != cmd.thrust_n[i]
                || (t.is_rotatable() && angle_difference(a, cmd.azimuth_rad[i]).abs() > 1e-9);
            self.commanded_thrust_n[i] = u;
            self.commanded_azimuth_rad[i] = a;
        }
        true
    }

    /// Advances the actuators by `dt_s` of vessel time.
    pub fn step(&mut self, dt_s: f64) {
        for (i, t) in self.thrusters.iter().enumerate() {
            let target = match self.faults[i] {
                Some(Fault::Lost) => {
                    self.thrust_n[i] = 0.0;
                    continue;
                }
                Some(Fault::Stuck) => continue,
                Some(Fault::Degraded(f)) => {
                    self.commanded_thrust_n[i].clamp(-f * t.max_astern_thrust_n, f * t.max_thrust_n)
                }
                None => self.commanded_thrust_n[i],
            };
            let lag = (target - self.thrust_n[i]) * (1.0 - (-dt_s / t.time_constant_s).exp());
            let max_step = t.thrust_rate_n_per_s * dt_s;
            self.thrust_n[i] += lag.clamp(-max_step, max_step);
            if t.is_rotatable() {
                let max_turn = t.slew_rate_rad_per_s * dt_s;
                let err = azimuth_error(t, self.commanded_azimuth_rad[i], self.azimuth_rad[i]);
                self.azimuth_rad[i] =
                    normalise_azimuth(t, self.azimuth_rad[i] + err.clamp(-max_turn, max_turn));
            }
        }
    }

    /// Force of the actual thrust, [X, Y, N] in {b}.
    pub fn force(&self) -> [f64; 3] {
        let n = self.count();
        generalised_force(
            &self.positions_m,
            &self.thrust_n[..n],
            &self.azimuth_rad[..n],
        )
    }

    pub fn rejected_commands(&self) -> u64 {
        self.rejected_commands
    }

    pub fn feedback(&self, vessel_time_s: f64) -> ThrusterFeedback {
        let mut fb = ThrusterFeedback {
            thruster_count: self.count() as u32,
            flags: shared_types::feedback_flags::ENABLED,
            commanded_thrust_n: self.commanded_thrust_n,
            commanded_azimuth_rad: self.commanded_azimuth_rad,
            thrust_n: self.thrust_n,
            azimuth_rad: self.azimuth_rad,
            rpm: [f64::NAN; MAX_THRUSTERS],
            ..Default::default()
        };
        if self.clamped {
            fb.flags |= shared_types::feedback_flags::CLAMPED;
        }
        for (i, f) in self.faults.iter().enumerate() {
            if f.is_some() {
                fb.flags |= shared_types::feedback_flags::THRUSTER_FAULT
                    | shared_types::feedback_flags::thruster_fault(i);
            }
        }
        fb.header.vessel_time_s = vessel_time_s;
        fb
    }
}

fn full_circle(t: &Thruster) -> bool {
    t.azimuth_max_rad - t.azimuth_min_rad >= 2.0 * PI - 1e-9
}

fn clamp_azimuth(t: &Thruster, a: f64) -> f64 {
    if full_circle(t) {
        wrap_to_pi(a)
    } else {
        a.clamp(t.azimuth_min_rad, t.azimuth_max_rad)
    }
}

fn normalise_azimuth(t: &Thruster, a: f64) -> f64 {
    clamp_azimuth(t, a)
}

/// How far to turn: the short way round on a full circle, straight within a limited range.
fn azimuth_error(t: &Thruster, target: f64, actual: f64) -> f64 {
    if full_circle(t) {
        angle_difference(target, actual)
    } else {
        target - actual
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn bank() -> ThrusterBank {
        let v = VesselConfig::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
        )
        .unwrap();
        ThrusterBank::new(&v)
    }

    fn cmd(thrust: [f64; 4], az: [f64; 4]) -> ThrustCommand {
        let mut c = ThrustCommand {
            thruster_count: 4,
            ..Default::default()
        };
        c.thrust_n[..4].copy_from_slice(&thrust);
        c.azimuth_rad[..4].copy_from_slice(&az);
        c
    }

    #[test]
    fn lag_rate_and_slew_limits() {
        let mut b = bank();
        assert!(b.command(&cmd([246e3, 275e3, 0.0, 0.0], [0.0, PI, 0.0, 0.0])));
        b.step(1.0);
        // Rate limit 24.6 kN/s binds before the 1.5 s lag does.
        assert!((b.thrust_n[0] - 24.6e3).abs() < 1.0, "{}", b.thrust_n[0]);
        // 12°/s slew: after 1 s the azimuth is 12° from its start, towards 180° the short way.
        assert!((b.azimuth_rad[1].abs() - 12f64.to_radians()).abs() < 1e-9);
        for _ in 0..400 {
            b.step(0.1);
        }
        assert!((b.thrust_n[0] - 246e3).abs() < 1.0);
        assert!((b.azimuth_rad[1].abs() - PI).abs() < 1e-6);
        // The tunnel pushes to starboard at 90°.
        let f = b.force();
        assert!(f[1] > 245e3 && f[2] > 0.0);
    }

    #[test]
    fn clamps_and_rejects() {
        let mut b = bank();
        assert!(b.command(&cmd([1e9, -1e9, 0.0, -1e9], [0.0; 4])));
        assert_eq!(b.commanded_thrust_n[0], 246e3);
        assert_eq!(b.commanded_thrust_n[1], 0.0); // azimuths have no astern thrust
        assert_eq!(b.commanded_thrust_n[3], -288e3);
        assert!(b.feedback(0.0).flags & shared_types::feedback_flags::CLAMPED != 0);
        let before = b.commanded_thrust_n;
        assert!(!b.command(&cmd([f64::NAN, 0.0, 0.0, 0.0], [0.0; 4])));
        let mut wrong_count = cmd([0.0; 4], [0.0; 4]);
        wrong_count.thruster_count = 9;
        assert!(!b.command(&wrong_count));
        assert_eq!(b.rejected_commands(), 2);
        assert_eq!(b.commanded_thrust_n, before);
    }
}

#[cfg(test)]
mod fault_tests {
    use super::*;
    use std::path::Path;

    fn bank() -> ThrusterBank {
        let v = VesselConfig::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
        )
        .unwrap();
        ThrusterBank::new(&v)
    }

    fn full_ahead(b: &mut ThrusterBank, seconds: f64) {
        let mut c = ThrustCommand {
            thruster_count: b.count() as u32,
            ..Default::default()
        };
        for i in 0..b.count() {
            c.thrust_n[i] = 200e3;
            c.azimuth_rad[i] = b.thrusters[i].fixed_azimuth_rad;
        }
        c.azimuth_rad[1] = 1.0;
        assert!(b.command(&c));
        for _ in 0..(seconds / 0.05) as usize {
            b.step(0.05);
        }
    }

    #[test]
    fn lost_stuck_and_degraded_thrusters_do_what_their_fault_says() {
        let mut b = bank();
        full_ahead(&mut b, 30.0);
        let before = b.feedback(0.0);
        assert!(before.thrust_n[0] > 150e3);
        b.fail(0, Fault::Lost);
        b.fail(1, Fault::Stuck);
        b.fail(2, Fault::Degraded(0.25));
        let mut c = ThrustCommand {
            thruster_count: b.count() as u32,
            ..Default::default()
        };
        c.thrust_n[..4].copy_from_slice(&[-100e3, 10e3, 275e3, 400e3]);
        c.azimuth_rad[1] = -1.0;
        assert!(b.command(&c));
        for _ in 0..600 {
            b.step(0.05);
        }
        let fb = b.feedback(30.0);
        assert_eq!(fb.thrust_n[0], 0.0, "lost");
        assert_eq!(
            (fb.thrust_n[1], fb.azimuth_rad[1]),
            (before.thrust_n[1], before.azimuth_rad[1]),
            "stuck"
        );
        assert!(
            (fb.thrust_n[2] - 0.25 * 275e3).abs() < 1.0,
            "degraded: {}",
            fb.thrust_n[2]
        );
        assert!(fb.thrust_n[3] > 390e3, "healthy");
        assert_eq!(
            fb.commanded_thrust_n[2], 275e3,
            "the command is reported as received"
        );
        assert!(fb.flags & shared_types::feedback_flags::THRUSTER_FAULT != 0);
        // Each failed thruster is named: 0, 1 and 2 here, not 3.
        assert_eq!(
            shared_types::feedback_flags::faulted_thrusters(fb.flags),
            0b0111
        );
        assert!(b.feedback(0.0).flags & shared_types::feedback_flags::THRUSTER_FAULT != 0);
        assert!(bank().feedback(0.0).flags & shared_types::feedback_flags::THRUSTER_FAULT == 0);
    }
}
