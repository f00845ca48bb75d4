//! Whether the PLC's drives do what they are told, and whether its status can be trusted.
//!
//! A drive that stops following its command (a seized shaft, a broken encoder, a drive in its
//! own fault) is, for DP, a failed thruster: the gateway reports it failed in the thruster
//! feedback, and the controller deselects it and raises its alarm exactly as for a failure in
//! the simulator. Following means: the fed-back shaft speed within a tolerance of the commanded
//! one, and (rotatable thrusters) the fed-back azimuth within a tolerance of the commanded one.
//! The commands are already rate-limited by the gateway to the thrusters' ramp and slew rates,
//! so a drive that follows them stays within the tolerance but for its own lag; `grace_s`
//! covers that lag (the emulated PLC ramps a full-range step in 0.5 s). A failed thruster
//! stays failed until the operator resets the PLC (`holdfast thrusters reset`).
//!
//! Status bits that contradict each other (enabled while the emergency stop or the watchdog is
//! active, a thruster running while the system is disabled) mean the PLC's status cannot be
//! trusted: the gateway drops the enable and reports it.

use serde::Deserialize;
use shared_types::MAX_THRUSTERS;

use super::map::status;

/// `[plc.follow]` in the gateway file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowConfig {
    /// How far the fed-back shaft speed may be from the commanded one, as a fraction of the
    /// thruster's maximum rpm (0–1).
    #[serde(default = "rpm_tolerance")]
    pub rpm_tolerance_fraction: f64,
    /// How far the fed-back azimuth may be from the commanded one (deg, 0–180).
    #[serde(default = "azimuth_tolerance")]
    pub azimuth_tolerance_deg: f64,
    /// How long (wall s) a thruster may be outside a tolerance before it is reported failed.
    #[serde(default = "grace")]
    pub grace_s: f64,
}

fn rpm_tolerance() -> f64 {
    0.15
}
fn azimuth_tolerance() -> f64 {
    15.0
}
fn grace() -> f64 {
    1.0
}

impl Default for FollowConfig {
    fn default() -> Self {
        Self {
            rpm_tolerance_fraction: rpm_tolerance(),
            azimuth_tolerance_deg: azimuth_tolerance(),
            grace_s: grace(),
        }
    }
}

impl FollowConfig {
    /// The key and the reason of the first value out of its range.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let f = self;
        if !(f.rpm_tolerance_fraction > 0.0 && f.rpm_tolerance_fraction <= 1.0) {
            return Err((
                "plc.follow.rpm_tolerance_fraction",
                format!("must be within (0, 1], got {}", f.rpm_tolerance_fraction),
            ));
        }
        if !(f.azimuth_tolerance_deg > 0.0 && f.azimuth_tolerance_deg <= 180.0) {
            return Err((
                "plc.follow.azimuth_tolerance_deg",
                format!("must be within (0, 180], got {}", f.azimuth_tolerance_deg),
            ));
        }
        if !(f.grace_s > 0.0 && f.grace_s <= 60.0) {
            return Err((
                "plc.follow.grace_s",
                format!("must be within (0, 60] s, got {}", f.grace_s),
            ));
        }
        Ok(())
    }
}

/// One thruster's command and feedback in a PLC cycle, model scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveSample {
    pub commanded_rpm: f64,
    pub rpm: f64,
    pub max_rpm: f64,
    /// Commanded and fed-back azimuth (rad); `None` for a fixed thruster.
    pub azimuth_rad: Option<(f64, f64)>,
}

/// Tracks every thruster's following over the PLC cycles.
#[derive(Debug, Clone)]
pub struct FollowMonitor {
    config: FollowConfig,
    /// Wall seconds each thruster has been outside a tolerance.
    off_for_s: [f64; MAX_THRUSTERS],
    /// Thrusters reported failed (bit i = thruster i, from 0), until a reset.
    failed: u32,
}

impl FollowMonitor {
    pub fn new(config: FollowConfig) -> Self {
        Self {
            config,
            off_for_s: [0.0; MAX_THRUSTERS],
            failed: 0,
        }
    }

    /// One PLC cycle of `dt_s` wall seconds. Only a running system is judged (a disabled one
    /// stops its drives whatever they are told); while the PLC says it clamps commands
    /// (`plc_clamping`), shaft speeds are not judged, only azimuths. Returns the thrusters
    /// failed so far.
    pub fn cycle(
        &mut self,
        drives: &[DriveSample],
        system_enabled: bool,
        plc_clamping: bool,
        dt_s: f64,
    ) -> u32 {
        for (i, d) in drives.iter().enumerate().take(MAX_THRUSTERS) {
            let rpm_off = !plc_clamping
                && (d.rpm - d.commanded_rpm).abs() > self.config.rpm_tolerance_fraction * d.max_rpm;
            let azimuth_off = d.azimuth_rad.is_some_and(|(want, got)| {
                shared_types::frames::angle_difference(got, want).abs()
                    > self.config.azimuth_tolerance_deg.to_radians()
            });
            let off = !(d.rpm.is_finite() && d.commanded_rpm.is_finite()) || rpm_off || azimuth_off;
            if system_enabled && off {
                self.off_for_s[i] += dt_s;
            } else {
                self.off_for_s[i] = 0.0;
            }
            if self.off_for_s[i] > self.config.grace_s {
                self.failed |= 1 << i;
            }
        }
        self.failed
    }

    /// The thrusters failed so far (bit i = thruster i, from 0).
    pub fn failed(&self) -> u32 {
        self.failed
    }

    /// The operator reset the PLC: every thruster is judged afresh.
    pub fn reset(&mut self) {
        self.failed = 0;
        self.off_for_s = [0.0; MAX_THRUSTERS];
    }
}

/// Whether the PLC's STATUS word contradicts itself (see the module's description).
pub fn status_inconsistent(st: u16, thrusters: usize) -> bool {
    let enabled = st & status::SYS_ENABLED != 0;
    let running = (0..thrusters).any(|i| st & status::thruster_running(i) != 0);
    (enabled && st & (status::ESTOP | status::WATCHDOG_TRIPPED) != 0) || (running && !enabled)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(commanded_rpm: f64, rpm: f64) -> DriveSample {
        DriveSample {
            commanded_rpm,
            rpm,
            max_rpm: 1000.0,
            azimuth_rad: None,
        }
    }

    #[test]
    fn a_drive_off_its_command_past_the_grace_time_is_failed_until_a_reset() {
        let mut m = FollowMonitor::new(FollowConfig::default());
        // Following with a lag inside the tolerance, for ever: never failed.
        for _ in 0..500 {
            assert_eq!(
                m.cycle(&[drive(500.0, 420.0), drive(0.0, 0.0)], true, false, 0.02),
                0
            );
        }
        // Thruster 2 stops at 0 rpm against 500: failed after the grace time (1 s), not before.
        let mut failed_after = None;
        for k in 1..=100 {
            if m.cycle(&[drive(500.0, 500.0), drive(500.0, 0.0)], true, false, 0.02) != 0 {
                failed_after = Some(k);
                break;
            }
        }
        // 1 s of 20 ms cycles (the 50th sums to just over 1 s), and not before.
        assert!(matches!(failed_after, Some(50 | 51)), "{failed_after:?}");
        assert_eq!(m.failed(), 0b10);
        // Latched, even once it follows again; a reset clears it.
        m.cycle(
            &[drive(500.0, 500.0), drive(500.0, 500.0)],
            true,
            false,
            0.02,
        );
        assert_eq!(m.failed(), 0b10);
        m.reset();
        assert_eq!(m.failed(), 0);
        // A disabled system is not judged, nor shaft speeds the PLC says it clamps.
        for _ in 0..200 {
            assert_eq!(m.cycle(&[drive(500.0, 0.0)], false, false, 0.02), 0);
            assert_eq!(m.cycle(&[drive(500.0, 0.0)], true, true, 0.02), 0);
        }
        // An azimuth stuck 90° off its command fails too.
        let stuck = DriveSample {
            azimuth_rad: Some((std::f64::consts::FRAC_PI_2, 0.0)),
            ..drive(300.0, 300.0)
        };
        for _ in 0..60 {
            m.cycle(&[stuck], true, true, 0.02);
        }
        assert_eq!(m.failed(), 0b1);
    }

    #[test]
    fn contradictory_status_bits_are_found() {
        use status::*;
        assert!(!status_inconsistent(SYS_ENABLED | thruster_running(0), 4));
        assert!(!status_inconsistent(WATCHDOG_TRIPPED, 4));
        assert!(!status_inconsistent(ESTOP, 4));
        assert!(status_inconsistent(SYS_ENABLED | ESTOP, 4));
        assert!(status_inconsistent(SYS_ENABLED | WATCHDOG_TRIPPED, 4));
        assert!(status_inconsistent(thruster_running(2), 4));
        // A bit beyond the vessel's thrusters is not a thruster.
        assert!(!status_inconsistent(thruster_running(3), 2));
    }
}
