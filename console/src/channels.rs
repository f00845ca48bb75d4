//! The set's topics as Foxglove channels: the recordings' JSON encoding and JSON Schemas (one
//! encoding for files and the live view), and what the viewer draws derived from them as the
//! recorder derives it (`recorder::views`: transforms, scene, station-keeping error, alarms).

use std::sync::Arc;

use foxglove::websocket::Parameter;
use foxglove::{ChannelBuilder, FoxgloveError, RawChannel, Schema};
use recorder::views::{SceneGeometry, View, ViewSink, Views};
use recorder::{MessageSink, Recordable};
use shared_types::{
    parameter_change_op, read_fixed_str, ControllerTelemetry, ParameterChange, VesselState,
};

fn open_channel(
    topic: &str,
    message_encoding: &str,
    schema: Schema,
) -> Result<Arc<RawChannel>, FoxgloveError> {
    ChannelBuilder::new(topic)
        .message_encoding(message_encoding)
        .schema(schema)
        .build_raw()
}

/// The channels opened so far, by topic.
struct Channels {
    open: Vec<(&'static str, Arc<RawChannel>)>,
    forwarded: u64,
}

impl Channels {
    /// The channel of `topic`, opened with its schema at first use.
    fn channel(
        &mut self,
        topic: &'static str,
        message_encoding: &str,
        schema: impl FnOnce() -> Schema,
    ) -> Result<Arc<RawChannel>, FoxgloveError> {
        if let Some((_, c)) = self.open.iter().find(|(t, _)| *t == topic) {
            return Ok(c.clone());
        }
        let c = open_channel(topic, message_encoding, schema())?;
        self.open.push((topic, c.clone()));
        Ok(c)
    }
}

impl ViewSink for Channels {
    type Error = FoxgloveError;
    fn wants(&mut self, view: View) -> bool {
        self.channel(view.topic(), view.message_encoding(), || view.schema())
            .map(|c| c.has_sinks())
            .unwrap_or(false)
    }
    fn view(&mut self, view: View, _log_time_ns: u64, data: &[u8]) -> Result<(), FoxgloveError> {
        let c = self.channel(view.topic(), view.message_encoding(), || view.schema())?;
        c.log(data);
        self.forwarded += 1;
        Ok(())
    }
}

/// Forwards every drained message to its channel (opened at its first message); a channel no
/// viewer subscribes to costs no encoding.
pub struct FoxgloveSink {
    channels: Channels,
    views: Views,
    text: String,
    telemetry: Option<ControllerTelemetry>,
    /// Parameters the controller changed since the last [`FoxgloveSink::take_parameter_changes`]
    /// (from any client: the console, the CLI, a script).
    parameter_changes: Vec<Parameter>,
    vessel_time_s: f64,
}

impl FoxgloveSink {
    /// A sink whose scene draws `geometry`.
    pub fn new(geometry: SceneGeometry) -> Self {
        Self {
            channels: Channels {
                open: Vec::with_capacity(16),
                forwarded: 0,
            },
            views: Views::new(Some(geometry)),
            text: String::with_capacity(4096),
            telemetry: None,
            parameter_changes: Vec::with_capacity(16),
            vessel_time_s: 0.0,
        }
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
        self.channels.forwarded
    }
}

impl MessageSink for FoxgloveSink {
    type Error = FoxgloveError;

    fn message<T: Recordable>(&mut self, m: &T) -> Result<(), FoxgloveError> {
        let c = self.channels.channel(T::TOPIC, "json", || {
            Schema::new(
                T::SCHEMA,
                "jsonschema",
                T::json_schema().to_string().into_bytes(),
            )
        })?;
        if c.has_sinks() {
            self.text.clear();
            m.to_json(&mut self.text);
            c.log(self.text.as_bytes());
            self.channels.forwarded += 1;
        }
        self.views
            .observe(m, shared_types::time::unix_time_ns(), &mut self.channels)?;
        let any = m as &dyn std::any::Any;
        if let Some(s) = any.downcast_ref::<VesselState>() {
            self.vessel_time_s = s.header.vessel_time_s;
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
