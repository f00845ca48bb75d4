//! The set's topics as Foxglove channels: the recordings' JSON encoding and JSON Schemas (one
//! encoding for files and the live view), the pose also on `tf`.

use std::sync::Arc;

use foxglove::websocket::Parameter;
use foxglove::{ChannelBuilder, FoxgloveError, RawChannel, Schema};
use recorder::{frame_transform, MessageSink, Recordable};
use shared_types::{
    parameter_change_op, read_fixed_str, ControllerTelemetry, ParameterChange, VesselState,
};

fn open_channel(
    topic: &str,
    schema_name: &str,
    schema: String,
) -> Result<Arc<RawChannel>, FoxgloveError> {
    ChannelBuilder::new(topic)
        .message_encoding("json")
        .schema(Schema::new(schema_name, "jsonschema", schema.into_bytes()))
        .build_raw()
}

/// Topic of the station-keeping error the console derives for plots.
pub const STATION_KEEPING_TOPIC: &str = "station_keeping_error";
/// Its JSON Schema.
pub const STATION_KEEPING_SCHEMA: &str = r#"{"title":"holdfast.StationKeepingError","type":"object","description":"the vessel's pose against the controller's setpoint, derived by the console at each state","properties":{"vessel_time_s":{"type":"number","description":"s (vessel time)"},"north_error_m":{"type":"number","description":"m, north position minus setpoint"},"east_error_m":{"type":"number","description":"m, east position minus setpoint"},"offset_m":{"type":"number","description":"m, horizontal distance to the setpoint"},"heading_error_deg":{"type":"number","description":"deg, heading minus setpoint heading, within ±180"}}}"#;

/// Forwards every drained message to its channel (opened at its first message); a channel no
/// viewer subscribes to costs no encoding.
pub struct FoxgloveSink {
    channels: Vec<(&'static str, Arc<RawChannel>)>,
    text: String,
    telemetry: Option<ControllerTelemetry>,
    /// Parameters the controller changed since the last [`FoxgloveSink::take_parameter_changes`]
    /// (from any client: the console, the CLI, a script).
    parameter_changes: Vec<Parameter>,
    vessel_time_s: f64,
    forwarded: u64,
}

impl FoxgloveSink {
    pub fn new() -> Self {
        Self {
            channels: Vec::with_capacity(16),
            text: String::with_capacity(4096),
            telemetry: None,
            parameter_changes: Vec::with_capacity(16),
            vessel_time_s: 0.0,
            forwarded: 0,
        }
    }

    /// The channel of `topic`, opened with its schema at first use.
    fn channel(
        &mut self,
        topic: &'static str,
        schema_name: &str,
        schema: impl FnOnce() -> String,
    ) -> Result<Arc<RawChannel>, FoxgloveError> {
        if let Some((_, c)) = self.channels.iter().find(|(t, _)| *t == topic) {
            return Ok(c.clone());
        }
        let c = open_channel(topic, schema_name, schema())?;
        self.channels.push((topic, c.clone()));
        Ok(c)
    }

    fn transform(&mut self, s: &VesselState) -> Result<(), FoxgloveError> {
        if !frame_transform::has_pose(s) {
            return Ok(());
        }
        let tf = self.channel(frame_transform::TOPIC, frame_transform::SCHEMA, || {
            frame_transform::json_schema().to_string()
        })?;
        if tf.has_sinks() {
            self.text.clear();
            frame_transform::write_json(s, shared_types::time::unix_time_ns(), &mut self.text);
            tf.log(self.text.as_bytes());
            self.forwarded += 1;
        }
        Ok(())
    }

    /// The pose of `s` against the newest setpoint (none before the first telemetry, or for a
    /// lost pose).
    fn station_keeping(&mut self, s: &VesselState) -> Result<(), FoxgloveError> {
        let Some(t) = self.telemetry else {
            return Ok(());
        };
        if !frame_transform::has_pose(s) {
            return Ok(());
        }
        let c = self.channel(
            STATION_KEEPING_TOPIC,
            "holdfast.StationKeepingError",
            || STATION_KEEPING_SCHEMA.into(),
        )?;
        if c.has_sinks() {
            let (dn, de) = (s.eta[0] - t.setpoint[0], s.eta[1] - t.setpoint[1]);
            let dpsi = shared_types::frames::angle_difference(s.eta[5], t.setpoint[2]);
            self.text.clear();
            use std::fmt::Write;
            let _ = write!(
                self.text,
                "{{\"vessel_time_s\":{:?},\"north_error_m\":{dn:?},\"east_error_m\":{de:?},\"offset_m\":{:?},\"heading_error_deg\":{:?}}}",
                s.header.vessel_time_s,
                dn.hypot(de),
                dpsi.to_degrees()
            );
            c.log(self.text.as_bytes());
            self.forwarded += 1;
        }
        Ok(())
    }

    /// The parameters changed since the last call, as the viewer's parameter type.
    pub fn take_parameter_changes(&mut self) -> Vec<Parameter> {
        std::mem::take(&mut self.parameter_changes)
    }

    /// The newest controller telemetry seen.
    pub fn latest_telemetry(&self) -> Option<&ControllerTelemetry> {
        self.telemetry.as_ref()
    }

    /// The newest vessel time seen (for the console's loop health).
    pub fn vessel_time_s(&self) -> f64 {
        self.vessel_time_s
    }

    /// Messages sent to at least one viewer.
    pub fn forwarded(&self) -> u64 {
        self.forwarded
    }
}

impl MessageSink for FoxgloveSink {
    type Error = FoxgloveError;

    fn message<T: Recordable>(&mut self, m: &T) -> Result<(), FoxgloveError> {
        let c = self.channel(T::TOPIC, T::SCHEMA, || T::json_schema().to_string())?;
        if c.has_sinks() {
            self.text.clear();
            m.to_json(&mut self.text);
            c.log(self.text.as_bytes());
            self.forwarded += 1;
        }
        let any = m as &dyn std::any::Any;
        if let Some(s) = any.downcast_ref::<VesselState>() {
            self.vessel_time_s = s.header.vessel_time_s;
            self.transform(s)?;
            self.station_keeping(s)?;
        } else if let Some(t) = any.downcast_ref::<ControllerTelemetry>() {
            self.telemetry = Some(*t);
        } else if let Some(c) = any.downcast_ref::<ParameterChange>() {
            if c.op == parameter_change_op::SET {
                let (name, choice) = (read_fixed_str(&c.name), read_fixed_str(&c.text));
                self.parameter_changes.push(if choice.is_empty() {
                    Parameter::float64(name, c.value)
                } else {
                    Parameter::string(name, choice)
                });
            }
        }
        Ok(())
    }
}
