//! Reading a recording back: every channel decoded through its JSON Schema's type, the one
//! decoder path of the report, replay and export. Sequence numbers are checked per channel.

use std::collections::BTreeMap;
use std::path::Path;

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
