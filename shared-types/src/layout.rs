//! The wire contract described for other languages, and the bindings generated from it.
//!
//! Every message that crosses a process boundary ([`crate::messages`], used by a [`Topic`] or
//! an [`Rpc`] in [`crate::ipc`]) is described here once — Rust type name as iceoryx2 matches
//! it, size, alignment, each field's name, offset and C type — and so is every service: name,
//! payload types and the limits [`crate::ipc`] creates it with. From that,
//! [`python_module`] writes the ctypes module `python/holdfast/messages.py` and [`c_header`]
//! the C header `include/holdfast_messages.h`; both are committed and a test fails when they
//! differ from what the Rust definitions give (regenerate with [`REGENERATE`]).
//!
//! Sizes, offsets and constants come from the compiler (`size_of`, `offset_of!`, the
//! constants themselves), never retyped. The field lists are written once, in
//! [`messages`]'s macro, which also fails to compile when a struct gains a field its list
//! lacks. The services' limits are read back from services that [`crate::ipc`] itself
//! creates (on a throwaway prefix), so a foreign peer opens them exactly as Rust does and
//! either side may be the one that creates them.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicU32, Ordering};

use iceoryx2::prelude::*;

use crate::ipc::{self, IpcError, Rpc, Stamped, Topic};
use crate::messages::*;

/// The command that rewrites the generated files (run from the repository root).
pub const REGENERATE: &str = "cargo run -p shared-types --example gen_bindings";
/// Where the generated files live, relative to the repository root.
pub const PYTHON_MODULE_PATH: &str = "python/holdfast/messages.py";
pub const C_HEADER_PATH: &str = "include/holdfast_messages.h";

/// A C scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    F64,
    U64,
    U32,
    I32,
    U8,
}

impl Scalar {
    pub fn rust(self) -> &'static str {
        match self {
            Scalar::F64 => "f64",
            Scalar::U64 => "u64",
            Scalar::U32 => "u32",
            Scalar::I32 => "i32",
            Scalar::U8 => "u8",
        }
    }

    pub fn c(self) -> &'static str {
        match self {
            Scalar::F64 => "double",
            Scalar::U64 => "uint64_t",
            Scalar::U32 => "uint32_t",
            Scalar::I32 => "int32_t",
            Scalar::U8 => "uint8_t",
        }
    }

    pub fn ctypes(self) -> &'static str {
        match self {
            Scalar::F64 => "ctypes.c_double",
            Scalar::U64 => "ctypes.c_uint64",
            Scalar::U32 => "ctypes.c_uint32",
            Scalar::I32 => "ctypes.c_int32",
            Scalar::U8 => "ctypes.c_uint8",
        }
    }
}

/// The C type of a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    Scalar(Scalar),
    /// `[T; N]` of a scalar.
    Array(Scalar, usize),
    /// A described struct, by its short name (e.g. `MessageHeader`).
    Struct(&'static str),
}

impl FieldType {
    /// As Rust writes it: `f64`, `[u8; 64]`, `MessageHeader`.
    pub fn rust(self) -> String {
        match self {
            FieldType::Scalar(s) => s.rust().into(),
            FieldType::Array(s, n) => format!("[{}; {n}]", s.rust()),
            FieldType::Struct(name) => name.into(),
        }
    }
}

/// Types a described field may have.
pub trait CType {
    const TYPE: FieldType;
}

/// The scalars, alone or as array elements.
pub trait CScalar {
    const SCALAR: Scalar;
}

macro_rules! scalars {
    ($($t:ty => $s:ident),*) => {$(
        impl CScalar for $t {
            const SCALAR: Scalar = Scalar::$s;
        }
        impl CType for $t {
            const TYPE: FieldType = FieldType::Scalar(Scalar::$s);
        }
    )*};
}
scalars!(f64 => F64, u64 => U64, u32 => U32, i32 => I32, u8 => U8);

impl<T: CScalar, const N: usize> CType for [T; N] {
    const TYPE: FieldType = FieldType::Array(T::SCALAR, N);
}

/// A described message struct.
pub trait Described {
    /// The short name (`VesselState`).
    const NAME: &'static str;
}

/// One field of a struct as the compiler lays it out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldLayout {
    pub name: &'static str,
    pub offset: usize,
    pub size: usize,
    pub align: usize,
    pub ty: FieldType,
}

/// One `#[repr(C)]` message struct as the compiler lays it out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageLayout {
    /// The short name (`VesselState`).
    pub name: &'static str,
    /// The name iceoryx2 compares across processes: `ZeroCopySend::type_name()`, which is
    /// `core::any::type_name::<T>()` since no Holdfast type overrides it (checked against the
    /// services' own records by [`topics`]).
    pub type_name: &'static str,
    pub size: usize,
    pub align: usize,
    /// In declaration order, which `#[repr(C)]` makes offset order.
    pub fields: Vec<FieldLayout>,
}

fn field<T, F: CType>(name: &'static str, offset: usize, _: impl Fn(&T) -> &F) -> FieldLayout {
    FieldLayout {
        name,
        offset,
        size: size_of::<F>(),
        align: align_of::<F>(),
        ty: F::TYPE,
    }
}

macro_rules! describe {
    ($($t:ident { $($f:ident),* $(,)? })*) => {
        $(
            impl CType for $t {
                const TYPE: FieldType = FieldType::Struct(stringify!($t));
            }
            impl Described for $t {
                const NAME: &'static str = stringify!($t);
            }
        )*

        /// Every message struct, nested ones (`MessageHeader`) before their first use.
        pub fn messages() -> Vec<MessageLayout> {
            vec![$(MessageLayout {
                name: stringify!($t),
                type_name: core::any::type_name::<$t>(),
                size: size_of::<$t>(),
                align: align_of::<$t>(),
                fields: vec![$(field(stringify!($f), core::mem::offset_of!($t, $f), |m: &$t| &m.$f)),*],
            }),*]
        }

        /// Never called: a struct pattern without `..` must name every field, so a field added
        /// to a message but not to its list above is a compile error here.
        #[allow(dead_code)]
        fn every_field_is_listed() {
            $(let _ = |m: &$t| {
                let $t { $($f: _),* } = m;
            };)*
        }
    };
}

describe! {
    MessageHeader { seq, vessel_time_s, host_time_ns, source_time_ns }
    VesselState { header, eta, nu, validity, source }
    ThrustCommand { header, controller_cycle, thruster_count, flags, thrust_n, azimuth_rad }
    ThrusterFeedback {
        header, thruster_count, flags, commanded_thrust_n, commanded_azimuth_rad, thrust_n,
        azimuth_rad, rpm, command_host_ns, written_ns,
    }
    Setpoint { header, x_m, y_m, psi_rad, mode, _reserved }
    ControllerTelemetry {
        header, cycle, eta_desired, eta_desired_rate, tau_demanded, tau_achieved,
        allocation_slack, allocation_status, allocation_iterations, compute_time_ns,
        wake_lateness_ns, deadline_misses, reference_filter, motion_controller, allocator,
        alarms, parameter_revision, setpoint, mode, state_fresh, state_age_s, estimator,
        input_state, rejected_setpoints, last_setpoint_refusal, alarm_latched_at_s, stage_ns,
    }
    StateEstimate {
        header, cycle, eta, nu, bias, wave, innovation, wave_omega_rad_s, force_input,
        estimator, input_state,
    }
    EnvironmentTruth {
        header, wave_hs_m, wave_tp_s, wave_direction_rad, wind_speed_m_s, wind_direction_rad,
        current_speed_m_s, current_direction_rad, tau_wave_first_order, tau_wave_drift,
        tau_wind, tau_current,
    }
    ControllerCycleInputs {
        header, cycle, now_ns, setpoint_seq, feedback_seq, wind_seq, state_seq,
        parameter_changes, _reserved,
    }
    ParameterChange { header, cycle, revision, op, _reserved, value, name, text }
    LoopHealth {
        header, name, period_ns, cycles, deadline_misses, skipped_cycles, lateness_p50_ns,
        lateness_p99_ns, lateness_max_ns, compute_p50_ns, compute_p99_ns, compute_max_ns,
        cycle_allocations,
    }
    StageRequest {
        header, cycle, stage, thruster_count, vessel_time_s, step_s, budget_s, pose,
        estimate_valid, saturated, eta_hat, nu_hat, bias_hat, reference_position,
        reference_velocity, reference_acceleration, setpoint, inertia, demand, deselected,
        reserved, thrust_n, azimuth_rad, thrust_step_min_n, thrust_step_max_n,
        azimuth_step_min_rad, azimuth_step_max_rad, thruster_x_m, thruster_y_m, max_thrust_n,
    }
    StageReply { header, cycle, stage, thruster_count, tau, thrust_n, azimuth_rad }
    ParamRequest { op, index, value, name, text }
    ParamResponse {
        status, kind, count, index, revision, applied_cycle, value, min, max, name, text,
        detail,
    }
    ThrusterControlRequest { op, _reserved }
    ThrusterControlResponse {
        status, enable_requested, link_up, plc_status, feedback_cycles, detail,
    }
}

/// A publish-subscribe service and its paired `<name>/ready` event, with the settings
/// [`crate::ipc`] creates them with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicLayout {
    /// The constant in [`crate::ipc`] (`VESSEL_STATE`).
    pub constant: &'static str,
    pub name: &'static str,
    /// Short name of the payload struct.
    pub payload: &'static str,
    pub history: usize,
    pub buffer: usize,
    pub max_publishers: usize,
    pub max_subscribers: usize,
    pub max_nodes: usize,
    pub safe_overflow: bool,
    pub event: String,
    pub event_max_notifiers: usize,
    pub event_max_listeners: usize,
    pub event_max_nodes: usize,
}

/// A request-response service with the settings [`crate::ipc`] creates it with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RpcLayout {
    pub constant: &'static str,
    pub name: &'static str,
    pub request: &'static str,
    pub response: &'static str,
    pub max_clients: usize,
    pub max_servers: usize,
    pub max_nodes: usize,
    pub max_active_requests_per_client: usize,
}

/// What [`crate::ipc`] creates: its topics and request-response services.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Services {
    pub topics: Vec<TopicLayout>,
    pub rpcs: Vec<RpcLayout>,
}

fn service_name(name: &str) -> Result<ServiceName, IpcError> {
    ServiceName::new(name).map_err(|e| probe_error(name, e))
}

fn probe_error(target: &str, reason: impl std::fmt::Debug) -> IpcError {
    IpcError {
        action: "read back service settings",
        target: target.to_string(),
        reason: format!("{reason:?}"),
    }
}

fn check_type_name(
    service: &str,
    recorded: &iceoryx2::service::static_config::message_type_details::TypeDetail,
    expected: &str,
) -> Result<(), IpcError> {
    let recorded = recorded.type_name().to_string();
    if recorded != expected {
        return Err(probe_error(
            service,
            format!(
                "iceoryx2 records the payload as `{recorded}`, the description says `{expected}`"
            ),
        ));
    }
    Ok(())
}

fn read_topic<T>(
    node: &ipc::IpcNode,
    constant: &'static str,
    topic: &Topic<T>,
) -> Result<TopicLayout, IpcError>
where
    T: std::fmt::Debug + Copy + ZeroCopySend + Stamped + Described + 'static,
{
    // Created exactly as every Holdfast process creates it...
    let _subscriber = topic.subscriber(node)?;
    // ...and read back as any opener sees it.
    let data = node
        .service_builder(&service_name(topic.name)?)
        .publish_subscribe::<T>()
        .open()
        .map_err(|e| probe_error(topic.name, e))?;
    let event_name = format!("{}/ready", topic.name);
    let event = node
        .service_builder(&service_name(&event_name)?)
        .event()
        .open()
        .map_err(|e| probe_error(&event_name, e))?;
    let d = data.static_config();
    check_type_name(
        topic.name,
        &d.message_type_details().payload,
        core::any::type_name::<T>(),
    )?;
    let e = event.static_config();
    Ok(TopicLayout {
        constant,
        name: topic.name,
        payload: T::NAME,
        history: d.history_size(),
        buffer: d.subscriber_max_buffer_size(),
        max_publishers: d.max_publishers(),
        max_subscribers: d.max_subscribers(),
        max_nodes: d.max_nodes(),
        safe_overflow: d.has_safe_overflow(),
        event: event_name,
        event_max_notifiers: e.max_notifiers(),
        event_max_listeners: e.max_listeners(),
        event_max_nodes: e.max_nodes(),
    })
}

fn read_rpc<Req, Resp>(
    node: &ipc::IpcNode,
    constant: &'static str,
    rpc: &Rpc<Req, Resp>,
) -> Result<RpcLayout, IpcError>
where
    Req: std::fmt::Debug + Copy + Default + ZeroCopySend + Described + 'static,
    Resp: std::fmt::Debug + Copy + Default + ZeroCopySend + Described + 'static,
{
    let _client = rpc.client(node)?;
    let service = node
        .service_builder(&service_name(rpc.name)?)
        .request_response::<Req, Resp>()
        .open()
        .map_err(|e| probe_error(rpc.name, e))?;
    let c = service.static_config();
    check_type_name(
        rpc.name,
        &c.request_message_type_details().payload,
        core::any::type_name::<Req>(),
    )?;
    check_type_name(
        rpc.name,
        &c.response_message_type_details().payload,
        core::any::type_name::<Resp>(),
    )?;
    Ok(RpcLayout {
        constant,
        name: rpc.name,
        request: Req::NAME,
        response: Resp::NAME,
        max_clients: c.max_clients(),
        max_servers: c.max_servers(),
        max_nodes: c.max_nodes(),
        max_active_requests_per_client: c.max_active_requests_per_client(),
    })
}

macro_rules! services {
    (topics { $($t:ident),* $(,)? } rpcs { $($r:ident),* $(,)? }) => {
        /// The constants of [`crate::ipc`] this module describes (a test checks it names them all).
        pub const TOPIC_CONSTANTS: &[&str] = &[$(stringify!($t)),*];
        pub const RPC_CONSTANTS: &[&str] = &[$(stringify!($r)),*];

        fn read_services(node: &ipc::IpcNode) -> Result<Services, IpcError> {
            Ok(Services {
                topics: vec![$(read_topic(node, stringify!($t), &ipc::$t)?),*],
                rpcs: vec![$(read_rpc(node, stringify!($r), &ipc::$r)?),*],
            })
        }
    };
}

services! {
    topics {
        VESSEL_STATE, THRUST_COMMAND, THRUSTER_FEEDBACK, SETPOINT, SETPOINT_RECEIVED,
        CONTROLLER_TELEMETRY, STATE_ESTIMATE, ENVIRONMENT_TRUTH, LOOP_HEALTH,
        CONTROLLER_CYCLE_INPUTS, PARAMETER_CHANGE, MOTION_STAGE_REQUEST, MOTION_STAGE_REPLY,
        ALLOCATOR_STAGE_REQUEST, ALLOCATOR_STAGE_REPLY, BENCH_PING, BENCH_PONG,
    }
    rpcs { CONTROLLER_PARAMETERS, THRUSTER_CONTROL }
}

/// Every topic and request-response service of [`crate::ipc`], with the settings it creates
/// them with: created through [`crate::ipc`] on a throwaway prefix, read back from iceoryx2,
/// removed again. Needs what any Holdfast process needs (/dev/shm, /tmp/iceoryx2).
pub fn services() -> Result<Services, IpcError> {
    static N: AtomicU32 = AtomicU32::new(0);
    let prefix = format!(
        "hf_layout_{}_{}_",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    );
    let config = ipc::config_for_prefix(&prefix)?;
    let result = {
        let node = ipc::create_node("holdfast-layout", &config)?;
        read_services(&node)
    };
    ipc::remove_run_leftovers(&config)?;
    result
}

/// A group of `u32` constants (a Rust `mod` of consts, or an enum's raw values).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConstGroup {
    /// The Rust module (`validity`), or the enum's snake-case name (`setpoint_mode`).
    pub name: &'static str,
    /// Where the values come from (`shared_types::messages::validity`).
    pub source: &'static str,
    pub values: Vec<(&'static str, u32)>,
}

macro_rules! const_groups {
    (
        modules { $($m:ident { $($c:ident),* $(,)? })* }
        enums { $($g:ident = $e:ident { $($n:ident = $v:ident),* $(,)? })* }
    ) => {
        /// The constants foreign peers need: flag bits, raw enum values, operation codes.
        pub fn const_groups() -> Vec<ConstGroup> {
            vec![
                $(ConstGroup {
                    name: stringify!($m),
                    source: concat!("shared_types::messages::", stringify!($m)),
                    values: vec![$((stringify!($c), $m::$c)),*],
                },)*
                $(ConstGroup {
                    name: stringify!($g),
                    source: concat!("shared_types::messages::", stringify!($e)),
                    values: vec![$((stringify!($n), $e::$v as u32)),*],
                },)*
            ]
        }

        /// Never called: an enum variant missing from its group above is a compile error.
        #[allow(dead_code)]
        fn every_variant_is_listed() {
            $(let _ = |v: $e| match v {
                $($e::$v => {})*
            };)*
        }
    };
}

const_groups! {
    modules {
        validity { POSITION, ATTITUDE, VELOCITY, STALE, ALL }
        command_flags { HOLDING, RAMPING_DOWN, ALARM, DEAD_RECKONING }
        feedback_flags { ENABLED, WATCHDOG_TRIPPED, LINK_LOST, CLAMPED, THRUSTER_FAULT, PLC_STATUS_INCONSISTENT }
        external_stage { MOTION_CONTROLLER, ALLOCATOR }
        setpoint_refusal { NONE, MALFORMED, TOO_FAR, ABSURD_HEADING }
        parameter_change_op { SET, RESET_ALARMS }
        param_op { DESCRIBE, GET, SET, RESET_ALARMS }
        param_status { OK, REJECTED, UNKNOWN_NAME, BAD_REQUEST }
        param_kind { NUMBER, CHOICE }
        thruster_op { STATUS, ENABLE, DISABLE, RESET }
    }
    enums {
        setpoint_mode = SetpointMode { STANDBY = Standby, POSITION_HOLD = PositionHold }
        state_source = StateSource { UNKNOWN = Unknown, SIMULATOR = Simulator, BASIN = Basin }
        input_state = InputState {
            NO_STATE = NoState, MEASURED = Measured, DEAD_RECKONING = DeadReckoning,
            HOLDING = Holding, RAMPING_DOWN = RampingDown, STOPPED = Stopped,
        }
    }
}

/// Bit of thruster 0 in the per-thruster flag words (thruster i is this bit + i), from the
/// Rust functions themselves.
pub fn per_thruster_shift() -> u32 {
    let shift = command_flags::deselected(1).trailing_zeros();
    assert_eq!(feedback_flags::thruster_fault(0).trailing_zeros(), shift);
    shift
}

/// The size constants of [`crate::messages`].
pub fn size_constants() -> Vec<(&'static str, usize)> {
    vec![
        ("MAX_THRUSTERS", MAX_THRUSTERS),
        ("ALARM_SLOTS", ALARM_SLOTS),
        ("LOOP_NAME_LEN", LOOP_NAME_LEN),
        ("PARAM_NAME_LEN", PARAM_NAME_LEN),
        ("PARAM_TEXT_LEN", PARAM_TEXT_LEN),
    ]
}

/// `VesselState` → `VESSEL_STATE`.
fn upper_snake(name: &str) -> String {
    let mut out = String::new();
    for (i, ch) in name.chars().enumerate() {
        if ch.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(ch.to_ascii_uppercase());
    }
    out
}

fn py_str(s: &str) -> String {
    format!("{s:?}")
}

fn generated_note(comment: &str) -> String {
    format!(
        "{comment} GENERATED from the Rust definitions in shared-types (src/messages.rs, src/ipc.rs)\n\
         {comment} by src/layout.rs. Do not edit: change the Rust, then run\n\
         {comment}     {REGENERATE}\n\
         {comment} A test (external_bindings_are_generated_from_the_rust_definitions) fails until you do.\n"
    )
}

/// The Python module `holdfast/messages.py`: a `ctypes.Structure` per message, the topics and
/// services with their settings, and the constants. Imports nothing but `ctypes` and
/// `collections` (no iceoryx2), so it can be loaded anywhere.
///
/// Panics when the services cannot be read back ([`services`]).
pub fn python_module() -> String {
    let services = services().expect("reading back the services' settings");
    let messages = messages();
    let mut s = String::new();
    let w = &mut s;
    w.push_str(&generated_note("#"));
    w.push_str(
        "\"\"\"Holdfast's messages as ctypes structures, its services and its constants.\n\
         \n\
         Layouts are Rust's `#[repr(C)]` ones; ctypes aligns fields the same way (checked at\n\
         import against the sizes and offsets the Rust compiler gave). `type_name()` is the\n\
         name iceoryx2 compares across processes. Units and frames: see shared-types'\n\
         src/messages.rs, which documents every field.\n\
         \"\"\"\n\n\
         import collections\n\
         import ctypes\n\n",
    );
    writeln!(w, "PREFIX_ENV = {}", py_str(ipc::PREFIX_ENV)).unwrap();
    writeln!(w, "DEFAULT_PREFIX = {}", py_str(ipc::DEFAULT_PREFIX)).unwrap();
    for (name, value) in size_constants() {
        writeln!(w, "{name} = {value}").unwrap();
    }
    let stages: Vec<String> = CONTROLLER_STAGES.iter().map(|s| py_str(s)).collect();
    writeln!(w, "CONTROLLER_STAGES = ({},)", stages.join(", ")).unwrap();
    writeln!(
        w,
        "# Per-thruster flag words: thruster i is bit PER_THRUSTER_SHIFT + i.\n\
         PER_THRUSTER_SHIFT = {}\n",
        per_thruster_shift()
    )
    .unwrap();

    for g in const_groups() {
        writeln!(w, "\nclass {}:", g.name).unwrap();
        writeln!(w, "    \"\"\"Values of `{}`.\"\"\"\n", g.source).unwrap();
        for (n, v) in &g.values {
            writeln!(w, "    {n} = {v}").unwrap();
        }
        match g.name {
            "command_flags" => w.push_str(
                "\n    @staticmethod\n    def deselected(mask):\n        \
                 \"\"\"The flag bits saying the thrusters of `mask` (bit i = thruster i) are deselected.\"\"\"\n        \
                 return (mask & ((1 << MAX_THRUSTERS) - 1)) << PER_THRUSTER_SHIFT\n\n    \
                 @staticmethod\n    def deselected_thrusters(flags):\n        \
                 \"\"\"The deselected thrusters of `flags` as a mask.\"\"\"\n        \
                 return (flags >> PER_THRUSTER_SHIFT) & ((1 << MAX_THRUSTERS) - 1)\n",
            ),
            "feedback_flags" => w.push_str(
                "\n    @staticmethod\n    def thruster_fault(i):\n        \
                 \"\"\"The flag bit saying thruster i (from 0) has failed.\"\"\"\n        \
                 return 1 << (PER_THRUSTER_SHIFT + i)\n\n    \
                 @staticmethod\n    def faulted_thrusters(flags):\n        \
                 \"\"\"The failed thrusters of `flags` as a mask.\"\"\"\n        \
                 return (flags >> PER_THRUSTER_SHIFT) & ((1 << MAX_THRUSTERS) - 1)\n",
            ),
            "setpoint_refusal" => {
                w.push_str("\n    # Why, as `holdfast` says it.\n    TEXT = {\n");
                for (_, v) in &g.values {
                    writeln!(w, "        {v}: {},", py_str(setpoint_refusal::text(*v))).unwrap();
                }
                w.push_str("    }\n");
            }
            _ => {}
        }
        w.push('\n');
    }

    w.push_str(
        "\ndef read_fixed_str(buf):\n    \
         \"\"\"The text of a NUL-padded `ctypes.c_uint8` array (up to the first NUL).\"\"\"\n    \
         data = bytes(buf)\n    \
         end = data.find(0)\n    \
         return (data if end < 0 else data[:end]).decode(\"utf-8\", errors=\"replace\")\n\n\n\
         def write_fixed_str(buf, text):\n    \
         \"\"\"Stores `text` NUL-padded in a `ctypes.c_uint8` array, cut at a character boundary.\"\"\"\n    \
         data = text.encode(\"utf-8\")[: len(buf)]\n    \
         data = data.decode(\"utf-8\", errors=\"ignore\").encode(\"utf-8\")\n    \
         ctypes.memset(ctypes.addressof(buf), 0, len(buf))\n    \
         ctypes.memmove(ctypes.addressof(buf), data, len(data))\n\n\n\
         class _Message(ctypes.Structure):\n    \
         \"\"\"Base of the messages: readable repr and a dict view.\"\"\"\n\n    \
         def to_dict(self):\n        \
         out = {}\n        \
         for name, _ in self._fields_:\n            \
         value = getattr(self, name)\n            \
         if isinstance(value, _Message):\n                \
         value = value.to_dict()\n            \
         elif isinstance(value, ctypes.Array):\n                \
         value = list(value)\n            \
         out[name] = value\n        \
         return out\n\n    \
         def __repr__(self):\n        \
         return \"%s(%s)\" % (type(self).__name__, \", \".join(\"%s=%r\" % kv for kv in self.to_dict().items()))\n",
    );

    for m in &messages {
        writeln!(w, "\n\nclass {}(_Message):", m.name).unwrap();
        writeln!(
            w,
            "    \"\"\"`{}`: {} bytes, aligned to {}.\"\"\"\n",
            m.type_name, m.size, m.align
        )
        .unwrap();
        w.push_str("    _fields_ = [\n");
        for f in &m.fields {
            let ty = match f.ty {
                FieldType::Scalar(s) => s.ctypes().to_string(),
                FieldType::Array(s, n) => format!("{} * {n}", s.ctypes()),
                FieldType::Struct(name) => name.to_string(),
            };
            writeln!(w, "        ({}, {ty}),", py_str(f.name)).unwrap();
        }
        w.push_str("    ]\n\n    @staticmethod\n    def type_name():\n");
        writeln!(w, "        return {}", py_str(m.type_name)).unwrap();
    }

    w.push_str(
        "\n\n# The Rust compiler's layouts: name -> (size, alignment, ((field, offset), ...)).\n\
         RUST_LAYOUTS = {\n",
    );
    for m in &messages {
        let fields: Vec<String> = m
            .fields
            .iter()
            .map(|f| format!("({}, {})", py_str(f.name), f.offset))
            .collect();
        writeln!(
            w,
            "    {}: ({}, {}, ({},)),",
            py_str(m.name),
            m.size,
            m.align,
            fields.join(", ")
        )
        .unwrap();
    }
    w.push_str("}\n");
    let names: Vec<&str> = messages.iter().map(|m| m.name).collect();
    writeln!(w, "MESSAGES = (\n    {},\n)", names.join(",\n    ")).unwrap();
    w.push_str(
        "\n\ndef _check_layouts():\n    \
         for cls in MESSAGES:\n        \
         size, align, fields = RUST_LAYOUTS[cls.__name__]\n        \
         got = (ctypes.sizeof(cls), ctypes.alignment(cls), tuple((n, getattr(cls, n).offset) for n, _ in cls._fields_))\n        \
         if got != (size, align, fields):\n            \
         raise ImportError(\"holdfast.messages: ctypes lays out %s unlike Rust: %r != %r\" % (cls.__name__, got, (size, align, fields)))\n\n\n\
         _check_layouts()\n",
    );

    w.push_str(
        "\n\n# A publish-subscribe service and its paired wake-up event, with the settings Rust creates them\n\
         # with (open them with all of these, so that either side may be the one creating them).\n\
         Topic = collections.namedtuple(\n    \"Topic\",\n    \
         \"name payload history buffer max_publishers max_subscribers max_nodes safe_overflow \"\n    \
         \"event event_max_notifiers event_max_listeners event_max_nodes\",\n)\n\
         # A request-response service, likewise.\n\
         Rpc = collections.namedtuple(\n    \"Rpc\",\n    \
         \"name request response max_clients max_servers max_nodes max_active_requests_per_client\",\n)\n\n",
    );
    for t in &services.topics {
        writeln!(
            w,
            "{} = Topic(\n    name={},\n    payload={},\n    history={},\n    buffer={},\n    \
             max_publishers={},\n    max_subscribers={},\n    max_nodes={},\n    safe_overflow={},\n    \
             event={},\n    event_max_notifiers={},\n    event_max_listeners={},\n    event_max_nodes={},\n)",
            t.constant,
            py_str(t.name),
            t.payload,
            t.history,
            t.buffer,
            t.max_publishers,
            t.max_subscribers,
            t.max_nodes,
            if t.safe_overflow { "True" } else { "False" },
            py_str(&t.event),
            t.event_max_notifiers,
            t.event_max_listeners,
            t.event_max_nodes
        )
        .unwrap();
    }
    for r in &services.rpcs {
        writeln!(
            w,
            "{} = Rpc(\n    name={},\n    request={},\n    response={},\n    max_clients={},\n    \
             max_servers={},\n    max_nodes={},\n    max_active_requests_per_client={},\n)",
            r.constant,
            py_str(r.name),
            r.request,
            r.response,
            r.max_clients,
            r.max_servers,
            r.max_nodes,
            r.max_active_requests_per_client
        )
        .unwrap();
    }
    let topics: Vec<&str> = services.topics.iter().map(|t| t.constant).collect();
    let rpcs: Vec<&str> = services.rpcs.iter().map(|r| r.constant).collect();
    writeln!(w, "TOPICS = (\n    {},\n)", topics.join(",\n    ")).unwrap();
    writeln!(w, "RPCS = (\n    {},\n)", rpcs.join(",\n    ")).unwrap();
    s
}

/// The C header `holdfast_messages.h`: the same structs (`Holdfast` + the Rust name), with
/// `_Static_assert`s on every size, alignment and offset, and `#define`s for the services and
/// constants. C11 or C++11.
///
/// Panics when the services cannot be read back ([`services`]).
pub fn c_header() -> String {
    let services = services().expect("reading back the services' settings");
    let messages = messages();
    let mut s = String::new();
    let w = &mut s;
    w.push_str("/*\n");
    w.push_str(&generated_note(" *"));
    w.push_str(
        " *\n * Holdfast's messages as C structs (layout = Rust #[repr(C)], asserted below), its\n \
         * services with the settings Rust creates them with, and its constants. Units and frames:\n \
         * see shared-types/src/messages.rs. HOLDFAST_TYPE_NAME_* is the payload type name iceoryx2\n \
         * compares across processes.\n */\n\
         #ifndef HOLDFAST_MESSAGES_H\n#define HOLDFAST_MESSAGES_H\n\n\
         #include <stddef.h>\n#include <stdint.h>\n\n\
         #ifdef __cplusplus\n\
         #define HOLDFAST_STATIC_ASSERT(cond, msg) static_assert(cond, msg)\n\
         #define HOLDFAST_ALIGNOF(t) alignof(t)\n\
         extern \"C\" {\n\
         #else\n\
         #define HOLDFAST_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)\n\
         #define HOLDFAST_ALIGNOF(t) _Alignof(t)\n\
         #endif\n\n",
    );
    writeln!(w, "#define HOLDFAST_PREFIX_ENV {}", py_str(ipc::PREFIX_ENV)).unwrap();
    writeln!(
        w,
        "#define HOLDFAST_DEFAULT_PREFIX {}",
        py_str(ipc::DEFAULT_PREFIX)
    )
    .unwrap();
    for (name, value) in size_constants() {
        writeln!(w, "#define HOLDFAST_{name} {value}").unwrap();
    }
    writeln!(
        w,
        "/* Per-thruster flag words: thruster i is bit HOLDFAST_PER_THRUSTER_SHIFT + i. */\n\
         #define HOLDFAST_PER_THRUSTER_SHIFT {}",
        per_thruster_shift()
    )
    .unwrap();
    for g in const_groups() {
        writeln!(w, "\n/* {} */", g.source).unwrap();
        for (n, v) in &g.values {
            writeln!(
                w,
                "#define HOLDFAST_{}_{n} {v}u",
                g.name.to_ascii_uppercase()
            )
            .unwrap();
        }
    }

    for m in &messages {
        let c_name = format!("Holdfast{}", m.name);
        writeln!(
            w,
            "\n/* {}: {} bytes, aligned to {}. */\ntypedef struct {c_name} {{",
            m.type_name, m.size, m.align
        )
        .unwrap();
        for f in &m.fields {
            match f.ty {
                FieldType::Scalar(s) => writeln!(w, "    {} {};", s.c(), f.name),
                FieldType::Array(s, n) => writeln!(w, "    {} {}[{n}];", s.c(), f.name),
                FieldType::Struct(name) => writeln!(w, "    Holdfast{name} {};", f.name),
            }
            .unwrap();
        }
        writeln!(w, "}} {c_name};").unwrap();
        writeln!(
            w,
            "#define HOLDFAST_TYPE_NAME_{} {}",
            upper_snake(m.name),
            py_str(m.type_name)
        )
        .unwrap();
        writeln!(
            w,
            "HOLDFAST_STATIC_ASSERT(sizeof({c_name}) == {}, \"size of {} as in Rust\");",
            m.size, m.name
        )
        .unwrap();
        writeln!(
            w,
            "HOLDFAST_STATIC_ASSERT(HOLDFAST_ALIGNOF({c_name}) == {}, \"alignment of {} as in Rust\");",
            m.align, m.name
        )
        .unwrap();
        for f in &m.fields {
            writeln!(
                w,
                "HOLDFAST_STATIC_ASSERT(offsetof({c_name}, {}) == {}, \"offset of {}.{} as in Rust\");",
                f.name, f.offset, m.name, f.name
            )
            .unwrap();
        }
    }

    w.push_str(
        "\n/* Topics: publish-subscribe services, each with its wake-up event <name>/ready. */\n",
    );
    for t in &services.topics {
        let c = format!("HOLDFAST_TOPIC_{}", t.constant);
        writeln!(w, "#define {c} {}", py_str(t.name)).unwrap();
        writeln!(w, "#define {c}_PAYLOAD Holdfast{}", t.payload).unwrap();
        for (k, v) in [
            ("HISTORY", t.history),
            ("BUFFER", t.buffer),
            ("MAX_PUBLISHERS", t.max_publishers),
            ("MAX_SUBSCRIBERS", t.max_subscribers),
            ("MAX_NODES", t.max_nodes),
            ("SAFE_OVERFLOW", t.safe_overflow as usize),
        ] {
            writeln!(w, "#define {c}_{k} {v}").unwrap();
        }
        writeln!(w, "#define {c}_READY {}", py_str(&t.event)).unwrap();
        for (k, v) in [
            ("READY_MAX_NOTIFIERS", t.event_max_notifiers),
            ("READY_MAX_LISTENERS", t.event_max_listeners),
            ("READY_MAX_NODES", t.event_max_nodes),
        ] {
            writeln!(w, "#define {c}_{k} {v}").unwrap();
        }
    }
    w.push_str("\n/* Request-response services. */\n");
    for r in &services.rpcs {
        let c = format!("HOLDFAST_RPC_{}", r.constant);
        writeln!(w, "#define {c} {}", py_str(r.name)).unwrap();
        writeln!(w, "#define {c}_REQUEST Holdfast{}", r.request).unwrap();
        writeln!(w, "#define {c}_RESPONSE Holdfast{}", r.response).unwrap();
        for (k, v) in [
            ("MAX_CLIENTS", r.max_clients),
            ("MAX_SERVERS", r.max_servers),
            ("MAX_NODES", r.max_nodes),
            (
                "MAX_ACTIVE_REQUESTS_PER_CLIENT",
                r.max_active_requests_per_client,
            ),
        ] {
            writeln!(w, "#define {c}_{k} {v}").unwrap();
        }
    }
    w.push_str("\n#ifdef __cplusplus\n}\n#endif\n\n#endif /* HOLDFAST_MESSAGES_H */\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn round_up(n: usize, align: usize) -> usize {
        n.div_ceil(align) * align
    }

    #[test]
    fn every_description_covers_its_struct_completely() {
        let messages = messages();
        let known: BTreeSet<&str> = messages.iter().map(|m| m.name).collect();
        for m in &messages {
            assert!(!m.fields.is_empty(), "{}: no fields", m.name);
            let mut end = 0;
            let mut align = 1;
            for f in &m.fields {
                // The next field starts where repr(C) puts it: the previous end rounded up to
                // its alignment; anything else is a missing, misordered or overlapping field.
                assert_eq!(
                    f.offset,
                    round_up(end, f.align),
                    "{}.{}: at {} but the fields before it end at {end} (align {}): the \
                     description misses a field, or lists them out of order",
                    m.name,
                    f.name,
                    f.offset,
                    f.align
                );
                let expected_size = match f.ty {
                    FieldType::Scalar(s) => scalar_size(s),
                    FieldType::Array(s, n) => scalar_size(s) * n,
                    FieldType::Struct(name) => {
                        assert!(
                            known.contains(name),
                            "{}.{}: {name} undescribed",
                            m.name,
                            f.name
                        );
                        messages.iter().find(|n| n.name == name).unwrap().size
                    }
                };
                assert_eq!(f.size, expected_size, "{}.{}: size", m.name, f.name);
                end = f.offset + f.size;
                align = align.max(f.align);
            }
            assert_eq!(m.align, align, "{}: alignment", m.name);
            assert_eq!(
                m.size,
                round_up(end, m.align),
                "{}: the last field ends at {end}; with trailing padding that is not its size: \
                 a field is missing from the description",
                m.name
            );
        }
    }

    fn scalar_size(s: Scalar) -> usize {
        match s {
            Scalar::F64 | Scalar::U64 => 8,
            Scalar::U32 | Scalar::I32 => 4,
            Scalar::U8 => 1,
        }
    }

    /// Names declared as `pub struct X` / `pub const X: Topic<` in a source file.
    fn declared(source: &str, marker: &str, suffix: &str) -> BTreeSet<String> {
        source
            .lines()
            .filter_map(|l| l.trim().strip_prefix(marker))
            .filter_map(|rest| {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                rest[name.len()..].starts_with(suffix).then_some(name)
            })
            .collect()
    }

    #[test]
    fn every_message_and_service_is_described() {
        let structs = declared(include_str!("messages.rs"), "pub struct ", "");
        let described: BTreeSet<String> = messages().iter().map(|m| m.name.to_string()).collect();
        assert_eq!(
            structs, described,
            "messages.rs structs vs. layout::messages()"
        );
        let ipc_src = include_str!("ipc.rs");
        let topics = declared(ipc_src, "pub const ", ": Topic<");
        let listed: BTreeSet<String> = TOPIC_CONSTANTS.iter().map(|s| s.to_string()).collect();
        assert_eq!(topics, listed, "ipc.rs topics vs. layout's services! list");
        let rpcs = declared(ipc_src, "pub const ", ": Rpc<");
        let listed: BTreeSet<String> = RPC_CONSTANTS.iter().map(|s| s.to_string()).collect();
        assert_eq!(rpcs, listed, "ipc.rs rpcs vs. layout's services! list");
    }

    #[test]
    fn services_read_back_as_ipc_declares_them() {
        let s = services().unwrap();
        let state = s
            .topics
            .iter()
            .find(|t| t.constant == "VESSEL_STATE")
            .unwrap();
        assert_eq!(state.name, ipc::VESSEL_STATE.name);
        assert_eq!(state.history, ipc::VESSEL_STATE.history);
        assert_eq!(state.buffer, ipc::VESSEL_STATE.buffer);
        assert_eq!(state.max_publishers, 1);
        assert_eq!(state.event, "holdfast/vessel_state/ready");
        assert!(state.safe_overflow);
        let reply = s
            .topics
            .iter()
            .find(|t| t.constant == "MOTION_STAGE_REPLY")
            .unwrap();
        assert_eq!(reply.payload, "StageReply");
        assert_eq!(reply.max_publishers, ipc::MOTION_STAGE_REPLY.max_publishers);
        let params = &s.rpcs[0];
        assert_eq!(
            (params.request, params.response),
            ("ParamRequest", "ParamResponse")
        );
        assert_eq!(params.max_servers, 1);
    }

    #[test]
    fn names_convert() {
        assert_eq!(upper_snake("VesselState"), "VESSEL_STATE");
        assert_eq!(upper_snake("MessageHeader"), "MESSAGE_HEADER");
        assert_eq!(per_thruster_shift(), 8);
    }
}
