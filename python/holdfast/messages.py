# GENERATED from the Rust definitions in shared-types (src/messages.rs, src/ipc.rs)
# by src/layout.rs. Do not edit: change the Rust, then run
#     cargo run -p shared-types --example gen_bindings
# A test (external_bindings_are_generated_from_the_rust_definitions) fails until you do.
"""Holdfast's messages as ctypes structures, its services and its constants.

Layouts are Rust's `#[repr(C)]` ones; ctypes aligns fields the same way (checked at
import against the sizes and offsets the Rust compiler gave). `type_name()` is the
name iceoryx2 compares across processes. Units and frames: see shared-types'
src/messages.rs, which documents every field.
"""

import collections
import ctypes

PREFIX_ENV = "HOLDFAST_IPC_PREFIX"
DEFAULT_PREFIX = "holdfast_"
MAX_THRUSTERS = 8
ALARM_SLOTS = 8
LOOP_NAME_LEN = 32
PARAM_NAME_LEN = 64
PARAM_TEXT_LEN = 192
CONTROLLER_STAGES = ("receive", "estimate", "control", "allocation", "publish", "parameters",)
# Per-thruster flag words: thruster i is bit PER_THRUSTER_SHIFT + i.
PER_THRUSTER_SHIFT = 8


class validity:
    """Values of `shared_types::messages::validity`."""

    POSITION = 1
    ATTITUDE = 2
    VELOCITY = 4
    STALE = 8
    ALL = 7


class command_flags:
    """Values of `shared_types::messages::command_flags`."""

    HOLDING = 1
    RAMPING_DOWN = 2
    ALARM = 4
    DEAD_RECKONING = 8

    @staticmethod
    def deselected(mask):
        """The flag bits saying the thrusters of `mask` (bit i = thruster i) are deselected."""
        return (mask & ((1 << MAX_THRUSTERS) - 1)) << PER_THRUSTER_SHIFT

    @staticmethod
    def deselected_thrusters(flags):
        """The deselected thrusters of `flags` as a mask."""
        return (flags >> PER_THRUSTER_SHIFT) & ((1 << MAX_THRUSTERS) - 1)


class feedback_flags:
    """Values of `shared_types::messages::feedback_flags`."""

    ENABLED = 1
    WATCHDOG_TRIPPED = 2
    LINK_LOST = 4
    CLAMPED = 8
    THRUSTER_FAULT = 16
    PLC_STATUS_INCONSISTENT = 32

    @staticmethod
    def thruster_fault(i):
        """The flag bit saying thruster i (from 0) has failed."""
        return 1 << (PER_THRUSTER_SHIFT + i)

    @staticmethod
    def faulted_thrusters(flags):
        """The failed thrusters of `flags` as a mask."""
        return (flags >> PER_THRUSTER_SHIFT) & ((1 << MAX_THRUSTERS) - 1)


class external_stage:
    """Values of `shared_types::messages::external_stage`."""

    MOTION_CONTROLLER = 0
    ALLOCATOR = 1


class setpoint_refusal:
    """Values of `shared_types::messages::setpoint_refusal`."""

    NONE = 0
    MALFORMED = 1
    TOO_FAR = 2
    ABSURD_HEADING = 3

    # Why, as `holdfast` says it.
    TEXT = {
        0: "no setpoint refused",
        1: "a value is not finite or the mode is unknown",
        2: "it is farther from the vessel than setpoint.max_distance_m",
        3: "the heading is beyond ±720° (degrees given as radians?)",
    }


class parameter_change_op:
    """Values of `shared_types::messages::parameter_change_op`."""

    SET = 1
    RESET_ALARMS = 2


class param_op:
    """Values of `shared_types::messages::param_op`."""

    DESCRIBE = 0
    GET = 1
    SET = 2
    RESET_ALARMS = 3


class param_status:
    """Values of `shared_types::messages::param_status`."""

    OK = 0
    REJECTED = 1
    UNKNOWN_NAME = 2
    BAD_REQUEST = 3


class param_kind:
    """Values of `shared_types::messages::param_kind`."""

    NUMBER = 0
    CHOICE = 1


class thruster_op:
    """Values of `shared_types::messages::thruster_op`."""

    STATUS = 0
    ENABLE = 1
    DISABLE = 2
    RESET = 3


class setpoint_mode:
    """Values of `shared_types::messages::SetpointMode`."""

    STANDBY = 0
    POSITION_HOLD = 1


class state_source:
    """Values of `shared_types::messages::StateSource`."""

    UNKNOWN = 0
    SIMULATOR = 1
    BASIN = 2


class input_state:
    """Values of `shared_types::messages::InputState`."""

    NO_STATE = 0
    MEASURED = 1
    DEAD_RECKONING = 2
    HOLDING = 3
    RAMPING_DOWN = 4
    STOPPED = 5


def read_fixed_str(buf):
    """The text of a NUL-padded `ctypes.c_uint8` array (up to the first NUL)."""
    data = bytes(buf)
    end = data.find(0)
    return (data if end < 0 else data[:end]).decode("utf-8", errors="replace")


def write_fixed_str(buf, text):
    """Stores `text` NUL-padded in a `ctypes.c_uint8` array, cut at a character boundary."""
    data = text.encode("utf-8")[: len(buf)]
    data = data.decode("utf-8", errors="ignore").encode("utf-8")
    ctypes.memset(ctypes.addressof(buf), 0, len(buf))
    ctypes.memmove(ctypes.addressof(buf), data, len(data))


class _Message(ctypes.Structure):
    """Base of the messages: readable repr and a dict view."""

    def to_dict(self):
        out = {}
        for name, _ in self._fields_:
            value = getattr(self, name)
            if isinstance(value, _Message):
                value = value.to_dict()
            elif isinstance(value, ctypes.Array):
                value = list(value)
            out[name] = value
        return out

    def __repr__(self):
        return "%s(%s)" % (type(self).__name__, ", ".join("%s=%r" % kv for kv in self.to_dict().items()))


class MessageHeader(_Message):
    """`shared_types::messages::MessageHeader`: 32 bytes, aligned to 8."""

    _fields_ = [
        ("seq", ctypes.c_uint64),
        ("vessel_time_s", ctypes.c_double),
        ("host_time_ns", ctypes.c_uint64),
        ("source_time_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::MessageHeader"


class VesselState(_Message):
    """`shared_types::messages::VesselState`: 136 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("eta", ctypes.c_double * 6),
        ("nu", ctypes.c_double * 6),
        ("validity", ctypes.c_uint32),
        ("source", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::VesselState"


class ThrustCommand(_Message):
    """`shared_types::messages::ThrustCommand`: 176 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("controller_cycle", ctypes.c_uint64),
        ("thruster_count", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("thrust_n", ctypes.c_double * 8),
        ("azimuth_rad", ctypes.c_double * 8),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ThrustCommand"


class ThrusterFeedback(_Message):
    """`shared_types::messages::ThrusterFeedback`: 376 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("thruster_count", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("commanded_thrust_n", ctypes.c_double * 8),
        ("commanded_azimuth_rad", ctypes.c_double * 8),
        ("thrust_n", ctypes.c_double * 8),
        ("azimuth_rad", ctypes.c_double * 8),
        ("rpm", ctypes.c_double * 8),
        ("command_host_ns", ctypes.c_uint64),
        ("written_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ThrusterFeedback"


class Setpoint(_Message):
    """`shared_types::messages::Setpoint`: 64 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("x_m", ctypes.c_double),
        ("y_m", ctypes.c_double),
        ("psi_rad", ctypes.c_double),
        ("mode", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::Setpoint"


class ControllerTelemetry(_Message):
    """`shared_types::messages::ControllerTelemetry`: 384 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("cycle", ctypes.c_uint64),
        ("eta_desired", ctypes.c_double * 3),
        ("eta_desired_rate", ctypes.c_double * 3),
        ("tau_demanded", ctypes.c_double * 3),
        ("tau_achieved", ctypes.c_double * 3),
        ("allocation_slack", ctypes.c_double * 3),
        ("allocation_status", ctypes.c_uint32),
        ("allocation_iterations", ctypes.c_uint32),
        ("compute_time_ns", ctypes.c_uint64),
        ("wake_lateness_ns", ctypes.c_uint64),
        ("deadline_misses", ctypes.c_uint64),
        ("reference_filter", ctypes.c_uint32),
        ("motion_controller", ctypes.c_uint32),
        ("allocator", ctypes.c_uint32),
        ("alarms", ctypes.c_uint32),
        ("parameter_revision", ctypes.c_uint64),
        ("setpoint", ctypes.c_double * 3),
        ("mode", ctypes.c_uint32),
        ("state_fresh", ctypes.c_uint32),
        ("state_age_s", ctypes.c_double),
        ("estimator", ctypes.c_uint32),
        ("input_state", ctypes.c_uint32),
        ("rejected_setpoints", ctypes.c_uint32),
        ("last_setpoint_refusal", ctypes.c_uint32),
        ("alarm_latched_at_s", ctypes.c_double * 8),
        ("stage_ns", ctypes.c_uint64 * 6),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ControllerTelemetry"


class StateEstimate(_Message):
    """`shared_types::messages::StateEstimate`: 200 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("cycle", ctypes.c_uint64),
        ("eta", ctypes.c_double * 3),
        ("nu", ctypes.c_double * 3),
        ("bias", ctypes.c_double * 3),
        ("wave", ctypes.c_double * 3),
        ("innovation", ctypes.c_double * 3),
        ("wave_omega_rad_s", ctypes.c_double),
        ("force_input", ctypes.c_double * 3),
        ("estimator", ctypes.c_uint32),
        ("input_state", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::StateEstimate"


class EnvironmentTruth(_Message):
    """`shared_types::messages::EnvironmentTruth`: 280 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("wave_hs_m", ctypes.c_double),
        ("wave_tp_s", ctypes.c_double),
        ("wave_direction_rad", ctypes.c_double),
        ("wind_speed_m_s", ctypes.c_double),
        ("wind_direction_rad", ctypes.c_double),
        ("current_speed_m_s", ctypes.c_double),
        ("current_direction_rad", ctypes.c_double),
        ("tau_wave_first_order", ctypes.c_double * 6),
        ("tau_wave_drift", ctypes.c_double * 6),
        ("tau_wind", ctypes.c_double * 6),
        ("tau_current", ctypes.c_double * 6),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::EnvironmentTruth"


class ControllerCycleInputs(_Message):
    """`shared_types::messages::ControllerCycleInputs`: 88 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("cycle", ctypes.c_uint64),
        ("now_ns", ctypes.c_uint64),
        ("setpoint_seq", ctypes.c_uint64),
        ("feedback_seq", ctypes.c_uint64),
        ("wind_seq", ctypes.c_uint64),
        ("state_seq", ctypes.c_uint64),
        ("parameter_changes", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ControllerCycleInputs"


class ParameterChange(_Message):
    """`shared_types::messages::ParameterChange`: 192 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("cycle", ctypes.c_uint64),
        ("revision", ctypes.c_uint64),
        ("op", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
        ("value", ctypes.c_double),
        ("name", ctypes.c_uint8 * 64),
        ("text", ctypes.c_uint8 * 64),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ParameterChange"


class LoopHealth(_Message):
    """`shared_types::messages::LoopHealth`: 152 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("name", ctypes.c_uint8 * 32),
        ("period_ns", ctypes.c_uint64),
        ("cycles", ctypes.c_uint64),
        ("deadline_misses", ctypes.c_uint64),
        ("skipped_cycles", ctypes.c_uint64),
        ("lateness_p50_ns", ctypes.c_uint64),
        ("lateness_p99_ns", ctypes.c_uint64),
        ("lateness_max_ns", ctypes.c_uint64),
        ("compute_p50_ns", ctypes.c_uint64),
        ("compute_p99_ns", ctypes.c_uint64),
        ("compute_max_ns", ctypes.c_uint64),
        ("cycle_allocations", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::LoopHealth"


class StageRequest(_Message):
    """`shared_types::messages::StageRequest`: 904 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("cycle", ctypes.c_uint64),
        ("stage", ctypes.c_uint32),
        ("thruster_count", ctypes.c_uint32),
        ("vessel_time_s", ctypes.c_double),
        ("step_s", ctypes.c_double),
        ("budget_s", ctypes.c_double),
        ("pose", ctypes.c_double * 3),
        ("estimate_valid", ctypes.c_uint32),
        ("saturated", ctypes.c_uint32),
        ("eta_hat", ctypes.c_double * 3),
        ("nu_hat", ctypes.c_double * 3),
        ("bias_hat", ctypes.c_double * 3),
        ("reference_position", ctypes.c_double * 3),
        ("reference_velocity", ctypes.c_double * 3),
        ("reference_acceleration", ctypes.c_double * 3),
        ("setpoint", ctypes.c_double * 3),
        ("inertia", ctypes.c_double * 3),
        ("demand", ctypes.c_double * 3),
        ("deselected", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("thrust_n", ctypes.c_double * 8),
        ("azimuth_rad", ctypes.c_double * 8),
        ("thrust_step_min_n", ctypes.c_double * 8),
        ("thrust_step_max_n", ctypes.c_double * 8),
        ("azimuth_step_min_rad", ctypes.c_double * 8),
        ("azimuth_step_max_rad", ctypes.c_double * 8),
        ("thruster_x_m", ctypes.c_double * 8),
        ("thruster_y_m", ctypes.c_double * 8),
        ("max_thrust_n", ctypes.c_double * 8),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::StageRequest"


class StageReply(_Message):
    """`shared_types::messages::StageReply`: 200 bytes, aligned to 8."""

    _fields_ = [
        ("header", MessageHeader),
        ("cycle", ctypes.c_uint64),
        ("stage", ctypes.c_uint32),
        ("thruster_count", ctypes.c_uint32),
        ("tau", ctypes.c_double * 3),
        ("thrust_n", ctypes.c_double * 8),
        ("azimuth_rad", ctypes.c_double * 8),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::StageReply"


class ParamRequest(_Message):
    """`shared_types::messages::ParamRequest`: 272 bytes, aligned to 8."""

    _fields_ = [
        ("op", ctypes.c_uint32),
        ("index", ctypes.c_uint32),
        ("value", ctypes.c_double),
        ("name", ctypes.c_uint8 * 64),
        ("text", ctypes.c_uint8 * 192),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ParamRequest"


class ParamResponse(_Message):
    """`shared_types::messages::ParamResponse`: 504 bytes, aligned to 8."""

    _fields_ = [
        ("status", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
        ("count", ctypes.c_uint32),
        ("index", ctypes.c_uint32),
        ("revision", ctypes.c_uint64),
        ("applied_cycle", ctypes.c_uint64),
        ("value", ctypes.c_double),
        ("min", ctypes.c_double),
        ("max", ctypes.c_double),
        ("name", ctypes.c_uint8 * 64),
        ("text", ctypes.c_uint8 * 192),
        ("detail", ctypes.c_uint8 * 192),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ParamResponse"


class ThrusterControlRequest(_Message):
    """`shared_types::messages::ThrusterControlRequest`: 8 bytes, aligned to 4."""

    _fields_ = [
        ("op", ctypes.c_uint32),
        ("_reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ThrusterControlRequest"


class ThrusterControlResponse(_Message):
    """`shared_types::messages::ThrusterControlResponse`: 216 bytes, aligned to 8."""

    _fields_ = [
        ("status", ctypes.c_uint32),
        ("enable_requested", ctypes.c_uint32),
        ("link_up", ctypes.c_uint32),
        ("plc_status", ctypes.c_uint32),
        ("feedback_cycles", ctypes.c_uint64),
        ("detail", ctypes.c_uint8 * 192),
    ]

    @staticmethod
    def type_name():
        return "shared_types::messages::ThrusterControlResponse"


# The Rust compiler's layouts: name -> (size, alignment, ((field, offset), ...)).
RUST_LAYOUTS = {
    "MessageHeader": (32, 8, (("seq", 0), ("vessel_time_s", 8), ("host_time_ns", 16), ("source_time_ns", 24),)),
    "VesselState": (136, 8, (("header", 0), ("eta", 32), ("nu", 80), ("validity", 128), ("source", 132),)),
    "ThrustCommand": (176, 8, (("header", 0), ("controller_cycle", 32), ("thruster_count", 40), ("flags", 44), ("thrust_n", 48), ("azimuth_rad", 112),)),
    "ThrusterFeedback": (376, 8, (("header", 0), ("thruster_count", 32), ("flags", 36), ("commanded_thrust_n", 40), ("commanded_azimuth_rad", 104), ("thrust_n", 168), ("azimuth_rad", 232), ("rpm", 296), ("command_host_ns", 360), ("written_ns", 368),)),
    "Setpoint": (64, 8, (("header", 0), ("x_m", 32), ("y_m", 40), ("psi_rad", 48), ("mode", 56), ("_reserved", 60),)),
    "ControllerTelemetry": (384, 8, (("header", 0), ("cycle", 32), ("eta_desired", 40), ("eta_desired_rate", 64), ("tau_demanded", 88), ("tau_achieved", 112), ("allocation_slack", 136), ("allocation_status", 160), ("allocation_iterations", 164), ("compute_time_ns", 168), ("wake_lateness_ns", 176), ("deadline_misses", 184), ("reference_filter", 192), ("motion_controller", 196), ("allocator", 200), ("alarms", 204), ("parameter_revision", 208), ("setpoint", 216), ("mode", 240), ("state_fresh", 244), ("state_age_s", 248), ("estimator", 256), ("input_state", 260), ("rejected_setpoints", 264), ("last_setpoint_refusal", 268), ("alarm_latched_at_s", 272), ("stage_ns", 336),)),
    "StateEstimate": (200, 8, (("header", 0), ("cycle", 32), ("eta", 40), ("nu", 64), ("bias", 88), ("wave", 112), ("innovation", 136), ("wave_omega_rad_s", 160), ("force_input", 168), ("estimator", 192), ("input_state", 196),)),
    "EnvironmentTruth": (280, 8, (("header", 0), ("wave_hs_m", 32), ("wave_tp_s", 40), ("wave_direction_rad", 48), ("wind_speed_m_s", 56), ("wind_direction_rad", 64), ("current_speed_m_s", 72), ("current_direction_rad", 80), ("tau_wave_first_order", 88), ("tau_wave_drift", 136), ("tau_wind", 184), ("tau_current", 232),)),
    "ControllerCycleInputs": (88, 8, (("header", 0), ("cycle", 32), ("now_ns", 40), ("setpoint_seq", 48), ("feedback_seq", 56), ("wind_seq", 64), ("state_seq", 72), ("parameter_changes", 80), ("_reserved", 84),)),
    "ParameterChange": (192, 8, (("header", 0), ("cycle", 32), ("revision", 40), ("op", 48), ("_reserved", 52), ("value", 56), ("name", 64), ("text", 128),)),
    "LoopHealth": (152, 8, (("header", 0), ("name", 32), ("period_ns", 64), ("cycles", 72), ("deadline_misses", 80), ("skipped_cycles", 88), ("lateness_p50_ns", 96), ("lateness_p99_ns", 104), ("lateness_max_ns", 112), ("compute_p50_ns", 120), ("compute_p99_ns", 128), ("compute_max_ns", 136), ("cycle_allocations", 144),)),
    "StageRequest": (904, 8, (("header", 0), ("cycle", 32), ("stage", 40), ("thruster_count", 44), ("vessel_time_s", 48), ("step_s", 56), ("budget_s", 64), ("pose", 72), ("estimate_valid", 96), ("saturated", 100), ("eta_hat", 104), ("nu_hat", 128), ("bias_hat", 152), ("reference_position", 176), ("reference_velocity", 200), ("reference_acceleration", 224), ("setpoint", 248), ("inertia", 272), ("demand", 296), ("deselected", 320), ("reserved", 324), ("thrust_n", 328), ("azimuth_rad", 392), ("thrust_step_min_n", 456), ("thrust_step_max_n", 520), ("azimuth_step_min_rad", 584), ("azimuth_step_max_rad", 648), ("thruster_x_m", 712), ("thruster_y_m", 776), ("max_thrust_n", 840),)),
    "StageReply": (200, 8, (("header", 0), ("cycle", 32), ("stage", 40), ("thruster_count", 44), ("tau", 48), ("thrust_n", 72), ("azimuth_rad", 136),)),
    "ParamRequest": (272, 8, (("op", 0), ("index", 4), ("value", 8), ("name", 16), ("text", 80),)),
    "ParamResponse": (504, 8, (("status", 0), ("kind", 4), ("count", 8), ("index", 12), ("revision", 16), ("applied_cycle", 24), ("value", 32), ("min", 40), ("max", 48), ("name", 56), ("text", 120), ("detail", 312),)),
    "ThrusterControlRequest": (8, 4, (("op", 0), ("_reserved", 4),)),
    "ThrusterControlResponse": (216, 8, (("status", 0), ("enable_requested", 4), ("link_up", 8), ("plc_status", 12), ("feedback_cycles", 16), ("detail", 24),)),
}
MESSAGES = (
    MessageHeader,
    VesselState,
    ThrustCommand,
    ThrusterFeedback,
    Setpoint,
    ControllerTelemetry,
    StateEstimate,
    EnvironmentTruth,
    ControllerCycleInputs,
    ParameterChange,
    LoopHealth,
    StageRequest,
    StageReply,
    ParamRequest,
    ParamResponse,
    ThrusterControlRequest,
    ThrusterControlResponse,
)


def _check_layouts():
    for cls in MESSAGES:
        size, align, fields = RUST_LAYOUTS[cls.__name__]
        got = (ctypes.sizeof(cls), ctypes.alignment(cls), tuple((n, getattr(cls, n).offset) for n, _ in cls._fields_))
        if got != (size, align, fields):
            raise ImportError("holdfast.messages: ctypes lays out %s unlike Rust: %r != %r" % (cls.__name__, got, (size, align, fields)))


_check_layouts()


# A publish-subscribe service and its paired wake-up event, with the settings Rust creates them
# with (open them with all of these, so that either side may be the one creating them).
Topic = collections.namedtuple(
    "Topic",
    "name payload history buffer max_publishers max_subscribers max_nodes safe_overflow "
    "event event_max_notifiers event_max_listeners event_max_nodes",
)
# A request-response service, likewise.
Rpc = collections.namedtuple(
    "Rpc",
    "name request response max_clients max_servers max_nodes max_active_requests_per_client",
)

VESSEL_STATE = Topic(
    name="holdfast/vessel_state",
    payload=VesselState,
    history=32,
    buffer=64,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/vessel_state/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
THRUST_COMMAND = Topic(
    name="holdfast/thrust_command",
    payload=ThrustCommand,
    history=32,
    buffer=64,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/thrust_command/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
THRUSTER_FEEDBACK = Topic(
    name="holdfast/thruster_feedback",
    payload=ThrusterFeedback,
    history=32,
    buffer=64,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/thruster_feedback/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
SETPOINT = Topic(
    name="holdfast/setpoint",
    payload=Setpoint,
    history=16,
    buffer=16,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/setpoint/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
SETPOINT_RECEIVED = Topic(
    name="holdfast/setpoint_received",
    payload=Setpoint,
    history=32,
    buffer=64,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/setpoint_received/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
CONTROLLER_TELEMETRY = Topic(
    name="holdfast/controller_telemetry",
    payload=ControllerTelemetry,
    history=32,
    buffer=64,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/controller_telemetry/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
STATE_ESTIMATE = Topic(
    name="holdfast/state_estimate",
    payload=StateEstimate,
    history=32,
    buffer=64,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/state_estimate/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
ENVIRONMENT_TRUTH = Topic(
    name="holdfast/environment_truth",
    payload=EnvironmentTruth,
    history=32,
    buffer=64,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/environment_truth/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
LOOP_HEALTH = Topic(
    name="holdfast/loop_health",
    payload=LoopHealth,
    history=4,
    buffer=16,
    max_publishers=12,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/loop_health/ready",
    event_max_notifiers=12,
    event_max_listeners=16,
    event_max_nodes=32,
)
CONTROLLER_CYCLE_INPUTS = Topic(
    name="holdfast/controller_cycle_inputs",
    payload=ControllerCycleInputs,
    history=32,
    buffer=64,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/controller_cycle_inputs/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
PARAMETER_CHANGE = Topic(
    name="holdfast/parameter_change",
    payload=ParameterChange,
    history=32,
    buffer=64,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/parameter_change/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
MOTION_STAGE_REQUEST = Topic(
    name="holdfast/stage/motion_controller/request",
    payload=StageRequest,
    history=0,
    buffer=4,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/stage/motion_controller/request/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
MOTION_STAGE_REPLY = Topic(
    name="holdfast/stage/motion_controller/reply",
    payload=StageReply,
    history=0,
    buffer=16,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/stage/motion_controller/reply/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
ALLOCATOR_STAGE_REQUEST = Topic(
    name="holdfast/stage/allocator/request",
    payload=StageRequest,
    history=0,
    buffer=4,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/stage/allocator/request/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
ALLOCATOR_STAGE_REPLY = Topic(
    name="holdfast/stage/allocator/reply",
    payload=StageReply,
    history=0,
    buffer=16,
    max_publishers=1,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/stage/allocator/reply/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
BENCH_PING = Topic(
    name="holdfast/bench/ping",
    payload=VesselState,
    history=0,
    buffer=4,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/bench/ping/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
BENCH_PONG = Topic(
    name="holdfast/bench/pong",
    payload=VesselState,
    history=0,
    buffer=4,
    max_publishers=4,
    max_subscribers=16,
    max_nodes=32,
    safe_overflow=True,
    event="holdfast/bench/pong/ready",
    event_max_notifiers=4,
    event_max_listeners=16,
    event_max_nodes=32,
)
CONTROLLER_PARAMETERS = Rpc(
    name="holdfast/controller/parameters",
    request=ParamRequest,
    response=ParamResponse,
    max_clients=16,
    max_servers=1,
    max_nodes=32,
    max_active_requests_per_client=32,
)
THRUSTER_CONTROL = Rpc(
    name="holdfast/gateway/thrusters",
    request=ThrusterControlRequest,
    response=ThrusterControlResponse,
    max_clients=16,
    max_servers=1,
    max_nodes=32,
    max_active_requests_per_client=32,
)
TOPICS = (
    VESSEL_STATE,
    THRUST_COMMAND,
    THRUSTER_FEEDBACK,
    SETPOINT,
    SETPOINT_RECEIVED,
    CONTROLLER_TELEMETRY,
    STATE_ESTIMATE,
    ENVIRONMENT_TRUTH,
    LOOP_HEALTH,
    CONTROLLER_CYCLE_INPUTS,
    PARAMETER_CHANGE,
    MOTION_STAGE_REQUEST,
    MOTION_STAGE_REPLY,
    ALLOCATOR_STAGE_REQUEST,
    ALLOCATOR_STAGE_REPLY,
    BENCH_PING,
    BENCH_PONG,
)
RPCS = (
    CONTROLLER_PARAMETERS,
    THRUSTER_CONTROL,
)
