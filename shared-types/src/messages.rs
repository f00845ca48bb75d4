//! Messages that cross process boundaries.
//!
//! Rules: `#[repr(C)]`, fixed size, plain numbers and arrays, no pointers, no heap.
//! Enumerations travel as raw integers with typed accessors, because a value read from shared
//! memory is not trusted to be a valid Rust enum discriminant. Units are SI (N, N·m, m, rad, s);
//! frames are NED {n} for positions and body {b} for velocities and forces.

use iceoryx2::prelude::ZeroCopySend;

/// Maximum number of thrusters a vessel may have. Per-thruster arrays in messages have this
/// capacity; `thruster_count` says how many entries are in use.
pub const MAX_THRUSTERS: usize = 8;

/// Alarm bits whose latch time telemetry carries ([`ControllerTelemetry::alarm_latched_at_s`]).
pub const ALARM_SLOTS: usize = 8;

/// Carried by every message: who-when stamps so that any reader can compute age and latency.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct MessageHeader {
    /// Per-publisher sequence number, starting at 1 and incremented by one per message.
    pub seq: u64,
    /// Full-scale vessel time (s) that the content refers to.
    pub vessel_time_s: f64,
    /// CLOCK_MONOTONIC (ns) at which the message was produced (see [`crate::time`]).
    pub host_time_ns: u64,
    /// CLOCK_MONOTONIC (ns) of the measurement the content derives from: a basin state's QTM
    /// datagram arrival, a plant state's publication, and for a command (and the PLC feedback
    /// of writing it) those of the state it answered. The latency of the whole chain is any
    /// reader's `host_time_ns − source_time_ns`. Set by the publisher when left 0 (the message
    /// is its own source).
    pub source_time_ns: u64,
}

/// Where a [`VesselState`] comes from. The controller must not need to know; it is there for
/// recording and for the operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum StateSource {
    Unknown = 0,
    Simulator = 1,
    Basin = 2,
}

impl StateSource {
    pub fn from_raw(raw: u32) -> Self {
        match raw {
            1 => Self::Simulator,
            2 => Self::Basin,
            _ => Self::Unknown,
        }
    }
}

/// Validity flags of a [`VesselState`].
pub mod validity {
    /// x, y, z are measured/simulated and finite.
    pub const POSITION: u32 = 1 << 0;
    /// φ, θ, ψ are measured/simulated and finite.
    pub const ATTITUDE: u32 = 1 << 1;
    /// ν is available.
    pub const VELOCITY: u32 = 1 << 2;
    /// The source is holding its last good value through a short gap (data is old).
    pub const STALE: u32 = 1 << 3;
    /// Everything a DP controller needs for a normal cycle.
    pub const ALL: u32 = POSITION | ATTITUDE | VELOCITY;
}

/// The vessel's 6-DOF state, full scale. Published by plant-sim or hw-gateway.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct VesselState {
    pub header: MessageHeader,
    /// η = [x, y, z, φ, θ, ψ] in {n} (m, rad); Euler zyx.
    pub eta: [f64; 6],
    /// ν = [u, v, w, p, q, r] in {b} (m/s, rad/s).
    pub nu: [f64; 6],
    /// Bit set of [`validity`] flags.
    pub validity: u32,
    /// Raw [`StateSource`].
    pub source: u32,
}

impl VesselState {
    pub fn source(&self) -> StateSource {
        StateSource::from_raw(self.source)
    }

    /// True when all flags in `flags` are set, the stale flag is clear, and the values they
    /// cover are finite. A reader uses this rather than trusting the flags alone.
    pub fn is_usable(&self, flags: u32) -> bool {
        if self.validity & flags != flags || self.validity & validity::STALE != 0 {
            return false;
        }
        let finite = |s: &[f64]| s.iter().all(|v| v.is_finite());
        (flags & validity::POSITION == 0 || finite(&self.eta[0..3]))
            && (flags & validity::ATTITUDE == 0 || finite(&self.eta[3..6]))
            && (flags & validity::VELOCITY == 0 || finite(&self.nu))
    }
}

/// Per-thruster demand, full scale. Published by the controller every cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ThrustCommand {
    pub header: MessageHeader,
    /// Controller cycle that produced this command.
    pub controller_cycle: u64,
    /// Entries in use in the arrays below (≤ [`MAX_THRUSTERS`]), in vessel-file order.
    pub thruster_count: u32,
    /// Bit set of [`command_flags`].
    pub flags: u32,
    /// Signed thrust along the thruster's axis (N); negative is astern where allowed.
    pub thrust_n: [f64; MAX_THRUSTERS],
    /// Thrust direction in {b} (rad, from x towards y). Fixed thrusters repeat their angle.
    pub azimuth_rad: [f64; MAX_THRUSTERS],
}

/// Flags of a [`ThrustCommand`].
pub mod command_flags {
    /// The controller holds its previous command because its input went stale.
    pub const HOLDING: u32 = 1 << 0;
    /// The controller is ramping thrust to zero (stale input for too long, or stopped).
    pub const RAMPING_DOWN: u32 = 1 << 1;
    /// A latched alarm is raised in the controller (see telemetry).
    pub const ALARM: u32 = 1 << 2;
    /// The state is stale; the command regulates on the estimator's prediction.
    pub const DEAD_RECKONING: u32 = 1 << 3;
    /// Bits 8.. : the thrusters of `mask` (bit i = thruster i, from 0) are deselected
    /// (failed): the command asks them for no thrust and the others take their share.
    pub const fn deselected(mask: u32) -> u32 {
        super::per_thruster_flags(mask)
    }
    /// The deselected thrusters of `flags` as a mask (bit i = thruster i).
    pub const fn deselected_thrusters(flags: u32) -> u32 {
        super::per_thruster_mask(flags)
    }
}

/// Flag words carry one bit per thruster from bit 8 (bit 8 + i = thruster i, from 0).
const fn per_thruster_flags(mask: u32) -> u32 {
    (mask & ((1 << MAX_THRUSTERS) - 1)) << 8
}

/// The per-thruster bits of a flag word as a mask (bit i = thruster i).
const fn per_thruster_mask(flags: u32) -> u32 {
    (flags >> 8) & ((1 << MAX_THRUSTERS) - 1)
}

/// What the thrusters actually do, full scale. Published by plant-sim or hw-gateway.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ThrusterFeedback {
    pub header: MessageHeader,
    pub thruster_count: u32,
    /// Bit set of [`feedback_flags`] for the whole thruster system.
    pub flags: u32,
    /// Thrust and azimuth last commanded (after the source's own clamping).
    pub commanded_thrust_n: [f64; MAX_THRUSTERS],
    pub commanded_azimuth_rad: [f64; MAX_THRUSTERS],
    /// Thrust and azimuth achieved.
    pub thrust_n: [f64; MAX_THRUSTERS],
    pub azimuth_rad: [f64; MAX_THRUSTERS],
    /// Shaft speed, full scale (rpm); NaN where unknown.
    pub rpm: [f64; MAX_THRUSTERS],
    /// Basin: `host_time_ns` of the command this cycle wrote, and CLOCK_MONOTONIC (ns) when the
    /// PLC acknowledged the write (0 when no command was written, and in the sim).
    pub command_host_ns: u64,
    pub written_ns: u64,
}

/// Flags of [`ThrusterFeedback`].
pub mod feedback_flags {
    pub const ENABLED: u32 = 1 << 0;
    pub const WATCHDOG_TRIPPED: u32 = 1 << 1;
    pub const LINK_LOST: u32 = 1 << 2;
    pub const CLAMPED: u32 = 1 << 3;
    /// At least one thruster has failed (lost, stuck or degraded, or in the basin: its drive
    /// does not follow its command); `thrust_n` says what it gives.
    pub const THRUSTER_FAULT: u32 = 1 << 4;
    /// The PLC reports status bits that contradict each other (enabled with its emergency stop
    /// or watchdog tripped, a thruster running while the system is disabled): its status cannot
    /// be trusted, and the gateway has dropped the enable.
    pub const PLC_STATUS_INCONSISTENT: u32 = 1 << 5;
    /// Bits 8.. : thruster `i` (from 0) has failed (with [`THRUSTER_FAULT`] set too).
    pub const fn thruster_fault(i: usize) -> u32 {
        super::per_thruster_flags(1 << i)
    }
    /// The failed thrusters of `flags` as a mask (bit i = thruster i).
    pub const fn faulted_thrusters(flags: u32) -> u32 {
        super::per_thruster_mask(flags)
    }
}

/// What the operator asks the vessel to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SetpointMode {
    /// No thrust demanded; the controller publishes zero thrust.
    Standby = 0,
    /// Keep position and heading at (x, y, ψ).
    PositionHold = 1,
}

impl SetpointMode {
    pub fn from_raw(raw: u32) -> Option<Self> {
        match raw {
            0 => Some(Self::Standby),
            1 => Some(Self::PositionHold),
            _ => None,
        }
    }
}

/// Operator setpoint in {n}, full scale.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct Setpoint {
    pub header: MessageHeader,
    pub x_m: f64,
    pub y_m: f64,
    pub psi_rad: f64,
    /// Raw [`SetpointMode`].
    pub mode: u32,
    pub _reserved: u32,
}

/// Latched alarm bits in [`ControllerTelemetry::alarms`].
pub mod alarm {
    /// The state went stale long enough that thrust was ramped down.
    pub const POSITION_REFERENCE_LOST: u32 = 1 << 0;
    /// A computed command was not finite and was replaced by zero thrust (a bug if ever seen).
    pub const NON_FINITE_OUTPUT: u32 = 1 << 1;
    /// A setpoint with a non-finite value or an unknown mode was refused.
    pub const BAD_SETPOINT: u32 = 1 << 2;
    /// States keep arriving but their vessel time stopped moving (a frozen source): they are
    /// not used.
    pub const STATE_FROZEN: u32 = 1 << 3;
    /// The thruster feedback reported a thruster failed: it is deselected (no thrust asked of
    /// it; the others take its share) until its fault clears and the alarms are reset.
    pub const THRUSTER_DESELECTED: u32 = 1 << 4;
    /// A stage's output was not usable — a non-finite demand or command, or a command beyond a
    /// thruster's limits — and the safety layer held the previous command or clamped it
    /// (counted in the controller's `StageFaults`).
    pub const STAGE_OUTPUT_INVALID: u32 = 1 << 5;
    /// An external stage replied late, not at all, or with an unusable reply: the built-in
    /// stage took over (counted in the controller's `ExternalFaults`) until the operator selects the
    /// external stage again.
    pub const EXTERNAL_STAGE_FAILED: u32 = 1 << 6;
    /// The thruster feedback says the PLC's status bits contradict each other
    /// ([`crate::feedback_flags::PLC_STATUS_INCONSISTENT`]).
    pub const PLC_STATUS_INCONSISTENT: u32 = 1 << 7;

    /// Every alarm with its name, for the operator.
    pub const NAMES: [(u32, &str); 8] = [
        (POSITION_REFERENCE_LOST, "position reference lost"),
        (
            NON_FINITE_OUTPUT,
            "non-finite output replaced by zero thrust",
        ),
        (BAD_SETPOINT, "setpoint refused"),
        (STATE_FROZEN, "state source frozen"),
        (THRUSTER_DESELECTED, "thruster failed and deselected"),
        (
            STAGE_OUTPUT_INVALID,
            "stage output invalid: held or clamped by the safety layer",
        ),
        (
            EXTERNAL_STAGE_FAILED,
            "external stage failed: the built-in stage took over",
        ),
        (
            PLC_STATUS_INCONSISTENT,
            "PLC status bits contradict each other: enable dropped",
        ),
    ];

    /// The names of the alarms set in `bits`, comma-separated ("none" when none).
    pub fn describe(bits: u32) -> String {
        let names: Vec<&str> = NAMES
            .iter()
            .filter(|(b, _)| bits & b != 0)
            .map(|(_, n)| *n)
            .collect();
        let unknown = bits & !NAMES.iter().fold(0, |a, (b, _)| a | b);
        match (names.is_empty(), unknown) {
            (true, 0) => "none".into(),
            (_, 0) => names.join(", "),
            _ => format!(
                "{}{}unknown bits {unknown:#x}",
                names.join(", "),
                if names.is_empty() { "" } else { ", " }
            ),
        }
    }
}

/// One cycle of the controller, for the console, the recorder and the bench.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ControllerTelemetry {
    pub header: MessageHeader,
    pub cycle: u64,
    /// Reference-filter output η_d = [x, y, ψ] in {n} and its rate.
    pub eta_desired: [f64; 3],
    pub eta_desired_rate: [f64; 3],
    /// Generalised force [X (N), Y (N), N (N·m)] in {b}: demanded by the motion controller and
    /// achieved by the allocated thrust B(α)u.
    pub tau_demanded: [f64; 3],
    pub tau_achieved: [f64; 3],
    /// Allocation slack s (same units as τ).
    pub allocation_slack: [f64; 3],
    /// Raw allocation status (see the controller's allocation module).
    pub allocation_status: u32,
    pub allocation_iterations: u32,
    /// Wall-clock time spent in this cycle's computation (ns).
    pub compute_time_ns: u64,
    /// How late this cycle woke after its absolute deadline (ns).
    pub wake_lateness_ns: u64,
    /// Deadline misses since start.
    pub deadline_misses: u64,
    /// Active algorithm choices (raw ids, see the controller's parameter module).
    pub reference_filter: u32,
    pub motion_controller: u32,
    pub allocator: u32,
    /// Bit set of latched alarms.
    pub alarms: u32,
    /// Revision of the parameter set in force; incremented by each accepted change.
    pub parameter_revision: u64,
    /// Operator setpoint [x (m), y (m), ψ (rad)] in {n} and raw [`SetpointMode`].
    pub setpoint: [f64; 3],
    pub mode: u32,
    /// 1 when this cycle used a fresh state.
    pub state_fresh: u32,
    /// Age of the newest state at this cycle (wall s; infinite before the first).
    pub state_age_s: f64,
    /// Raw estimator id (none 0, passive 1, kalman 2) and raw [`InputState`].
    pub estimator: u32,
    pub input_state: u32,
    /// Setpoints refused since start, and why the last one was (a [`setpoint_refusal`] code).
    pub rejected_setpoints: u32,
    pub last_setpoint_refusal: u32,
    /// Vessel time (s) at which alarm bit i latched; NaN while bit i is clear.
    pub alarm_latched_at_s: [f64; ALARM_SLOTS],
    /// Wall time (ns) this cycle spent in each of [`CONTROLLER_STAGES`] (0 where not measured:
    /// in-process campaigns and replays do not time their cycles).
    pub stage_ns: [u64; CONTROLLER_STAGES.len()],
}

/// The stages of a controller cycle, in [`ControllerTelemetry::stage_ns`] order (PX4-style perf
/// counters): receive = the newest setpoint, feedback, wind and state from shared memory;
/// estimate = the observer; control = reference filter and motion controller; allocation = the
/// thrust allocation; publish = command, estimate and cycle inputs; parameters = the parameter
/// service. What a cycle's compute time holds beyond their sum is bookkeeping (telemetry).
pub const CONTROLLER_STAGES: [&str; 6] = [
    "receive",
    "estimate",
    "control",
    "allocation",
    "publish",
    "parameters",
];

/// Why the controller refused a setpoint ([`ControllerTelemetry::last_setpoint_refusal`]).
pub mod setpoint_refusal {
    pub const NONE: u32 = 0;
    /// A value was not finite, or the mode unknown.
    pub const MALFORMED: u32 = 1;
    /// Farther from the vessel than the controller's `setpoint.max_distance_m`.
    pub const TOO_FAR: u32 = 2;
    /// A heading beyond ±720°: a unit mix-up, not a heading.
    pub const ABSURD_HEADING: u32 = 3;

    pub fn text(code: u32) -> &'static str {
        match code {
            MALFORMED => "a value is not finite or the mode is unknown",
            TOO_FAR => "it is farther from the vessel than setpoint.max_distance_m",
            ABSURD_HEADING => "the heading is beyond ±720° (degrees given as radians?)",
            _ => "no setpoint refused",
        }
    }
}

/// What the controller regulates on this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum InputState {
    /// No usable state since start-up.
    NoState = 0,
    /// A fresh measured state.
    Measured = 1,
    /// The state is stale: regulating on the estimator's prediction.
    DeadReckoning = 2,
    /// The state is stale: holding the last command.
    Holding = 3,
    /// Ramping thrust to zero (position reference lost).
    RampingDown = 4,
    /// Ramp finished: zero thrust until the state returns.
    Stopped = 5,
}

impl InputState {
    pub fn from_raw(raw: u32) -> Option<Self> {
        [
            Self::NoState,
            Self::Measured,
            Self::DeadReckoning,
            Self::Holding,
            Self::RampingDown,
            Self::Stopped,
        ]
        .into_iter()
        .find(|s| *s as u32 == raw)
    }

    pub fn name(&self) -> &'static str {
        match self {
            Self::NoState => "no state",
            Self::Measured => "measured",
            Self::DeadReckoning => "dead reckoning",
            Self::Holding => "holding",
            Self::RampingDown => "ramping down",
            Self::Stopped => "stopped",
        }
    }
}

/// The controller's state estimate of one cycle (low-frequency pose and velocity, bias,
/// wave-frequency motion), for the recorder, the console and the report.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct StateEstimate {
    pub header: MessageHeader,
    pub cycle: u64,
    /// LF pose η̂ = [x, y, ψ] in {n} (m, rad).
    pub eta: [f64; 3],
    /// LF velocity ν̂ = [u, v, r] in {b} (m/s, rad/s).
    pub nu: [f64; 3],
    /// Bias b̂ = [N (N), E (N), N (N·m)] in {n}.
    pub bias: [f64; 3],
    /// WF motion ξ̂ = [x, y, ψ] (m, rad).
    pub wave: [f64; 3],
    /// Innovation y − ŷ (m, rad); zero while predicting.
    pub innovation: [f64; 3],
    /// Wave-model frequency ω₀ in use (rad/s).
    pub wave_omega_rad_s: f64,
    /// Force input τ the estimator used [X (N), Y (N), N (N·m)] in {b}.
    pub force_input: [f64; 3],
    /// Raw estimator id and raw [`InputState`].
    pub estimator: u32,
    pub input_state: u32,
}

/// Ground truth of the simulated environment (plant-sim only).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct EnvironmentTruth {
    pub header: MessageHeader,
    pub wave_hs_m: f64,
    pub wave_tp_s: f64,
    /// Directions are where the environment goes *towards*, in {n} (rad).
    pub wave_direction_rad: f64,
    pub wind_speed_m_s: f64,
    pub wind_direction_rad: f64,
    pub current_speed_m_s: f64,
    pub current_direction_rad: f64,
    /// Loads in {b}, 6 DOF (N, N·m).
    pub tau_wave_first_order: [f64; 6],
    pub tau_wave_drift: [f64; 6],
    pub tau_wind: [f64; 6],
    pub tau_current: [f64; 6],
}

/// What one controller cycle consumed, published every cycle so that a recording replays the
/// controller exactly (`holdfast replay`): the messages it applied, by sequence number, and the
/// host time its step judged their age by. Parameter changes of the cycle come as
/// [`ParameterChange`]s.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ControllerCycleInputs {
    pub header: MessageHeader,
    pub cycle: u64,
    /// Host monotonic time the step used (ns).
    pub now_ns: u64,
    /// Sequence numbers of the setpoint, thruster feedback and environment (wind) messages
    /// applied before this cycle's step; 0 = none new.
    pub setpoint_seq: u64,
    pub feedback_seq: u64,
    pub wind_seq: u64,
    /// Sequence number of the state the step ran on (the newest so far; 0 = none yet).
    pub state_seq: u64,
    /// Parameter changes and alarm resets applied before this cycle's step.
    pub parameter_changes: u32,
    pub _reserved: u32,
}

/// [`ParameterChange::op`]: a parameter set, or the latched alarms cleared.
pub mod parameter_change_op {
    pub const SET: u32 = 1;
    pub const RESET_ALARMS: u32 = 2;
}

/// One accepted parameter change (or alarm reset), as the controller applied it.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ParameterChange {
    pub header: MessageHeader,
    /// The cycle whose step it applies to (it is applied before that step).
    pub cycle: u64,
    /// Parameter revision after the change.
    pub revision: u64,
    pub op: u32,
    pub _reserved: u32,
    /// Number value (NaN for a choice).
    pub value: f64,
    /// UTF-8 name, NUL-padded.
    pub name: [u8; PARAM_NAME_LEN],
    /// Choice value (empty for a number), NUL-padded.
    pub text: [u8; PARAM_NAME_LEN],
}

impl ParameterChange {
    /// The record of a parameter set to a number or (when `text` is not empty) a choice,
    /// applied before `cycle`'s step and giving `revision`.
    pub fn set(cycle: u64, revision: u64, name: &str, value: f64, text: &str) -> Self {
        let mut c = Self {
            cycle,
            revision,
            op: parameter_change_op::SET,
            ..Default::default()
        };
        write_fixed_str(&mut c.name, name);
        if text.is_empty() {
            c.value = value;
        } else {
            write_fixed_str(&mut c.text, text);
        }
        c
    }
}

impl Default for ParameterChange {
    fn default() -> Self {
        Self {
            header: MessageHeader::default(),
            cycle: 0,
            revision: 0,
            op: 0,
            _reserved: 0,
            value: f64::NAN,
            name: [0; PARAM_NAME_LEN],
            text: [0; PARAM_NAME_LEN],
        }
    }
}

/// Maximum length of a loop name in [`LoopHealth`].
pub const LOOP_NAME_LEN: usize = 32;

/// Self-measurement of a fixed-rate loop, published about once a second by every process so
/// that `bench live` and the console can watch a running set.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct LoopHealth {
    pub header: MessageHeader,
    /// UTF-8 process name, NUL-padded.
    pub name: [u8; LOOP_NAME_LEN],
    pub period_ns: u64,
    pub cycles: u64,
    pub deadline_misses: u64,
    pub skipped_cycles: u64,
    pub lateness_p50_ns: u64,
    pub lateness_p99_ns: u64,
    pub lateness_max_ns: u64,
    pub compute_p50_ns: u64,
    pub compute_p99_ns: u64,
    pub compute_max_ns: u64,
    /// Heap allocations the loop made inside its cycles since start (u64::MAX: not counted,
    /// the binary has no counting allocator). 0 is the goal of every real-time loop.
    pub cycle_allocations: u64,
}

impl LoopHealth {
    pub fn set_name(&mut self, name: &str) {
        write_fixed_str(&mut self.name, name);
    }

    pub fn name(&self) -> &str {
        read_fixed_str(&self.name)
    }
}

/// Stores `s` NUL-padded in `buf`, cut at a character boundary to fit.
pub fn write_fixed_str(buf: &mut [u8], s: &str) {
    buf.fill(0);
    let mut end = s.len().min(buf.len());
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    buf[..end].copy_from_slice(&s.as_bytes()[..end]);
}

/// The text of a NUL-padded buffer (up to the first NUL); invalid UTF-8 reads as a marker.
pub fn read_fixed_str(buf: &[u8]) -> &str {
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    std::str::from_utf8(&buf[..end]).unwrap_or("<invalid utf-8>")
}

/// Operator actions on the basin thrusters (`holdfast thrusters …`), served by hw-gateway.
/// Enabling and fault reset are never automatic: only these requests do them.
pub mod thruster_op {
    pub const STATUS: u32 = 0;
    pub const ENABLE: u32 = 1;
    pub const DISABLE: u32 = 2;
    pub const RESET: u32 = 3;
}

#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ThrusterControlRequest {
    pub op: u32,
    pub _reserved: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ThrusterControlResponse {
    /// 0 = done.
    pub status: u32,
    /// The gateway asks the PLC to enable the thrusters.
    pub enable_requested: u32,
    /// 1 while Modbus transactions succeed.
    pub link_up: u32,
    /// The PLC's STATUS register as last read.
    pub plc_status: u32,
    /// PLC cycles the gateway has completed (a client waits for this to move on to know the
    /// status it reads came after its request).
    pub feedback_cycles: u64,
    pub detail: [u8; PARAM_TEXT_LEN],
}

impl Default for ThrusterControlResponse {
    fn default() -> Self {
        Self {
            status: 1,
            enable_requested: 0,
            link_up: 0,
            plc_status: 0,
            feedback_cycles: 0,
            detail: [0; PARAM_TEXT_LEN],
        }
    }
}

/// Length of the name field of parameter requests and responses.
pub const PARAM_NAME_LEN: usize = 64;
/// Length of the text fields of parameter requests and responses.
pub const PARAM_TEXT_LEN: usize = 192;

/// Operations of the controller's parameter service.
pub mod param_op {
    /// Describe parameter number `index` (0-based): name, value, unit, range.
    pub const DESCRIBE: u32 = 0;
    /// Get parameter `name`.
    pub const GET: u32 = 1;
    /// Set parameter `name` to `value` (numbers) or `text` (choices).
    pub const SET: u32 = 2;
    /// Clear the controller's latched alarms.
    pub const RESET_ALARMS: u32 = 3;
}

/// Status of a parameter response.
pub mod param_status {
    pub const OK: u32 = 0;
    /// Validation failed; `detail` says why; nothing was changed.
    pub const REJECTED: u32 = 1;
    pub const UNKNOWN_NAME: u32 = 2;
    pub const BAD_REQUEST: u32 = 3;
}

/// A request to the controller's parameter service (see [`crate::ipc::CONTROLLER_PARAMETERS`]).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ParamRequest {
    pub op: u32,
    pub index: u32,
    pub value: f64,
    pub name: [u8; PARAM_NAME_LEN],
    pub text: [u8; PARAM_TEXT_LEN],
}

impl Default for ParamRequest {
    fn default() -> Self {
        Self {
            op: 0,
            index: 0,
            value: f64::NAN,
            name: [0; PARAM_NAME_LEN],
            text: [0; PARAM_TEXT_LEN],
        }
    }
}

/// Kinds of parameter.
pub mod param_kind {
    pub const NUMBER: u32 = 0;
    pub const CHOICE: u32 = 1;
}

/// The controller's answer. A SET is answered once it has been applied at a cycle boundary.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ParamResponse {
    pub status: u32,
    pub kind: u32,
    /// Number of parameters (for DESCRIBE loops).
    pub count: u32,
    pub index: u32,
    /// Parameter-set revision after the request (telemetry shows the same number).
    pub revision: u64,
    /// Controller cycle at which a SET took effect.
    pub applied_cycle: u64,
    pub value: f64,
    pub min: f64,
    pub max: f64,
    pub name: [u8; PARAM_NAME_LEN],
    /// Choice value, or unit of a number.
    pub text: [u8; PARAM_TEXT_LEN],
    /// Rejection reason, or description and options.
    pub detail: [u8; PARAM_TEXT_LEN],
}

impl Default for ParamResponse {
    fn default() -> Self {
        Self {
            status: param_status::BAD_REQUEST,
            kind: 0,
            count: 0,
            index: 0,
            revision: 0,
            applied_cycle: 0,
            value: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
            name: [0; PARAM_NAME_LEN],
            text: [0; PARAM_TEXT_LEN],
            detail: [0; PARAM_TEXT_LEN],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usable_requires_flags_and_finite_values() {
        let mut s = VesselState {
            validity: validity::ALL,
            ..Default::default()
        };
        assert!(s.is_usable(validity::ALL));
        s.eta[5] = f64::NAN;
        assert!(!s.is_usable(validity::ALL));
        assert!(s.is_usable(validity::POSITION));
        s.eta[5] = 0.0;
        s.validity |= validity::STALE;
        assert!(!s.is_usable(validity::POSITION));
        s.validity = validity::POSITION;
        assert!(!s.is_usable(validity::ALL));
    }

    #[test]
    fn raw_enums_never_trust_shared_memory() {
        assert_eq!(StateSource::from_raw(2), StateSource::Basin);
        assert_eq!(StateSource::from_raw(77), StateSource::Unknown);
        assert_eq!(SetpointMode::from_raw(1), Some(SetpointMode::PositionHold));
        assert_eq!(SetpointMode::from_raw(9), None);
    }

    #[test]
    fn loop_name_is_cut_on_a_char_boundary() {
        let mut h = LoopHealth::default();
        h.set_name("controller");
        assert_eq!(h.name(), "controller");
        let long = "é".repeat(40);
        h.set_name(&long);
        assert_eq!(h.name().len(), 32);
        assert!(h.name().chars().all(|c| c == 'é'));
    }
}

/// Which stage an external process serves ([`StageRequest::stage`]).
pub mod external_stage {
    /// The motion controller: the reply's `tau` is used.
    pub const MOTION_CONTROLLER: u32 = 0;
    /// The thrust allocator: the reply's `thrust_n` and `azimuth_rad` are used.
    pub const ALLOCATOR: u32 = 1;
}

/// One cycle's inputs for a stage served by another process, published by the controller each
/// cycle the external stage is selected. Frames and units as in `docs/stages.md`: poses in {n}
/// (m, m, rad), velocities in {b} (m/s, m/s, rad/s), forces in {b} (N, N, N·m).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct StageRequest {
    pub header: MessageHeader,
    /// The controller cycle; the reply must carry the same number.
    pub cycle: u64,
    /// [`external_stage`]: which stage is asked.
    pub stage: u32,
    pub thruster_count: u32,
    /// Vessel time of the state regulated on (s) and the controller step h (vessel s).
    pub vessel_time_s: f64,
    pub step_s: f64,
    /// Wall-clock budget for the reply (s): a reply later than this is not used.
    pub budget_s: f64,
    /// Pose to regulate, {n}: the measurement, or the prediction while dead reckoning.
    pub pose: [f64; 3],
    /// 1 when `eta_hat`, `nu_hat` and `bias_hat` hold an estimate (an estimator runs).
    pub estimate_valid: u32,
    /// Bit k set: the allocation saturated DOF k last cycle.
    pub saturated: u32,
    pub eta_hat: [f64; 3],
    pub nu_hat: [f64; 3],
    /// Estimated slowly varying load, {n} (N, N, N·m).
    pub bias_hat: [f64; 3],
    /// Reference filter output, {n}.
    pub reference_position: [f64; 3],
    pub reference_velocity: [f64; 3],
    pub reference_acceleration: [f64; 3],
    /// The operator's setpoint, {n} (m, m, rad).
    pub setpoint: [f64; 3],
    /// diag(M_RB + A(0)): kg, kg, kg·m².
    pub inertia: [f64; 3],
    /// Allocator only: the demanded τ in {b}.
    pub demand: [f64; 3],
    /// Thrusters deselected after a failure (bit i = thruster i).
    pub deselected: u32,
    pub reserved: u32,
    /// The command in force (N, rad in each thruster's representation).
    pub thrust_n: [f64; MAX_THRUSTERS],
    pub azimuth_rad: [f64; MAX_THRUSTERS],
    /// This step's allowed change per thruster, relative to the command in force.
    pub thrust_step_min_n: [f64; MAX_THRUSTERS],
    pub thrust_step_max_n: [f64; MAX_THRUSTERS],
    pub azimuth_step_min_rad: [f64; MAX_THRUSTERS],
    pub azimuth_step_max_rad: [f64; MAX_THRUSTERS],
    /// Thruster positions in {b} (m) and ratings (N).
    pub thruster_x_m: [f64; MAX_THRUSTERS],
    pub thruster_y_m: [f64; MAX_THRUSTERS],
    pub max_thrust_n: [f64; MAX_THRUSTERS],
}

/// An external stage's answer to a [`StageRequest`] (or, with `cycle` 0, its heartbeat: a
/// stage announces itself before it can be selected, and keeps announcing while idle).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct StageReply {
    pub header: MessageHeader,
    /// The request's cycle (0: heartbeat).
    pub cycle: u64,
    /// [`external_stage`]: which stage answers.
    pub stage: u32,
    pub thruster_count: u32,
    /// Motion controller: τ in {b} (N, N, N·m).
    pub tau: [f64; 3],
    /// Allocator: the next command (N, rad).
    pub thrust_n: [f64; MAX_THRUSTERS],
    pub azimuth_rad: [f64; MAX_THRUSTERS],
}
