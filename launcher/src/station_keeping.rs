//! The station-keeping summary a set prints when it stops: how far from its setpoint the vessel
//! went while holding position, its worst heading error and the most thrust it used, from the
//! states, telemetry (for the setpoint in force) and commands the launcher watched.

use shared_types::frames::wrap_to_pi;
use shared_types::{validity, ControllerTelemetry, SetpointMode, ThrustCommand, VesselState};

#[derive(Debug, Default)]
pub struct StationKeeping {
    /// The setpoint in force and whether it was position hold, from the newest telemetry.
    setpoint: Option<[f64; 3]>,
    first_s: Option<f64>,
    last_s: f64,
    samples: u64,
    offsets_m: Vec<f64>,
    max_heading_error_rad: f64,
    max_total_thrust_n: f64,
}

impl StationKeeping {
    pub fn telemetry(&mut self, t: &ControllerTelemetry) {
        self.setpoint = (SetpointMode::from_raw(t.mode) == Some(SetpointMode::PositionHold))
            .then_some(t.setpoint);
    }

    pub fn state(&mut self, s: &VesselState) {
        let Some(sp) = self.setpoint else { return };
        if !s.is_usable(validity::POSITION | validity::ATTITUDE) {
            return;
        }
        let t = s.header.vessel_time_s;
        self.first_s.get_or_insert(t);
        self.last_s = t;
        self.samples += 1;
        self.offsets_m
            .push((s.eta[0] - sp[0]).hypot(s.eta[1] - sp[1]));
        self.max_heading_error_rad = self
            .max_heading_error_rad
            .max(wrap_to_pi(s.eta[5] - sp[2]).abs());
    }

    pub fn command(&mut self, c: &ThrustCommand) {
        let n = (c.thruster_count as usize).min(shared_types::MAX_THRUSTERS);
        let total: f64 = c.thrust_n[..n].iter().map(|u| u.abs()).sum();
        if total.is_finite() {
            self.max_total_thrust_n = self.max_total_thrust_n.max(total);
        }
    }

    /// One line, or a line saying there was nothing to summarise.
    pub fn summary(&self) -> String {
        let Some(first) = self.first_s else {
            return "station keeping: no valid position while holding position, nothing to summarise".into();
        };
        let mut o = self.offsets_m.clone();
        o.sort_by(f64::total_cmp);
        let p95 = o[((o.len() - 1) as f64 * 0.95).round() as usize];
        format!(
            "station keeping over {:.1} s of vessel time ({} states): offset from setpoint max {:.2} m, p95 {:.2} m; heading error max {:.2}°; total thrust max {:.0} kN",
            self.last_s - first,
            self.samples,
            o[o.len() - 1],
            p95,
            self.max_heading_error_rad.to_degrees(),
            self.max_total_thrust_n / 1e3
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_are_from_the_setpoint_in_force_while_holding_only() {
        let mut k = StationKeeping::default();
        let state = |x: f64, psi_deg: f64, t: f64| {
            let mut s = VesselState {
                eta: [x, 0.0, 0.0, 0.0, 0.0, psi_deg.to_radians()],
                validity: validity::POSITION | validity::ATTITUDE,
                ..Default::default()
            };
            s.header.vessel_time_s = t;
            s
        };
        k.state(&state(100.0, 0.0, 0.0)); // no telemetry yet: not counted
        assert!(k.summary().contains("nothing to summarise"));
        let mut t = ControllerTelemetry {
            mode: SetpointMode::PositionHold as u32,
            setpoint: [10.0, 0.0, 0.0],
            ..Default::default()
        };
        k.telemetry(&t);
        k.state(&state(13.0, -2.0, 1.0));
        k.state(&state(11.0, 359.0, 2.0)); // -1° across the wrap
        let mut lost = state(500.0, 0.0, 3.0);
        lost.validity = 0;
        k.state(&lost);
        t.mode = SetpointMode::Standby as u32;
        k.telemetry(&t);
        k.state(&state(50.0, 0.0, 4.0)); // standby: not counted
        let mut c = ThrustCommand {
            thruster_count: 2,
            ..Default::default()
        };
        c.thrust_n[..2].copy_from_slice(&[-100e3, 50e3]);
        k.command(&c);
        let s = k.summary();
        assert!(s.contains("over 1.0 s") && s.contains("(2 states)"), "{s}");
        assert!(
            s.contains("max 3.00 m") && s.contains("heading error max 2.00°"),
            "{s}"
        );
        assert!(s.contains("total thrust max 150 kN"), "{s}");
    }
}
