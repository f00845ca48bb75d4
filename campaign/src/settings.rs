//! What a campaign's runs were, read back from a recording alone (its metadata record and the
//! files attached to it), so a report states the scenario, environment, duration, estimator,
//! allocator and project version it was computed from.

use recorder::Recording;

/// One run's settings as its recording states them ("?" where the recording does not say).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunSettings {
    pub scenario: String,
    pub duration_s: String,
    pub controller_step_s: String,
    pub plant_step_s: String,
    pub holdfast_version: String,
    /// From the attached `parameters.toml` (every parameter in force).
    pub estimator: String,
    pub allocator: String,
    pub motion_controller: String,
    /// The attached `environment.toml` in one line (waves, wind, current, as recorded: the
    /// direction is each run's own).
    pub environment: String,
}

/// The attached TOML file `name`, parsed.
fn attachment(r: &Recording, name: &str) -> Option<toml::Table> {
    let (_, bytes) = r.attachments.iter().find(|(n, _)| n == name)?;
    std::str::from_utf8(bytes).ok()?.parse::<toml::Table>().ok()
}

fn number(t: &toml::Table, section: &str, key: &str) -> Option<f64> {
    let v = t.get(section)?.as_table()?.get(key)?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The environment in one line: "waves Hs 1.5 m, Tp 8 s; wind 5 m/s; current 0.5 m/s".
fn describe_environment(env: &toml::Table) -> String {
    let mut parts = Vec::new();
    if let (Some(hs), Some(tp)) = (number(env, "waves", "hs_m"), number(env, "waves", "tp_s")) {
        parts.push(format!("waves Hs {hs} m, Tp {tp} s"));
    }
    if let Some(v) = number(env, "wind", "speed_m_s") {
        parts.push(format!("wind {v} m/s"));
    }
    if let Some(v) = number(env, "current", "speed_m_s") {
        parts.push(format!("current {v} m/s"));
    }
    if parts.is_empty() {
        "calm water".into()
    } else {
        parts.join("; ")
    }
}

impl RunSettings {
    /// The report's scenario line: the scenario (without the run's direction), its duration,
    /// what the metrics leave out, the steps, the environment and the Holdfast version.
    pub fn scenario_line(&self, transient_s: f64) -> String {
        // Each run's scenario is the campaign's turned to its direction ("… towards 45°").
        let scenario = self
            .scenario
            .split(" towards ")
            .next()
            .unwrap_or(&self.scenario);
        let transient = if transient_s > 0.0 {
            format!("the first {transient_s} s (the transient) left out of the metrics")
        } else {
            "all of it in the metrics".into()
        };
        format!(
            "\nScenario `{scenario}`: {} s of vessel time per run, {transient}; controller step {} s, plant step {} s. Environment: {}, turned to each run's direction. Holdfast {}.",
            self.duration_s, self.controller_step_s, self.plant_step_s, self.environment, self.holdfast_version
        )
    }

    pub fn of(r: &Recording) -> Self {
        let meta = |k: &str| r.metadata.get(k).cloned().unwrap_or_else(|| "?".into());
        let params = attachment(r, "parameters.toml");
        let algorithm = |k: &str| {
            params
                .as_ref()
                .and_then(|p| {
                    p.get("algorithm")?
                        .as_table()?
                        .get(k)?
                        .as_str()
                        .map(str::to_string)
                })
                .unwrap_or_else(|| "?".into())
        };
        Self {
            scenario: meta("scenario"),
            duration_s: meta("duration_s"),
            controller_step_s: meta("controller_step_s"),
            plant_step_s: meta("plant_step_s"),
            holdfast_version: meta("holdfast_version"),
            estimator: algorithm("estimator"),
            allocator: algorithm("allocator"),
            motion_controller: algorithm("motion_controller"),
            environment: attachment(r, "environment.toml")
                .map(|e| describe_environment(&e))
                .unwrap_or_else(|| "?".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording(params: &str, environment: &str) -> Recording {
        let mut r = Recording::default();
        for (k, v) in [
            ("scenario", "position keeping, Env.1"),
            ("duration_s", "1800"),
            ("controller_step_s", "0.1"),
            ("plant_step_s", "0.05"),
            ("holdfast_version", "0.1.0"),
        ] {
            r.metadata.insert(k.into(), v.into());
        }
        r.attachments = vec![
            ("parameters.toml".into(), params.as_bytes().to_vec()),
            ("environment.toml".into(), environment.as_bytes().to_vec()),
        ];
        r
    }

    #[test]
    fn settings_come_from_the_metadata_and_the_attached_files() {
        let r = recording(
            "[algorithm]\nallocator = \"qp\"\nestimator = \"kalman\"\nmotion_controller = \"pid\"\n[pid]\nkp_x = 1.0\n",
            "[waves]\nhs_m = 1.5\ntp_s = 8\n[wind]\nspeed_m_s = 5.0\n[current]\nspeed_m_s = 0.5\n",
        );
        let s = RunSettings::of(&r);
        assert_eq!(s.scenario, "position keeping, Env.1");
        assert_eq!(
            (s.duration_s.as_str(), s.controller_step_s.as_str()),
            ("1800", "0.1")
        );
        assert_eq!(
            (s.estimator.as_str(), s.allocator.as_str()),
            ("kalman", "qp")
        );
        assert_eq!(s.motion_controller, "pid");
        assert_eq!(
            s.environment,
            "waves Hs 1.5 m, Tp 8 s; wind 5 m/s; current 0.5 m/s"
        );
        assert_eq!(s.holdfast_version, "0.1.0");
    }

    #[test]
    fn what_a_recording_does_not_say_is_a_question_mark_and_no_sea_is_calm_water() {
        let mut r = recording("not toml [", "");
        r.metadata.clear();
        let s = RunSettings::of(&r);
        assert_eq!((s.scenario.as_str(), s.estimator.as_str()), ("?", "?"));
        assert_eq!(s.environment, "calm water");
        r.attachments.clear();
        assert_eq!(RunSettings::of(&r).environment, "?");
    }
}
