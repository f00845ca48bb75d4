//! Each recorded message type, declared once with its fields and units: from that declaration
//! come its JSON encoding, its JSON Schema (what Foxglove, Lichtblick and the Python `mcap`
//! tooling decode with), its decoding, and its CSV columns.
//!
//! JSON has no NaN or infinity: a non-finite number is written `null` and read back as NaN
//! (a lost pose is NaN in the gateway's state, and must survive the recording as "not a number").
//! The schemas still declare such a field `"type": "number"`: the viewers' parsers (Lichtblick's
//! and Foxglove's) accept one type string per field and drop a channel that has a list, and they
//! plot a `null` as a gap. Each number's description says so.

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
            write_shortest(*self, out);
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
        json!({"type": "number", "description": describe_unit(unit)})
    }
    fn columns(name: &str, unit: &str, out: &mut Vec<String>) {
        out.push(with_unit(name, unit));
    }
    fn cells(&self, out: &mut Vec<String>) {
        // NaN, inf and -inf as pandas and MATLAB read them.
        out.push(format!("{self:?}"));
    }
}

/// Writes finite `x` as `{x:?}` does — the shortest text that reads back to the same bits
/// (`0.1`, `1e-7`, `1.5e16`) — about three times faster: the digits from `zmij`, laid out as
/// Rust's `Debug` lays them out. The two pick different digits only when two shortest texts
/// are equally close (a tie: Rust rounds half up, `zmij` half to even); a tie needs the exact
/// value to end within 18 significant digits, and such values go through `{x:?}` itself. A
/// test checks the two agree on millions of values.
fn write_shortest(x: f64, out: &mut String) {
    if has_short_exact_value(x) {
        let _ = write!(out, "{x:?}");
        return;
    }
    let mut buf = zmij::Buffer::new();
    let text = buf.format_finite(x);
    let a = x.abs();
    // `Debug` writes plain decimals from 1e-4 up to 1e16, exponents outside.
    if (1e-4..1e16).contains(&a) {
        out.push_str(text);
        return;
    }
    let (negative, body) = match text.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, text),
    };
    // Significant digits and the decimal exponent of the first.
    let mut digits = [0u8; 24];
    let mut n = 0;
    let mut exponent: i32;
    let (mantissa, written_exp) = match body.split_once('e') {
        Some((m, e)) => (m, e.trim_start_matches('+').parse::<i32>().unwrap_or(0)),
        None => (body, 0),
    };
    let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let mut leading = true;
    let mut first_at: i32 = 0;
    for (i, c) in int_part.bytes().chain(frac_part.bytes()).enumerate() {
        if leading && c == b'0' {
            continue;
        }
        if leading {
            first_at = i as i32;
            leading = false;
        }
        if n < digits.len() {
            digits[n] = c;
            n += 1;
        }
    }
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    exponent = written_exp + int_part.len() as i32 - 1 - first_at;
    if n == 0 {
        // Cannot happen for a non-zero finite value; `Debug` is always right.
        let _ = write!(out, "{x:?}");
        return;
    }
    if negative {
        out.push('-');
    }
    out.push(digits[0] as char);
    if n > 1 {
        out.push('.');
        for &d in &digits[1..n] {
            out.push(d as char);
        }
    }
    out.push('e');
    if exponent < 0 {
        out.push('-');
        exponent = -exponent;
    }
    let _ = write!(out, "{exponent}");
}

/// Whether `x`'s exact decimal value has at most 18 significant digits (zero, integers, short
/// binary fractions such as 0.25): only then can two shortest texts tie.
fn has_short_exact_value(x: f64) -> bool {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    if biased == 0 && fraction == 0 {
        return true;
    }
    // x = ±m · 2^e with m odd.
    let (mut m, mut e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    if e >= 0 {
        return true;
    }
    // m · 2^e = m · 5^k / 10^k with k = −e: its significant digits are those of m · 5^k.
    let k = (-e) as u32;
    k <= 27 && u128::from(m) * 5u128.pow(k) < 1_000_000_000_000_000_000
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

#[cfg(test)]
mod tests {
    use super::write_shortest;
    use shared_types::rng::SplitMix64;

    #[test]
    fn shortest_text_is_exactly_what_debug_writes() {
        let mut rng = SplitMix64::new(42);
        let mut next = || {
            ((rng.uniform() * 2f64.powi(32)) as u64) << 32 | (rng.uniform() * 2f64.powi(32)) as u64
        };
        let mut text = String::new();
        let specials = [
            0.0,
            -0.0,
            1.0,
            0.1,
            1e-4,
            9.999e-5,
            1e-5,
            1e16,
            1.5e16,
            9.999999999999998e15,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            -f64::MAX,
            f64::from_bits(0x4306_85af_7923_07b2), // 792429773218038.25: a tie
            0.25,
            1e300,
            123456.789,
            -2.5e-7,
        ];
        let mut values: Vec<f64> = specials.to_vec();
        for k in 0..600_000u64 {
            let x = match k % 3 {
                0 => f64::from_bits(next()),
                1 => {
                    (f64::from_bits(next() >> 12 | 0x3ff0_0000_0000_0000) - 1.5)
                        * 10f64.powi((next() % 40) as i32 - 20)
                }
                _ => ((next() % 2_000_000) as f64 - 1e6) * 10f64.powi(-((next() % 9) as i32)),
            };
            if x.is_finite() {
                values.push(x);
            }
        }
        for x in values {
            text.clear();
            write_shortest(x, &mut text);
            assert_eq!(text, format!("{x:?}"), "bits {:#x}", x.to_bits());
        }
    }
}
