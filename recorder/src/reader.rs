//! Reading a recording back: every channel decoded through its JSON Schema's type, the one
//! decoder path of the report, replay and export. Sequence numbers are checked per channel.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use shared_types::{
    ControllerCycleInputs, ControllerTelemetry, EnvironmentTruth, LoopHealth, ParameterChange,
    Setpoint, StateEstimate, ThrustCommand, ThrusterFeedback, VesselState,
};

use crate::error::{DecodeError, RecordingError};
use crate::json::Recordable;

/// A recording read back, by topic.
#[derive(Debug, Default)]
pub struct Recording {
    pub states: Vec<VesselState>,
    pub commands: Vec<ThrustCommand>,
    pub feedback: Vec<ThrusterFeedback>,
    pub setpoints: Vec<Setpoint>,
    pub telemetry: Vec<ControllerTelemetry>,
    pub estimates: Vec<StateEstimate>,
    pub environment: Vec<EnvironmentTruth>,
    pub loop_health: Vec<LoopHealth>,
    pub cycle_inputs: Vec<ControllerCycleInputs>,
    pub parameter_changes: Vec<ParameterChange>,
    /// The `holdfast` metadata record (scenario, parameter file, vessel, version, …).
    pub metadata: BTreeMap<String, String>,
    /// Attached files: name and contents.
    pub attachments: Vec<(String, Vec<u8>)>,
    /// Missing sequence numbers, by topic (message headers' own numbering).
    pub sequence_gaps: BTreeMap<String, u64>,
}

/// Decodes one message of `T` from its JSON bytes; the error says what is wrong with it.
pub fn decode<T: Recordable>(data: &[u8]) -> Result<T, DecodeError> {
    let v: serde_json::Value = serde_json::from_slice(data)
        .map_err(|e| DecodeError::NotJson(e.to_string()).at(T::SCHEMA))?;
    T::from_json(&v)
}

fn push<T: Recordable>(r: &mut Recording, schema: &str, data: &[u8]) -> Result<(), DecodeError> {
    if schema != T::SCHEMA {
        return Err(DecodeError::Schema {
            topic: T::TOPIC,
            found: schema.to_string(),
            expected: T::SCHEMA,
        });
    }
    let m = decode::<T>(data)?;
    T::messages_in(r).push(m);
    Ok(())
}

fn gaps<T: Recordable>(v: &[T]) -> u64 {
    v.windows(2)
        .map(|w| w[1].header().seq.saturating_sub(w[0].header().seq + 1))
        .sum()
}

impl Recording {
    pub fn read(path: &Path) -> Result<Self, RecordingError> {
        let bytes = std::fs::read(path).map_err(|e| RecordingError::io("reading", path, e))?;
        Self::parse(&bytes, path)
    }

    /// Reads the whole rotated run `path` is one file of — every `<stem>_NNN.mcap` beside it
    /// (the recorder process numbers them from 000), in order, as one recording — and says
    /// which files those were. A file not named so is read alone.
    pub fn read_run(path: &Path) -> Result<(Self, Vec<PathBuf>), RecordingError> {
        let files = rotated_run_files(path)?;
        let mut run = Self::read(&files[0])?;
        for file in &files[1..] {
            let next = Self::read(file)?;
            run.states.extend(next.states);
            run.commands.extend(next.commands);
            run.feedback.extend(next.feedback);
            run.setpoints.extend(next.setpoints);
            run.telemetry.extend(next.telemetry);
            run.estimates.extend(next.estimates);
            run.environment.extend(next.environment);
            run.loop_health.extend(next.loop_health);
            run.cycle_inputs.extend(next.cycle_inputs);
            run.parameter_changes.extend(next.parameter_changes);
            // Every file carries the run's metadata and attachments: the first file's stand.
        }
        run.count_gaps();
        Ok((run, files))
    }

    fn parse(bytes: &[u8], path: &Path) -> Result<Self, RecordingError> {
        let corrupt = |e| RecordingError::mcap("reading", path, e);
        let content = |what: String| RecordingError::Content {
            path: path.to_path_buf(),
            what,
        };
        let mut r = Recording::default();
        for m in mcap::MessageStream::new(bytes).map_err(corrupt)? {
            let m = m.map_err(corrupt)?;
            let schema = m
                .channel
                .schema
                .as_ref()
                .map(|s| s.name.as_str())
                .unwrap_or("");
            let data = &m.data[..];
            let pushed = match m.channel.topic.as_str() {
                "vessel_state" => push::<VesselState>(&mut r, schema, data),
                "thrust_command" => push::<ThrustCommand>(&mut r, schema, data),
                "thruster_feedback" => push::<ThrusterFeedback>(&mut r, schema, data),
                "setpoint" => push::<Setpoint>(&mut r, schema, data),
                "controller_telemetry" => push::<ControllerTelemetry>(&mut r, schema, data),
                "state_estimate" => push::<StateEstimate>(&mut r, schema, data),
                "environment_truth" => push::<EnvironmentTruth>(&mut r, schema, data),
                "loop_health" => push::<LoopHealth>(&mut r, schema, data),
                "controller_cycle_inputs" => push::<ControllerCycleInputs>(&mut r, schema, data),
                "parameter_change" => push::<ParameterChange>(&mut r, schema, data),
                // Viewer-only channels (the pose as a Foxglove transform) repeat other data.
                // What a viewer draws is derived from the messages above (crate::views).
                topic if crate::views::View::of_topic(topic).is_some() => Ok(()),
                other => Err(DecodeError::UnknownTopic {
                    topic: other.to_string(),
                    schema: schema.to_string(),
                }),
            };
            pushed.map_err(|e| content(e.to_string()))?;
        }
        for rec in mcap::read::LinearReader::new(bytes).map_err(corrupt)? {
            match rec.map_err(corrupt)? {
                mcap::records::Record::Metadata(m) if m.name == "holdfast" => {
                    r.metadata = m.metadata
                }
                mcap::records::Record::Attachment { header, data, .. } => {
                    r.attachments.push((header.name, data.into_owned()))
                }
                _ => {}
            }
        }
        r.count_gaps();
        Ok(r)
    }

    /// Adds `m` as recording it and reading it back would give it: a run judged from memory
    /// sees what it would see in its file.
    pub fn keep<T: Recordable>(&mut self, m: &T) {
        T::messages_in(self).push(m.as_read_back());
    }

    /// Fills [`Self::sequence_gaps`] from the messages' own sequence numbers (reading does it;
    /// a recording built with [`Self::keep`] does it once complete).
    pub fn count_gaps(&mut self) {
        let r = self;
        r.sequence_gaps
            .insert("vessel_state".into(), gaps(&r.states));
        r.sequence_gaps
            .insert("thrust_command".into(), gaps(&r.commands));
        r.sequence_gaps
            .insert("controller_telemetry".into(), gaps(&r.telemetry));
        r.sequence_gaps
            .insert("thruster_feedback".into(), gaps(&r.feedback));
        if !r.estimates.is_empty() {
            r.sequence_gaps
                .insert("state_estimate".into(), gaps(&r.estimates));
        }
        r.sequence_gaps
            .insert("environment_truth".into(), gaps(&r.environment));
        if !r.cycle_inputs.is_empty() {
            r.sequence_gaps
                .insert("controller_cycle_inputs".into(), gaps(&r.cycle_inputs));
        }
    }

    pub fn total_gaps(&self) -> u64 {
        self.sequence_gaps.values().sum()
    }

    /// The newest state at or before vessel time `t` (states are in time order). States and
    /// telemetry come at different rates in a real-time run, so they are joined by time, never
    /// by index.
    pub fn state_at(&self, t: f64) -> Option<&VesselState> {
        let i = self
            .states
            .partition_point(|s| s.header.vessel_time_s <= t + 1e-9);
        i.checked_sub(1).map(|i| &self.states[i])
    }

    /// Each telemetry sample with the state of its vessel time.
    pub fn telemetry_with_states(
        &self,
    ) -> impl Iterator<Item = (&ControllerTelemetry, &VesselState)> {
        self.telemetry
            .iter()
            .filter_map(|t| self.state_at(t.header.vessel_time_s).map(|s| (t, s)))
    }
}

/// `(stem, index)` of a rotated run's file name: `<set>_<UTC stamp>_NNN.mcap`, as the recorder
/// process names them (crate::process). Other numbered names (a campaign's `step_0001.mcap`)
/// are separate runs, not parts of one.
fn rotated_name(path: &Path) -> Option<(String, u32)> {
    let name = path.file_name()?.to_str()?.strip_suffix(".mcap")?;
    let (stem, index) = name.rsplit_once('_')?;
    let (_, stamp) = stem.rsplit_once('_')?;
    let digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    let is_stamp = stamp.len() == 16
        && digits(&stamp[..8])
        && &stamp[8..9] == "T"
        && digits(&stamp[9..15])
        && stamp.ends_with('Z');
    if index.len() != 3 || !digits(index) || !is_stamp {
        return None;
    }
    Some((stem.to_string(), index.parse().ok()?))
}

/// The files of the rotated run `path` belongs to, in order (only `path` if its name is not a
/// rotated one). A gap in the numbering is an error naming the missing file: a run with a file
/// lost cannot be read as one.
pub fn rotated_run_files(path: &Path) -> Result<Vec<PathBuf>, RecordingError> {
    let Some((stem, _)) = rotated_name(path) else {
        return Ok(vec![path.to_path_buf()]);
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let entries =
        std::fs::read_dir(&folder).map_err(|e| RecordingError::io("listing", &folder, e))?;
    let mut files: Vec<(u32, PathBuf)> = entries
        .flatten()
        .map(|e| e.path())
        .filter_map(|p| match rotated_name(&p) {
            Some((s, i)) if s == stem => Some((i, p)),
            _ => None,
        })
        .collect();
    files.sort();
    for (expected, (index, _)) in files.iter().enumerate() {
        if *index != expected as u32 {
            let missing = folder.join(format!("{stem}_{expected:03}.mcap"));
            return Err(RecordingError::Content {
                path: path.to_path_buf(),
                what: format!(
                    "file {} of this rotated run is missing (the run's files: {})",
                    missing.display(),
                    files
                        .iter()
                        .map(|(_, p)| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
    }
    Ok(files.into_iter().map(|(_, p)| p).collect())
}

#[cfg(test)]
mod rotated_tests {
    use super::*;

    #[test]
    fn a_rotated_run_is_found_from_any_of_its_files_and_a_gap_is_named() {
        let dir = std::env::temp_dir().join(format!("hf_rotated_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for n in [
            "sim_20261222T100000Z_000.mcap",
            "sim_20261222T100000Z_001.mcap",
            "sim_20261222T100000Z_002.mcap",
            "sim_20261222T110000Z_000.mcap",
            "sim_20261222T100000Z_003.mcap.partial",
        ] {
            std::fs::write(dir.join(n), b"").unwrap();
        }
        let run = rotated_run_files(&dir.join("sim_20261222T100000Z_001.mcap")).unwrap();
        let names: Vec<_> = run
            .iter()
            .map(|p| p.file_name().unwrap().to_str().unwrap().to_string())
            .collect();
        assert_eq!(
            names,
            [
                "sim_20261222T100000Z_000.mcap",
                "sim_20261222T100000Z_001.mcap",
                "sim_20261222T100000Z_002.mcap"
            ]
        );
        for single in ["run.mcap", "step_0001.mcap", "bf05_seed001.mcap"] {
            assert_eq!(
                rotated_run_files(&dir.join(single)).unwrap(),
                [dir.join(single)]
            );
        }
        std::fs::remove_file(dir.join("sim_20261222T100000Z_001.mcap")).unwrap();
        let e = rotated_run_files(&dir.join("sim_20261222T100000Z_002.mcap"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("sim_20261222T100000Z_001.mcap of this rotated run is missing"),
            "{e}"
        );
    }
}
