//! Metrics of a run, computed from its recording alone.

use serde::Serialize;
use shared_types::frames::angle_difference;

use recorder::Recording;

/// The seed paper's allocation criterion, per sample: max(|e_X|, |e_Y|) ≤ 5 % of the demanded
/// horizontal force and |e_N| ≤ 10 % of the demanded moment, each demand floored (10 kN,
/// 500 kN·m) so near-zero demands do not turn round-off into failures.
pub fn meets_allocation_criterion(demanded: [f64; 3], achieved: [f64; 3]) -> bool {
    let e = [0, 1, 2].map(|k| demanded[k] - achieved[k]);
    let f = demanded[0].hypot(demanded[1]).max(10e3);
    e[0].abs().max(e[1].abs()) <= 0.05 * f && e[2].abs() <= 0.10 * demanded[2].abs().max(500e3)
}

#[derive(Debug, Clone, Serialize)]
pub struct RunMetrics {
    pub samples: usize,
    /// Largest horizontal distance from the setpoint (m) after the transient.
    pub max_position_offset_m: f64,
    pub max_heading_offset_deg: f64,
    /// Largest distance from the reference-filter output (m): the tracking error.
    pub max_tracking_error_m: f64,
    pub mean_thrust_x_kn: f64,
    pub mean_thrust_y_kn: f64,
    pub mean_moment_n_knm: f64,
    /// Fraction of samples within the allocation criterion.
    pub allocation_within_criterion: f64,
    /// Mean |thrust| / rating per thruster.
    pub thruster_utilisation: Vec<f64>,
    /// 95th percentile of the horizontal offset from the setpoint (m).
    pub p95_position_offset_m: f64,
    /// Mean |Δu| / h of the commanded thrust per thruster (kN/s): wear and wave-frequency
    /// activity.
    pub thrust_change_kn_per_s: Vec<f64>,
    /// Mean Σ|u_i|^{3/2} (kN^{3/2}): the allocator's power measure.
    pub mean_power_measure: f64,
    pub sequence_gaps: u64,
}

pub fn compute(r: &Recording, transient_s: f64, ratings_n: &[f64]) -> RunMetrics {
    let mut m = RunMetrics {
        samples: 0,
        max_position_offset_m: 0.0,
        max_heading_offset_deg: 0.0,
        max_tracking_error_m: 0.0,
        mean_thrust_x_kn: 0.0,
        mean_thrust_y_kn: 0.0,
        mean_moment_n_knm: 0.0,
        allocation_within_criterion: 0.0,
        thruster_utilisation: vec![0.0; ratings_n.len()],
        p95_position_offset_m: 0.0,
        thrust_change_kn_per_s: vec![0.0; ratings_n.len()],
        mean_power_measure: 0.0,
        sequence_gaps: r.total_gaps(),
    };
    let mut within = 0usize;
    let mut offsets = Vec::with_capacity(r.states.len());
    // Telemetry and states are recorded in step: pair them by vessel time.
    for (t, s) in r.telemetry_with_states() {
        if t.header.vessel_time_s < transient_s {
            continue;
        }
        m.samples += 1;
        let off = (s.eta[0] - t.setpoint[0]).hypot(s.eta[1] - t.setpoint[1]);
        m.max_position_offset_m = m.max_position_offset_m.max(off);
        offsets.push(off);
        m.max_heading_offset_deg = m
            .max_heading_offset_deg
            .max(angle_difference(s.eta[5], t.setpoint[2]).abs().to_degrees());
        m.max_tracking_error_m = m
            .max_tracking_error_m
            .max((s.eta[0] - t.eta_desired[0]).hypot(s.eta[1] - t.eta_desired[1]));
        m.mean_thrust_x_kn += t.tau_achieved[0] / 1e3;
        m.mean_thrust_y_kn += t.tau_achieved[1] / 1e3;
        m.mean_moment_n_knm += t.tau_achieved[2] / 1e3;
        within += meets_allocation_criterion(t.tau_demanded, t.tau_achieved) as usize;
    }
    let n = m.samples.max(1) as f64;
    m.mean_thrust_x_kn /= n;
    m.mean_thrust_y_kn /= n;
    m.mean_moment_n_knm /= n;
    m.allocation_within_criterion = within as f64 / n;
    offsets.sort_by(f64::total_cmp);
    if !offsets.is_empty() {
        m.p95_position_offset_m = offsets[((offsets.len() - 1) as f64 * 0.95).round() as usize];
    }
    let mut count = 0usize;
    let mut changes = 0usize;
    let mut previous: Option<&shared_types::ThrustCommand> = None;
    for c in r
        .commands
        .iter()
        .filter(|c| c.header.vessel_time_s >= transient_s)
    {
        count += 1;
        for (i, rating) in ratings_n.iter().enumerate() {
            m.thruster_utilisation[i] += c.thrust_n[i].abs() / rating;
            m.mean_power_measure += (c.thrust_n[i].abs() / 1e3).powf(1.5);
        }
        if let Some(p) = previous {
            let dt = c.header.vessel_time_s - p.header.vessel_time_s;
            if dt > 0.0 {
                changes += 1;
                for i in 0..ratings_n.len() {
                    m.thrust_change_kn_per_s[i] += (c.thrust_n[i] - p.thrust_n[i]).abs() / 1e3 / dt;
                }
            }
        }
        previous = Some(c);
    }
    for u in &mut m.thruster_utilisation {
        *u /= count.max(1) as f64;
    }
    for u in &mut m.thrust_change_kn_per_s {
        *u /= changes.max(1) as f64;
    }
    m.mean_power_measure /= count.max(1) as f64;
    m
}

impl RunMetrics {
    /// Mean |Δu|/h of the busiest thruster (kN/s): the largest of [`Self::thrust_change_kn_per_s`].
    pub fn busiest_thrust_change_kn_per_s(&self) -> f64 {
        self.thrust_change_kn_per_s
            .iter()
            .cloned()
            .fold(0.0, f64::max)
    }

    pub fn all_finite(&self) -> bool {
        [
            self.max_position_offset_m,
            self.max_heading_offset_deg,
            self.max_tracking_error_m,
            self.mean_thrust_x_kn,
            self.mean_thrust_y_kn,
            self.mean_moment_n_knm,
            self.allocation_within_criterion,
            self.p95_position_offset_m,
            self.mean_power_measure,
        ]
        .iter()
        .chain(&self.thruster_utilisation)
        .chain(&self.thrust_change_kn_per_s)
        .all(|v| v.is_finite())
    }
}

/// Manoeuvre metrics (the seed paper's box test): position error against the reference while
/// the reference moves, the largest offset from the new setpoint in the `switch_window_s` after
/// each setpoint change, and the heading error against the reference.
#[derive(Debug, Clone, Serialize)]
pub struct ManoeuvreMetrics {
    pub max_error_while_travelling_m: f64,
    pub max_error_at_switches_m: f64,
    pub max_heading_error_deg: f64,
}

pub fn manoeuvre(r: &Recording, switch_window_s: f64) -> ManoeuvreMetrics {
    let switches: Vec<f64> = r
        .setpoints
        .iter()
        .skip(1)
        .map(|s| s.header.vessel_time_s)
        .collect();
    let mut m = ManoeuvreMetrics {
        max_error_while_travelling_m: 0.0,
        max_error_at_switches_m: 0.0,
        max_heading_error_deg: 0.0,
    };
    for (t, s) in r.telemetry_with_states() {
        let tt = t.header.vessel_time_s;
        let err = (s.eta[0] - t.eta_desired[0]).hypot(s.eta[1] - t.eta_desired[1]);
        let moving = t.eta_desired_rate[0].hypot(t.eta_desired_rate[1]) > 0.01;
        let near_switch = switches
            .iter()
            .any(|sw| tt >= *sw && tt < sw + switch_window_s);
        if near_switch {
            m.max_error_at_switches_m = m.max_error_at_switches_m.max(err);
        } else if moving {
            m.max_error_while_travelling_m = m.max_error_while_travelling_m.max(err);
        }
        m.max_heading_error_deg = m.max_heading_error_deg.max(
            angle_difference(s.eta[5], t.eta_desired[2])
                .abs()
                .to_degrees(),
        );
    }
    m
}
