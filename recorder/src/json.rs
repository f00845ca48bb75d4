//! Each recorded message type, declared once with its fields and units: from that declaration
//! come its JSON encoding, its JSON Schema (what Foxglove, Lichtblick and the Python `mcap`
//! tooling decode with), its decoding, and its CSV columns.
//!
//! JSON has no NaN or infinity: a non-finite number is written `null` and read back as NaN
//! (a lost pose is NaN in the gateway's state, and must survive the recording as "not a number").

use std::fmt::Write;

use serde_json::{json, Map, Value};

use crate::error::DecodeError;
use crate::reader::Recording;
use shared_types::{
    ControllerCycleInputs, ControllerTelemetry, EnvironmentTruth, LoopHealth, MessageHeader,
    ParameterChange, Setpoint, StateEstimate, ThrustCommand, ThrusterFeedback, VesselState,
};

/// A value inside a message: a number, a fixed array of them, a name, or a nested object.
pub(crate) trait Field: Sized {
    fn write_json(&self, out: &mut String);
    fn read_json(v: &Value) -> Result<Self, DecodeError>;
    /// The value as writing and reading it back gives it (`read_json` of `write_json`).
    fn read_back(&self) -> Self;
    fn schema(unit: &str) -> Value;
    /// CSV column names (with units) of a field called `name`.
    fn columns(name: &str, unit: &str, out: &mut Vec<String>);
    fn cells(&self, out: &mut Vec<String>);
}

fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

impl Field for f64 {
    fn write_json(&self, out: &mut String) {
        if self.is_finite() {
            // `{:?}` is the shortest text that reads back to the same bits (`0.1`, `1e-7`).
            let _ = write!(out, "{self:?}");
        } else {
            out.push_str("null");
        }
    }
    fn read_json(v: &Value) -> Result<Self, DecodeError> {
        match v {
            Value::Null => Ok(f64::NAN),
            Value::Number(n) => n
                .as_f64()
                .ok_or_else(|| DecodeError::wrong_type("a number", v)),
            other => Err(DecodeError::wrong_type("a number", other)),
        }
    }
    fn read_back(&self) -> Self {
        if self.is_finite() {
            *self
        } else {
            f64::NAN
        }
    }
    fn schema(unit: &str) -> Value {
        json!({"type": ["number", "null"], "description": describe_unit(unit)})
    }
    fn columns(name: &str, unit: &str, out: &mut Vec<String>) {
        out.push(with_unit(name, unit));
    }
    fn cells(&self, out: &mut Vec<String>) {
        // NaN, inf and -inf as pandas and MATLAB read them.
        out.push(format!("{self:?}"));
    }
}

fn describe_unit(unit: &str) -> String {
    if unit.is_empty() {
        "(no unit); null = not a number".into()
    } else {
        format!("unit: {unit}; null = not a number")
    }
}

macro_rules! integer_field {
    ($($t:ty),*) => {$(
        impl Field for $t {
            fn write_json(&self, out: &mut String) {
                let _ = write!(out, "{self}");
            }
            fn read_json(v: &Value) -> Result<Self, DecodeError> {
                v.as_u64()
                    .and_then(|n| <$t>::try_from(n).ok())
                    .ok_or_else(|| DecodeError::wrong_type(format!("an unsigned {}-bit integer", <$t>::BITS), v))
            }
            fn read_back(&self) -> Self {
                *self
            }
            fn schema(unit: &str) -> Value {
                json!({"type": "integer", "minimum": 0, "description": if unit.is_empty() { String::new() } else { format!("unit: {unit}") }})
            }
            fn columns(name: &str, unit: &str, out: &mut Vec<String>) {
                out.push(with_unit(name, unit));
            }
            fn cells(&self, out: &mut Vec<String>) {
                out.push(self.to_string());
            }
        }
    )*};
}
integer_field!(u32, u64);

/// Units of an array's elements: one for all, or one per element separated by commas.
fn element_unit(unit: &str, i: usize) -> &str {
    let parts: Vec<&str> = unit.split(',').map(str::trim).collect();
    if parts.len() > 1 {
        parts.get(i).copied().unwrap_or("")
    } else {
        unit
    }
}

impl<T: Field, const N: usize> Field for [T; N] {
    fn write_json(&self, out: &mut String) {
        out.push('[');
        for (i, x) in self.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            x.write_json(out);
        }
        out.push(']');
    }
    fn read_json(v: &Value) -> Result<Self, DecodeError> {
        let a = v
            .as_array()
            .ok_or_else(|| DecodeError::wrong_type(format!("an array of {N}"), v))?;
        if a.len() != N {
            return Err(DecodeError::Length {
                want: N,
                got: a.len(),
            });
        }
        let items: Result<Vec<T>, DecodeError> = a.iter().map(T::read_json).collect();
        let items = items?;
        let got = items.len();
        items
            .try_into()
            .map_err(|_| DecodeError::Length { want: N, got })
    }
    fn read_back(&self) -> Self {
        std::array::from_fn(|i| self[i].read_back())
    }
    fn schema(unit: &str) -> Value {
        json!({
            "type": "array", "minItems": N, "maxItems": N,
            "items": T::schema(element_unit(unit, 0)),
            "description": if unit.is_empty() { String::new() } else { format!("units: {unit}") },
        })
    }
    fn columns(name: &str, unit: &str, out: &mut Vec<String>) {
        for i in 0..N {
            T::columns(&format!("{name}[{i}]"), element_unit(unit, i), out);
        }
    }
    fn cells(&self, out: &mut Vec<String>) {
        for x in self {
            x.cells(out);
        }
    }
}

/// A name: NUL-padded bytes in shared memory, a string in the recording.
impl<const N: usize> Field for [u8; N] {
    fn write_json(&self, out: &mut String) {
        let end = self.iter().position(|&b| b == 0).unwrap_or(N);
        let text = String::from_utf8_lossy(&self[..end]);
        out.push_str(&Value::String(text.into_owned()).to_string());
    }
    fn read_json(v: &Value) -> Result<Self, DecodeError> {
        let s = v
            .as_str()
            .ok_or_else(|| DecodeError::wrong_type("a string", v))?;
        let mut b = [0u8; N];
        let n = s.len().min(N);
        b[..n].copy_from_slice(&s.as_bytes()[..n]);
        Ok(b)
    }
    fn read_back(&self) -> Self {
        // Names are rare (parameter changes): the exact round trip through the text.
        let mut text = String::new();
        self.write_json(&mut text);
        serde_json::from_str::<Value>(&text)
            .ok()
            .and_then(|v| Self::read_json(&v).ok())
            .unwrap_or([0; N])
    }
    fn schema(_unit: &str) -> Value {
        json!({"type": "string", "maxLength": N})
    }
    fn columns(name: &str, _unit: &str, out: &mut Vec<String>) {
        out.push(name.to_string());
    }
    fn cells(&self, out: &mut Vec<String>) {
        let mut s = String::new();
        self.write_json(&mut s);
        out.push(s);
    }
}

/// A message type that is recorded: its topic, its schema name, and its fields.
pub trait Recordable: shared_types::ipc::Stamped + Copy + Default + 'static {
    /// Channel topic in the recording (the shared-memory service name without `holdfast/`).
    const TOPIC: &'static str;
    /// Schema name, stable across versions: `holdfast.<Type>`.
    const SCHEMA: &'static str;
    /// Appends the message as one JSON object.
    fn to_json(&self, out: &mut String);
    fn from_json(v: &Value) -> Result<Self, DecodeError>;
    /// Its JSON Schema (draft 2020-12).
    fn json_schema() -> Value;
    /// CSV header cells, with units.
    fn csv_columns() -> Vec<String>;
    fn csv_cells(&self, out: &mut Vec<String>);
    /// This topic's messages in a recording read back.
    fn messages_in(r: &mut Recording) -> &mut Vec<Self>;
    /// The message as recording and reading it back gives it.
    fn as_read_back(&self) -> Self;
}

macro_rules! object {
    ($t:ty, $schema:literal, { $($f:ident : $unit:literal),* $(,)? }) => {
        impl Field for $t {
            fn write_json(&self, out: &mut String) {
                out.push('{');
                let mut first = true;
                $(
                    if !first { out.push(','); }
                    first = false;
                    out.push_str(concat!("\"", stringify!($f), "\":"));
                    self.$f.write_json(out);
                )*
                let _ = first;
                out.push('}');
            }
            fn read_json(v: &Value) -> Result<Self, DecodeError> {
                let o = v.as_object().ok_or_else(|| DecodeError::wrong_type("an object", v).at($schema))?;
                let mut m = <$t>::default();
                $(
                    let x = o.get(stringify!($f)).ok_or_else(|| DecodeError::MissingField(stringify!($f)).at($schema))?;
                    m.$f = Field::read_json(x).map_err(|e| e.at(format!("{}.{}", $schema, stringify!($f))))?;
                )*
                Ok(m)
            }
            fn read_back(&self) -> Self {
                let mut m = <$t>::default();
                $( m.$f = self.$f.read_back(); )*
                m
            }
            fn schema(_unit: &str) -> Value {
                let mut props = Map::new();
                $( props.insert(stringify!($f).into(), field_schema(&m_default::<$t>().$f, $unit)); )*
                json!({
                    "title": $schema,
                    "type": "object",
                    "properties": props,
                    "required": [$(stringify!($f)),*],
                })
            }
            fn columns(name: &str, _unit: &str, out: &mut Vec<String>) {
                let prefix = if name.is_empty() { String::new() } else { format!("{name}.") };
                $( column_of(&m_default::<$t>().$f, &format!("{prefix}{}", stringify!($f)), $unit, out); )*
            }
            fn cells(&self, out: &mut Vec<String>) {
                $( self.$f.cells(out); )*
            }
        }
    };
}

fn m_default<T: Default>() -> T {
    T::default()
}
fn field_schema<F: Field>(_: &F, unit: &str) -> Value {
    F::schema(unit)
}
fn column_of<F: Field>(_: &F, name: &str, unit: &str, out: &mut Vec<String>) {
    F::columns(name, unit, out)
}

macro_rules! recordable {
    ($t:ty, $kept:ident, $topic:literal, $schema:literal, { $($f:ident : $unit:literal),* $(,)? }) => {
        object!($t, $schema, { $($f: $unit),* });
        impl Recordable for $t {
            const TOPIC: &'static str = $topic;
            const SCHEMA: &'static str = $schema;
            fn to_json(&self, out: &mut String) {
                self.write_json(out)
            }
            fn from_json(v: &Value) -> Result<Self, DecodeError> {
                Self::read_json(v)
            }
            fn json_schema() -> Value {
                let mut s = Self::schema("");
                s["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
                s
            }
            fn csv_columns() -> Vec<String> {
                let mut out = Vec::new();
                Self::columns("", "", &mut out);
                out
            }
            fn csv_cells(&self, out: &mut Vec<String>) {
                self.cells(out)
            }
            fn messages_in(r: &mut Recording) -> &mut Vec<Self> {
                &mut r.$kept
            }
            fn as_read_back(&self) -> Self {
                self.read_back()
            }
        }
    };
}

object!(MessageHeader, "holdfast.MessageHeader", {
    seq: "",
    vessel_time_s: "s (vessel time)",
    host_time_ns: "ns (host monotonic clock)",
    source_time_ns: "ns (host monotonic clock) of the measurement it derives from",
});

recordable!(VesselState, states, "vessel_state", "holdfast.VesselState", {
    header: "",
    eta: "m, m, m, rad, rad, rad",
    nu: "m/s, m/s, m/s, rad/s, rad/s, rad/s",
    validity: "bit set",
    source: "",
});
recordable!(ThrustCommand, commands, "thrust_command", "holdfast.ThrustCommand", {
    header: "",
    controller_cycle: "",
    thruster_count: "",
    flags: "bit set",
    thrust_n: "N",
    azimuth_rad: "rad",
});
recordable!(ThrusterFeedback, feedback, "thruster_feedback", "holdfast.ThrusterFeedback", {
    header: "",
    thruster_count: "",
    flags: "bit set",
    commanded_thrust_n: "N",
    commanded_azimuth_rad: "rad",
    thrust_n: "N",
    azimuth_rad: "rad",
    rpm: "rpm",
    command_host_ns: "ns (host monotonic clock)",
    written_ns: "ns (host monotonic clock)",
});
recordable!(Setpoint, setpoints, "setpoint", "holdfast.Setpoint", {
    header: "",
    x_m: "m",
    y_m: "m",
    psi_rad: "rad",
    mode: "",
});
recordable!(ControllerTelemetry, telemetry, "controller_telemetry", "holdfast.ControllerTelemetry", {
    header: "",
    cycle: "",
    eta_desired: "m, m, rad",
    eta_desired_rate: "m/s, m/s, rad/s",
    tau_demanded: "N, N, N·m",
    tau_achieved: "N, N, N·m",
    allocation_slack: "N, N, N·m",
    allocation_status: "",
    allocation_iterations: "",
    compute_time_ns: "ns",
    wake_lateness_ns: "ns",
    deadline_misses: "",
    reference_filter: "",
    motion_controller: "",
    allocator: "",
    alarms: "bit set",
    parameter_revision: "",
    setpoint: "m, m, rad",
    mode: "",
    state_fresh: "",
    state_age_s: "s",
    estimator: "",
    input_state: "",
    rejected_setpoints: "",
    last_setpoint_refusal: "",
    alarm_latched_at_s: "s (vessel time)",
    stage_ns: "ns (wall): receive, estimate, control, allocation, publish, parameters",
});
recordable!(StateEstimate, estimates, "state_estimate", "holdfast.StateEstimate", {
    header: "",
    cycle: "",
    eta: "m, m, rad",
    nu: "m/s, m/s, rad/s",
    bias: "N, N, N·m",
    wave: "m, m, rad",
    innovation: "m, m, rad",
    wave_omega_rad_s: "rad/s",
    force_input: "N, N, N·m",
    estimator: "",
    input_state: "",
});
recordable!(EnvironmentTruth, environment, "environment_truth", "holdfast.EnvironmentTruth", {
    header: "",
    wave_hs_m: "m",
    wave_tp_s: "s",
    wave_direction_rad: "rad",
    wind_speed_m_s: "m/s",
    wind_direction_rad: "rad",
    current_speed_m_s: "m/s",
    current_direction_rad: "rad",
    tau_wave_first_order: "N, N, N, N·m, N·m, N·m",
    tau_wave_drift: "N, N, N, N·m, N·m, N·m",
    tau_wind: "N, N, N, N·m, N·m, N·m",
    tau_current: "N, N, N, N·m, N·m, N·m",
});
recordable!(LoopHealth, loop_health, "loop_health", "holdfast.LoopHealth", {
    header: "",
    name: "",
    period_ns: "ns",
    cycles: "",
    deadline_misses: "",
    skipped_cycles: "",
    lateness_p50_ns: "ns",
    lateness_p99_ns: "ns",
    lateness_max_ns: "ns",
    compute_p50_ns: "ns",
    compute_p99_ns: "ns",
    compute_max_ns: "ns",
    cycle_allocations: "",
});
recordable!(ControllerCycleInputs, cycle_inputs, "controller_cycle_inputs", "holdfast.ControllerCycleInputs", {
    header: "",
    cycle: "",
    now_ns: "ns (host monotonic clock)",
    setpoint_seq: "",
    feedback_seq: "",
    wind_seq: "",
    state_seq: "",
    parameter_changes: "",
});
recordable!(ParameterChange, parameter_changes, "parameter_change", "holdfast.ParameterChange", {
    header: "",
    cycle: "",
    revision: "",
    op: "",
    value: "",
    name: "",
    text: "",
});
