//! The DP pipeline of one controller cycle: state estimator → reference filter → motion
//! controller → thrust allocation, with the stale-input policy around it. No I/O: the process
//! feeds it the newest state, setpoint and thruster feedback and publishes what it returns, and
//! test campaigns call it in-process, so there is exactly one copy of the algorithm.
//!
//! Estimation ([`crate::observer`]): with an estimator, P acts on the LF pose η̂, D on ν̂ minus
//! the reference velocity, and the estimated bias is fed forward as the integral action; with
//! `none`, the PID sees the measurement (the seed paper's loop).
//!
//! Stale input (docs/realtime.md): a state older than `stale.after_s` (host timestamp), flagged
//! stale, invalid, or with a non-finite pose is not used. With an estimator the controller then
//! regulates on its prediction for `stale.dead_reckoning_s` (dead reckoning); then the last
//! command is held for `stale.hold_s`, thrust ramps to zero over `stale.ramp_down_s`, and the
//! latched alarm [`alarm::POSITION_REFERENCE_LOST`] is raised. A dropout that ends during dead
//! reckoning or the hold keeps the integrator, the reference and the estimate; after a ramp the
//! reference and the estimator restart from the measured pose and the integrator from zero.

use std::fmt::Write as _;

use shared_types::frames::{ned_to_body_planar, wrap_to_pi};
use shared_types::time::age_s;
use shared_types::{
    command_flags, validity, ControllerTelemetry, InputState, Setpoint, SetpointMode, StageRequest,
    StateEstimate, ThrustCommand, ThrusterFeedback, VesselState,
};

use crate::allocation::{
    Actuation, AllocationOutcome, AllocationSettings, AllocationSetupError, AllocationStatus,
    Allocator, StepBounds, ThrustCapacity, ThrusterGeometry,
};
use crate::observer::{Estimate, EstimatorKind, ObserverModel, StateEstimator};
use crate::params::{ControllerParams, ParamInput, ParamTable, Reason, ReferenceFilterKind};
use crate::pid::{body_error, Pid};
use crate::reference::{ReferenceDof, ReferenceFilter};
use crate::stage::external::{Exchange, ExternalLink};
use crate::stage::safety::{self, Verdict};
use crate::stage::{
    AllocationInput, AllocationStage, Choice, MotionControlStage, MotionControllerKind,
    MotionInput, Registry, StageSetup,
};

/// Latched alarm bits in [`ControllerTelemetry::alarms`] (declared beside the telemetry, which
/// every reader of it needs; the controller raises them).
pub use shared_types::alarm;

/// Fraction of the thrust capacity in a DOF that the reference filter may ask for to
/// accelerate the vessel; the rest is left for the environment and for correcting errors.
pub const REFERENCE_THRUST_FRACTION: f64 = 0.5;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Input {
    /// No usable state yet since start-up.
    NeverHad,
    Fresh,
    /// Stale for `cycles`; regulating on the estimator's prediction.
    DeadReckoning {
        cycles: u64,
    },
    /// Stale for `cycles` of the hold; holding the last command.
    Holding {
        cycles: u64,
    },
    /// Ramping the held command down.
    Ramping {
        cycles: u64,
        from: Actuation,
    },
    /// Ramp finished: zero thrust until the state returns.
    Stopped,
}

/// Stage outputs the safety layer did not pass, since start-up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StageFaults {
    /// A reference filter's output was not finite (the reference was held).
    pub invalid_reference: u64,
    /// The motion controller's τ was not finite or absurd (the previous command was held).
    pub invalid_demand: u64,
    /// The allocator's command was not finite (the previous command was held).
    pub invalid_command: u64,
    /// The allocator's command was beyond a thruster's limits (clamped to them).
    pub clamped_command: u64,
}

/// External-stage failures since start-up (each made the built-in stage take over).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExternalFaults {
    /// No reply to the cycle within the budget while the stage was alive.
    pub late: u64,
    /// A reply of the wrong stage or size, non-finite, beyond a thruster's limits, or absurd
    /// (a τ beyond 10× the thrust capacity).
    pub invalid: u64,
    /// No reply and no heartbeat: the stage is gone.
    pub lost: u64,
}

/// Everything one cycle consumes: each field but the state is what arrived since the last
/// cycle (None: nothing new); the state is the newest so far. Applied in this order: setpoint, thruster feedback, wind, then
/// the cycle runs on `state` (the newest state so far) at host time `now_ns`.
#[derive(Debug, Clone, Copy, Default)]
pub struct CycleInputs<'a> {
    pub state: Option<&'a VesselState>,
    pub setpoint: Option<&'a Setpoint>,
    pub feedback: Option<&'a ThrusterFeedback>,
    pub wind: Option<WindMeasurement>,
    /// Host monotonic time (ns) the inputs' ages are judged by.
    pub now_ns: u64,
}

impl<'a> CycleInputs<'a> {
    /// Inputs with a state only (nothing else new).
    pub fn state(state: Option<&'a VesselState>, now_ns: u64) -> Self {
        Self {
            state,
            now_ns,
            ..Default::default()
        }
    }
}

/// A wind measurement: mean speed (m/s) and the direction it blows towards in {n} (rad),
/// taken at host time `host_time_ns`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindMeasurement {
    pub speed_m_s: f64,
    pub towards_rad: f64,
    pub host_time_ns: u64,
}

impl WindMeasurement {
    /// The wind in an environment-truth message (the sim's anemometer).
    pub fn from_truth(e: &shared_types::EnvironmentTruth) -> Self {
        Self {
            speed_m_s: e.wind_speed_m_s,
            towards_rad: e.wind_direction_rad,
            host_time_ns: e.header.host_time_ns,
        }
    }
}

/// What one cycle produces.
#[derive(Debug, Clone, Copy)]
pub struct CycleOutput {
    pub command: ThrustCommand,
    pub telemetry: ControllerTelemetry,
    pub estimate: StateEstimate,
}

pub struct DpController {
    h_s: f64,
    table: ParamTable,
    params: ControllerParams,
    revision: u64,
    reference: ReferenceFilter,
    pid: Pid,
    allocator: Allocator,
    mode: SetpointMode,
    setpoint: [f64; 3],
    /// An operator setpoint has been received (else the first measured pose is held).
    setpoint_given: bool,
    hold_position_on_start: bool,
    input: Input,
    alarms: u32,
    /// Vessel time at which each alarm bit latched (NaN while it is not latched).
    alarm_latched_at_s: [f64; shared_types::ALARM_SLOTS],
    last_outcome: Option<AllocationOutcome>,
    command: Actuation,
    /// Time the estimate, control and allocation stages (the live process does; in-process
    /// campaigns and replays do not, so their outputs stay the same bytes).
    time_stages: bool,
    /// Wall ns of the last step's estimate, control and allocation stages.
    stage_ns: [u64; 3],
    cycle: u64,
    rejected_setpoints: u64,
    last_refusal: u32,
    /// Vessel time of the newest state seen (0 before the first).
    vessel_time_s: f64,
    /// Start the reference filter from the measured pose at the next fresh state.
    restart_reference: bool,
    estimator: StateEstimator,
    estimate: Estimate,
    /// Thrust the thrusters deliver by the lag model ({b} force computed from it), and the
    /// newest thruster feedback with its host time.
    delivered: Actuation,
    feedback: Option<(Actuation, u64)>,
    force_input: [f64; 3],
    /// Thrust capacity per DOF, intact and with each single thruster deselected (found at
    /// start-up, not in the loop).
    capacity: ThrustCapacity,
    /// Thrusters deselected after a reported failure (bit i = thruster i), and those the
    /// newest feedback reports failed.
    deselected: u32,
    faulted: u32,
    /// Whether the states' vessel time still moves.
    state_changes: shared_types::time::ChangeWatch,
    /// The vessel's wind model, and the newest measured wind (speed m/s, direction it blows
    /// towards in {n} rad, host time), for the wind feed-forward.
    wind_model: Option<vessel_model::WindModel>,
    wind: Option<(f64, f64, u64)>,
    /// The stage implementations this controller can select, and one instance of every
    /// plug-in (built before the loop, so switching allocates nothing).
    registry: &'static Registry,
    motion_plugins: Vec<Box<dyn MotionControlStage>>,
    allocation_plugins: Vec<Box<dyn AllocationStage>>,
    reference_plugins: Vec<Box<dyn crate::stage::ReferenceStage>>,
    stage_faults: StageFaults,
    /// Links to the stages other processes serve, and what takes over when one fails.
    external_motion: Option<Box<dyn ExternalLink>>,
    external_allocator: Option<Box<dyn ExternalLink>>,
    fallback_motion: Choice<MotionControllerKind>,
    fallback_allocator: Choice<crate::allocation::AllocatorKind>,
    external_faults: ExternalFaults,
    /// A lock-step exchange timed out: the run must stop (campaigns check it).
    external_fatal: bool,
}

/// Why `external` cannot be selected now.
fn not_alive(stage: &str) -> Reason {
    let mut r = Reason::new();
    let _ = write!(
        r,
        "no external {stage} is alive (no heartbeat within 1 s): start it before selecting `external`"
    );
    r
}

/// Flags a state must have to be used.
const NEEDED: u32 = validity::POSITION | validity::ATTITUDE;

impl DpController {
    /// A controller stepping `h_s` of vessel time per cycle. With `hold_position_on_start`, the
    /// first measured pose becomes the setpoint until the operator gives one; otherwise the
    /// controller starts in standby.
    /// `model` is the vessel's low-frequency model for the estimators and for checking the
    /// reference filter's limits against the thrust capacity.
    /// The stages are those of the installed registry ([`crate::stage::registry`]).
    pub fn new(
        thrusters: Vec<ThrusterGeometry>,
        params: ControllerParams,
        h_s: f64,
        hold_position_on_start: bool,
        model: ObserverModel,
    ) -> Result<Self, AllocationSetupError> {
        Self::with_registry(
            thrusters,
            params,
            h_s,
            hold_position_on_start,
            model,
            crate::stage::registry(),
        )
    }

    /// [`Self::new`] with the stages of `registry` (`params` must have been made with it).
    pub fn with_registry(
        thrusters: Vec<ThrusterGeometry>,
        params: ControllerParams,
        h_s: f64,
        hold_position_on_start: bool,
        model: ObserverModel,
        registry: &'static Registry,
    ) -> Result<Self, AllocationSetupError> {
        let capacity = ThrustCapacity::of(&thrusters, &params.allocation)?;
        Self::with_capacity(
            thrusters,
            params,
            h_s,
            hold_position_on_start,
            model,
            registry,
            capacity,
        )
    }

    /// [`Self::with_registry`] with a thrust capacity found before, which must be
    /// `ThrustCapacity::of(&thrusters, &params.allocation)`: many controllers of one vessel and
    /// allocation settings (a campaign's runs) find it once.
    pub fn with_capacity(
        thrusters: Vec<ThrusterGeometry>,
        params: ControllerParams,
        h_s: f64,
        hold_position_on_start: bool,
        model: ObserverModel,
        registry: &'static Registry,
        capacity: ThrustCapacity,
    ) -> Result<Self, AllocationSetupError> {
        let table = ParamTable::with_registry(&thrusters, model.inertia, registry);
        let crate::stage::StageInstances {
            motion: mut motion_plugins,
            allocators: mut allocation_plugins,
            reference_filters: mut reference_plugins,
        } = registry.instantiate(&StageSetup {
            thrusters: &thrusters,
            model,
            step_s: h_s,
        });
        let allocator = Allocator::new(thrusters)?;
        let command = *allocator.actuation();
        for m in &mut motion_plugins {
            m.activate();
        }
        for a in &mut allocation_plugins {
            a.activate(&command);
        }
        for r in &mut reference_plugins {
            r.activate([0.0; 3]);
        }
        let estimator = StateEstimator::new(model, &params.observer);
        Ok(Self {
            h_s,
            table,
            params,
            revision: 0,
            reference: ReferenceFilter::at_rest([0.0; 3]),
            pid: Pid::default(),
            allocator,
            mode: if hold_position_on_start {
                SetpointMode::PositionHold
            } else {
                SetpointMode::Standby
            },
            setpoint: [0.0; 3],
            setpoint_given: false,
            hold_position_on_start,
            input: Input::NeverHad,
            alarms: 0,
            alarm_latched_at_s: [f64::NAN; shared_types::ALARM_SLOTS],
            last_outcome: None,
            command,
            time_stages: false,
            stage_ns: [0; 3],
            cycle: 0,
            rejected_setpoints: 0,
            last_refusal: 0,
            vessel_time_s: 0.0,
            restart_reference: true,
            estimator,
            estimate: Estimate::default(),
            delivered: command,
            feedback: None,
            force_input: [0.0; 3],
            capacity,
            deselected: 0,
            faulted: 0,
            state_changes: Default::default(),
            wind_model: None,
            wind: None,
            registry,
            motion_plugins,
            allocation_plugins,
            reference_plugins,
            stage_faults: StageFaults::default(),
            external_motion: None,
            external_allocator: None,
            fallback_motion: Choice::Builtin(MotionControllerKind::Pid),
            fallback_allocator: Choice::Builtin(crate::allocation::AllocatorKind::TaylorQp),
            external_faults: ExternalFaults::default(),
            external_fatal: false,
        })
    }

    /// Connects the stage `stage` ([`shared_types::external_stage`]) to another process: it
    /// can then be selected as `external` while alive.
    pub fn attach_external(&mut self, stage: u32, link: Box<dyn ExternalLink>) {
        if stage == shared_types::external_stage::ALLOCATOR {
            self.external_allocator = Some(link);
        } else {
            self.external_motion = Some(link);
        }
    }

    /// External-stage failures since start-up.
    pub fn external_faults(&self) -> ExternalFaults {
        self.external_faults
    }

    /// A lock-step exchange with an external stage timed out (the run cannot go on).
    pub fn external_fatal(&self) -> bool {
        self.external_fatal
    }

    /// Counts `what`, latches the alarm and hands the stage back to its built-in fallback.
    fn external_failed(&mut self, stage: u32, what: Exchange) {
        match what {
            Exchange::Late => self.external_faults.late += 1,
            Exchange::Lost => self.external_faults.lost += 1,
            Exchange::Fatal => {
                self.external_faults.lost += 1;
                self.external_fatal = true;
            }
            Exchange::Reply(_) | Exchange::Flooded => self.external_faults.invalid += 1,
        }
        self.latch(alarm::EXTERNAL_STAGE_FAILED, self.vessel_time_s);
        if stage == shared_types::external_stage::ALLOCATOR {
            self.params.allocator = self.fallback_allocator;
            // The built-in allocator continues from what is commanded.
            self.allocator.set_actuation(self.command);
        } else {
            self.params.motion_controller = self.fallback_motion;
            self.reset_motion_control();
        }
    }

    /// The request for an external stage this cycle.
    fn external_request(&self, stage: u32, pose: [f64; 3], saturated: [bool; 3]) -> StageRequest {
        let thrusters = self.allocator.thrusters();
        let e = &self.estimate;
        let mut r = StageRequest {
            cycle: self.cycle,
            stage,
            thruster_count: thrusters.len() as u32,
            vessel_time_s: self.vessel_time_s,
            step_s: self.h_s,
            budget_s: self.params.external_budget_ms * 1e-3,
            pose,
            estimate_valid: (self.params.estimator != EstimatorKind::None) as u32,
            saturated: (0..3)
                .filter(|k| saturated[*k])
                .fold(0, |m, k| m | (1 << k)),
            eta_hat: e.eta,
            nu_hat: e.nu,
            bias_hat: e.bias,
            reference_position: self.reference.position,
            reference_velocity: self.reference.velocity,
            reference_acceleration: self.reference.acceleration,
            setpoint: self.setpoint,
            inertia: self.estimator.model().inertia,
            deselected: self.deselected,
            thrust_n: self.command.thrust_n,
            azimuth_rad: self.command.azimuth_rad,
            ..Default::default()
        };
        r.header.vessel_time_s = self.vessel_time_s;
        for (i, t) in thrusters.iter().enumerate() {
            r.thruster_x_m[i] = t.x_m;
            r.thruster_y_m[i] = t.y_m;
            r.max_thrust_n[i] = t.max_thrust_n;
        }
        r
    }

    fn external_budget(&self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(self.params.external_budget_ms * 1e-3)
    }

    /// The external motion controller's τ for this cycle, or None when it failed (then the
    /// built-in fallback has taken over).
    fn external_demand(&mut self, pose: [f64; 3], saturated: [bool; 3]) -> Option<[f64; 3]> {
        let stage = shared_types::external_stage::MOTION_CONTROLLER;
        let request = self.external_request(stage, pose, saturated);
        let budget = self.external_budget();
        let what = match self.external_motion.as_mut() {
            Some(link) => link.exchange(&request, budget),
            None => Exchange::Lost,
        };
        match what {
            Exchange::Reply(r) if r.stage == stage && self.demand_is_sane(&r.tau) => Some(r.tau),
            other => {
                self.external_failed(stage, other);
                None
            }
        }
    }

    /// The external allocator's command for this cycle, when it replied in time with one
    /// within every limit; else None (the built-in fallback has taken over).
    fn external_command(
        &mut self,
        tau: [f64; 3],
        bounds: &StepBounds,
        previous: &Actuation,
    ) -> Option<Actuation> {
        let stage = shared_types::external_stage::ALLOCATOR;
        let mut request = self.external_request(stage, self.estimate.eta, [false; 3]);
        request.demand = tau;
        request.thrust_step_min_n = bounds.du_min;
        request.thrust_step_max_n = bounds.du_max;
        request.azimuth_step_min_rad = bounds.da_min;
        request.azimuth_step_max_rad = bounds.da_max;
        let budget = self.external_budget();
        let what = match self.external_allocator.as_mut() {
            Some(link) => link.exchange(&request, budget),
            None => Exchange::Lost,
        };
        let n = previous.count;
        if let Exchange::Reply(r) = what {
            if r.stage == stage && r.thruster_count as usize == n {
                let mut a = *previous;
                a.thrust_n[..n].copy_from_slice(&r.thrust_n[..n]);
                a.azimuth_rad[..n].copy_from_slice(&r.azimuth_rad[..n]);
                let (_, verdict) =
                    safety::enforce(self.allocator.thrusters(), bounds, previous, &a);
                if verdict == Verdict::Passed {
                    return Some(a);
                }
            }
        }
        self.external_failed(stage, what);
        None
    }

    /// A demand a stage other than the built-in ones returned is usable: finite, and within
    /// 10× the thrust capacity per DOF (beyond that it is garbage, not saturation).
    fn demand_is_sane(&self, tau: &[f64; 3]) -> bool {
        let c = self.capacity.intact;
        (0..3).all(|k| tau[k].is_finite() && tau[k].abs() <= 10.0 * c[k].max(1.0))
    }

    /// One controller cycle: takes what arrived since the last one (in [`CycleInputs`]'s
    /// order), then estimates, regulates, allocates and applies the safety layer. Every user of
    /// the controller — the process, campaigns, capability, windows and replay — runs this.
    pub fn run_cycle(&mut self, inputs: &CycleInputs<'_>) -> CycleOutput {
        if let Some(sp) = inputs.setpoint {
            self.apply_setpoint(sp);
        }
        if let Some(fb) = inputs.feedback {
            self.apply_feedback(fb);
        }
        if let Some(w) = inputs.wind {
            self.apply_wind(w.speed_m_s, w.towards_rad, w.host_time_ns);
        }
        self.step(inputs.state, inputs.now_ns)
    }

    /// Stage outputs the safety layer did not pass, since start-up.
    pub fn stage_faults(&self) -> StageFaults {
        self.stage_faults
    }

    /// The stage implementations this controller selects from.
    pub fn registry(&self) -> &'static Registry {
        self.registry
    }

    /// The reference starts at rest at `pose`, in every reference filter.
    fn reset_reference(&mut self, pose: [f64; 3]) {
        self.reference.reset(pose);
        for r in &mut self.reference_plugins {
            r.activate(pose);
        }
    }

    /// Reference plug-in `i` serves this cycle; a non-finite output is not taken (the
    /// reference holds, and the alarm latches).
    fn plugin_reference(&mut self, i: usize) {
        let limits = self.reference_limits();
        let entry = &self.registry.reference_filters()[i];
        let input = crate::stage::ReferenceInput {
            cycle: self.cycle,
            step_s: self.h_s,
            setpoint: self.setpoint,
            limits: &limits,
        };
        let r = self.reference_plugins[i].update(&input, entry.values(&self.params.stage_values));
        let finite = r
            .position
            .iter()
            .chain(&r.velocity)
            .chain(&r.acceleration)
            .all(|v| v.is_finite());
        if finite {
            self.reference.position = r.position;
            self.reference.velocity = r.velocity;
            self.reference.acceleration = r.acceleration;
        } else {
            self.stage_faults.invalid_reference += 1;
            self.latch(alarm::STAGE_OUTPUT_INVALID, self.vessel_time_s);
        }
    }

    /// Every motion controller starts afresh (mode change, long loss, standby).
    fn reset_motion_control(&mut self) {
        self.pid.reset();
        for m in &mut self.motion_plugins {
            m.activate();
        }
    }

    /// The position reference is back after a short loss.
    fn resume_motion_control(&mut self) {
        self.pid.restart_derivative();
        for m in &mut self.motion_plugins {
            m.resume();
        }
    }

    /// Estimator restarts forced by a jump of the measurement or a non-finite estimate.
    pub fn estimator_resets(&self) -> u64 {
        self.estimator.resets()
    }

    /// Thrust capacity per DOF in pure X (N), Y (N) and N (N·m), as the allocator finds it
    /// with the thrusters now selected (with two or more deselected, the least of their single
    /// failures: a bound from above).
    pub fn capacity(&self) -> [f64; 3] {
        self.capacity.with_deselected(self.deselected)
    }

    /// Thrusters deselected after a reported failure (bit i = thruster i).
    pub fn deselected_thrusters(&self) -> u32 {
        self.deselected
    }

    /// The vessel's wind load model (for `control.wind_feedforward`).
    pub fn set_wind_model(&mut self, model: vessel_model::WindModel) {
        self.wind_model = Some(model);
    }

    /// A wind measurement: mean speed (m/s) and the direction it blows towards in {n} (rad),
    /// taken at host time `host_ns`. Non-finite values are ignored.
    fn apply_wind(&mut self, speed_m_s: f64, towards_rad: f64, host_ns: u64) {
        if speed_m_s.is_finite() && speed_m_s >= 0.0 && towards_rad.is_finite() {
            self.wind = Some((speed_m_s, towards_rad, host_ns));
        }
    }

    /// The wind load to feed forward now: −ff × the model's load for the measured wind, while
    /// the measurement is fresh (1 s); zero otherwise.
    fn wind_feedforward(&self, now_ns: u64) -> [f64; 3] {
        let ff = self.params.control.wind_feedforward;
        let (Some(model), Some((speed, towards, at))) = (&self.wind_model, self.wind) else {
            return [0.0; 3];
        };
        if ff == 0.0 || age_s(at, now_ns) > 1.0 {
            return [0.0; 3];
        }
        let psi = self.estimate.eta[2];
        let (wu, wv) = ned_to_body_planar(psi, speed * towards.cos(), speed * towards.sin());
        let (u, v) = (self.estimate.nu[0], self.estimate.nu[1]);
        let f = model.load(u - wu, v - wv);
        [-ff * f[0], -ff * f[1], -ff * f[3]]
    }

    /// The newest thruster feedback (what the thrusters really deliver). While it is fresh
    /// and `observer.force_input` is `feedback`, it is the estimator's force input.
    fn apply_feedback(&mut self, fb: &ThrusterFeedback) {
        let n = (fb.thruster_count as usize).min(self.delivered.count);
        // A failed thruster is deselected at once (DP practice: a thruster in fault is taken
        // out of the allocation automatically; only the operator puts it back).
        self.faulted = shared_types::feedback_flags::faulted_thrusters(fb.flags) & ((1 << n) - 1);
        if self.faulted & !self.deselected != 0 {
            self.deselected |= self.faulted;
            self.latch(alarm::THRUSTER_DESELECTED, self.vessel_time_s);
        }
        if fb.flags & shared_types::feedback_flags::PLC_STATUS_INCONSISTENT != 0 {
            self.latch(alarm::PLC_STATUS_INCONSISTENT, self.vessel_time_s);
        }
        let mut a = self.delivered;
        for i in 0..n {
            a.thrust_n[i] = fb.thrust_n[i];
            a.azimuth_rad[i] = fb.azimuth_rad[i];
        }
        if n == self.delivered.count && a.is_finite() {
            self.feedback = Some((a, fb.header.host_time_ns));
        }
    }

    /// The reference filter's limits with the acceleration capped so that M·a stays within
    /// [`REFERENCE_THRUST_FRACTION`] of the thrust capacity (x and y share the weaker of surge
    /// and sway, since the filter works in {n} and the heading can be anything).
    fn reference_limits(&self) -> [ReferenceDof; 3] {
        let m = self.estimator.model().inertia;
        let c = self.capacity();
        let planar =
            (REFERENCE_THRUST_FRACTION * c[0] / m[0]).min(REFERENCE_THRUST_FRACTION * c[1] / m[1]);
        let yaw = REFERENCE_THRUST_FRACTION * c[2] / m[2];
        let mut r = self.params.reference;
        for (k, cap) in [planar, planar, yaw].into_iter().enumerate() {
            r[k].max_acceleration = r[k].max_acceleration.min(cap);
        }
        r
    }

    /// Advances the thrust lag model by one cycle and returns the {b} force the estimator
    /// should use: the fresh feedback, or the command through the lag.
    fn force_input(&mut self, now_ns: u64) -> [f64; 3] {
        let h = self.h_s;
        let thrusters = self.allocator.thrusters();
        for (i, t) in thrusters.iter().enumerate() {
            let a = if t.time_constant_s > 0.0 {
                (h / t.time_constant_s).min(1.0)
            } else {
                1.0
            };
            self.delivered.thrust_n[i] +=
                a * (self.command.thrust_n[i] - self.delivered.thrust_n[i]);
            self.delivered.azimuth_rad[i] = self.command.azimuth_rad[i];
        }
        let use_feedback = self.params.control.feedback_force_input
            && self
                .feedback
                .is_some_and(|(_, t)| age_s(t, now_ns) <= self.params.stale.stale_after_s);
        let source = match (&self.feedback, use_feedback) {
            (Some((a, _)), true) => *a,
            _ => self.delivered,
        };
        source.force(thrusters)
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    pub fn table(&self) -> &ParamTable {
        &self.table
    }

    pub fn revision(&self) -> u64 {
        self.revision
    }

    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    pub fn alarms(&self) -> u32 {
        self.alarms
    }

    pub fn allocator(&self) -> &Allocator {
        &self.allocator
    }

    pub fn step_s(&self) -> f64 {
        self.h_s
    }

    /// Times the estimate, control and allocation stages of each step ([`Self::stage_ns`]).
    pub fn time_stages(&mut self, on: bool) {
        self.time_stages = on;
    }

    /// Wall ns of the last step's estimate, control and allocation stages (0 unless
    /// [`Self::time_stages`] is on).
    pub fn stage_ns(&self) -> [u64; 3] {
        self.stage_ns
    }

    fn stage_clock(&self) -> u64 {
        if self.time_stages {
            shared_types::time::monotonic_ns()
        } else {
            0
        }
    }

    pub fn rejected_setpoints(&self) -> u64 {
        self.rejected_setpoints
    }

    /// Changes one parameter (validated; on error nothing changes). Takes effect at the next
    /// [`Self::step`]. Returns the new revision.
    // The reason is a fixed-size string on purpose: refusals happen inside the loop.
    #[allow(clippy::result_large_err)]
    pub fn set_param(&mut self, name: &str, value: ParamInput<'_>) -> Result<u64, Reason> {
        let (motion, allocator) = (self.params.motion_controller, self.params.allocator);
        self.table.set(&mut self.params, name, value)?;
        // An external stage is selected only while it is alive (PX4's offboard rule); what was
        // selected before is what takes over if it fails.
        if self.params.motion_controller == Choice::External && motion != Choice::External {
            if !self.external_motion.as_mut().is_some_and(|l| l.alive()) {
                self.params.motion_controller = motion;
                return Err(not_alive("motion controller"));
            }
            self.fallback_motion = motion;
        }
        if self.params.allocator == Choice::External && allocator != Choice::External {
            if !self.external_allocator.as_mut().is_some_and(|l| l.alive()) {
                self.params.allocator = allocator;
                return Err(not_alive("allocator"));
            }
            self.fallback_allocator = allocator;
        }
        if self.params.motion_controller != motion {
            // A newly selected motion controller starts from scratch.
            match self.params.motion_controller {
                Choice::Builtin(MotionControllerKind::Pid) => self.pid.reset(),
                Choice::Plugin(i) => self.motion_plugins[i].activate(),
                Choice::External => {}
            }
        }
        if self.params.allocator != allocator {
            match (allocator, self.params.allocator) {
                (_, Choice::Plugin(i)) => self.allocation_plugins[i].activate(&self.command),
                // The built-in allocator continues from what was commanded.
                (Choice::Plugin(_) | Choice::External, Choice::Builtin(_)) => {
                    self.allocator.set_actuation(self.command)
                }
                (_, Choice::External) | (Choice::Builtin(_), Choice::Builtin(_)) => {}
            }
        }
        self.revision += 1;
        Ok(self.revision)
    }

    /// [`Self::set_param`], returning the record the controller process publishes for it.
    #[allow(clippy::result_large_err)]
    pub fn change_param(
        &mut self,
        name: &str,
        value: ParamInput<'_>,
    ) -> Result<shared_types::ParameterChange, Reason> {
        let revision = self.set_param(name, value)?;
        let (number, text) = match value {
            ParamInput::Number(v) => (v, ""),
            ParamInput::Text(t) => (f64::NAN, t),
        };
        Ok(shared_types::ParameterChange::set(
            self.cycle + 1,
            revision,
            name,
            number,
            text,
        ))
    }

    /// Also re-selects the deselected thrusters whose fault has cleared in the feedback; one
    /// still failed stays out and its alarm latches again.
    pub fn reset_alarms(&mut self) {
        self.alarms = 0;
        self.alarm_latched_at_s = [f64::NAN; shared_types::ALARM_SLOTS];
        self.deselected &= self.faulted;
        if self.deselected != 0 {
            self.latch(alarm::THRUSTER_DESELECTED, self.vessel_time_s);
        }
    }

    /// Latches `bits`, noting the vessel time of those not latched already.
    fn latch(&mut self, bits: u32, vessel_time_s: f64) {
        for (i, at) in self.alarm_latched_at_s.iter_mut().enumerate() {
            if bits & !self.alarms & (1 << i) != 0 {
                *at = vessel_time_s;
            }
        }
        self.alarms |= bits;
    }

    /// Takes an operator setpoint. A non-finite one, an unknown mode, a heading beyond ±720°
    /// or a position farther than `setpoint.max_distance_m` from the vessel is refused (counted,
    /// alarmed, the reason in telemetry) and the previous setpoint stays.
    fn apply_setpoint(&mut self, sp: &Setpoint) -> bool {
        use shared_types::setpoint_refusal as why;
        let mode = SetpointMode::from_raw(sp.mode);
        let finite = sp.x_m.is_finite() && sp.y_m.is_finite() && sp.psi_rad.is_finite();
        let refusal = match mode {
            None => why::MALFORMED,
            Some(_) if !finite => why::MALFORMED,
            Some(_) if sp.psi_rad.abs() > 4.0 * std::f64::consts::PI => why::ABSURD_HEADING,
            Some(SetpointMode::PositionHold)
                if self.estimator.is_initialised()
                    && (sp.x_m - self.estimate.eta[0]).hypot(sp.y_m - self.estimate.eta[1])
                        > self.params.setpoint_max_distance_m =>
            {
                why::TOO_FAR
            }
            Some(_) => why::NONE,
        };
        let Some(mode) = mode.filter(|_| refusal == why::NONE) else {
            self.rejected_setpoints += 1;
            self.last_refusal = refusal;
            self.latch(alarm::BAD_SETPOINT, self.vessel_time_s);
            return false;
        };
        if mode != self.mode {
            // Mode change: the reference restarts from where the vessel is, without old integral.
            self.reset_motion_control();
            self.restart_reference = true;
        }
        self.mode = mode;
        self.setpoint = [sp.x_m, sp.y_m, wrap_to_pi(sp.psi_rad)];
        self.setpoint_given = true;
        true
    }

    /// One cycle. `state` is the newest state received so far (if any), `now_ns` the host
    /// monotonic time, for its age.
    fn step(&mut self, state: Option<&VesselState>, now_ns: u64) -> CycleOutput {
        self.cycle += 1;
        self.stage_ns = [0; 3];
        if let Some(t) = state
            .map(|s| s.header.vessel_time_s)
            .filter(|t| t.is_finite())
        {
            self.vessel_time_s = t;
        }
        let h = self.h_s;
        let stale_after = self.params.stale.stale_after_s;
        let frozen = state.is_some_and(|s| {
            self.state_changes
                .observe(s.header.vessel_time_s.to_bits(), now_ns)
                > stale_after
        });
        if frozen {
            self.latch(alarm::STATE_FROZEN, self.vessel_time_s);
        }
        let fresh = state.filter(|s| {
            !frozen && s.is_usable(NEEDED) && age_s(s.header.host_time_ns, now_ns) <= stale_after
        });
        let kind = self.params.estimator;
        let tau_in = self.force_input(now_ns);
        self.force_input = tau_in;
        let mut flags = 0;
        let mut outcome = None;
        match fresh {
            Some(s) => {
                let eta = [s.eta[0], s.eta[1], s.eta[5]];
                // A long loss (past the hold) restarts everything at the measurement; a short
                // one keeps the integral, the reference and the estimate.
                let long_loss = matches!(
                    self.input,
                    Input::NeverHad | Input::Ramping { .. } | Input::Stopped
                );
                if long_loss {
                    self.restart_reference = true;
                    self.reset_motion_control();
                    self.allocator.set_actuation(self.command);
                    self.estimator.reset(&eta, &self.params.observer);
                    if self.input == Input::NeverHad
                        && self.hold_position_on_start
                        && !self.setpoint_given
                    {
                        self.setpoint = eta;
                    }
                } else if self.input != Input::Fresh {
                    self.resume_motion_control();
                    self.allocator.set_actuation(self.command);
                }
                self.input = Input::Fresh;
                let t = self.stage_clock();
                self.estimate =
                    self.estimator
                        .update(kind, h, Some(&eta), tau_in, &self.params.observer);
                self.stage_ns[0] += self.stage_clock() - t;
                if self.restart_reference {
                    self.reset_reference(eta);
                    self.restart_reference = false;
                }
                outcome = self.regulate(eta, now_ns);
            }
            None => {
                let dr_cycles = (self.params.stale.dead_reckoning_s / h).round() as u64;
                let can_reckon = kind != EstimatorKind::None && self.estimator.is_initialised();
                self.input = match self.input {
                    Input::NeverHad => Input::NeverHad,
                    Input::Fresh if can_reckon && dr_cycles > 0 => {
                        Input::DeadReckoning { cycles: 1 }
                    }
                    Input::Fresh => Input::Holding { cycles: 1 },
                    Input::DeadReckoning { cycles } if cycles < dr_cycles && can_reckon => {
                        Input::DeadReckoning { cycles: cycles + 1 }
                    }
                    Input::DeadReckoning { .. } => Input::Holding { cycles: 1 },
                    Input::Holding { cycles } if (cycles as f64) * h < self.params.stale.hold_s => {
                        Input::Holding { cycles: cycles + 1 }
                    }
                    Input::Holding { .. } => {
                        self.latch(alarm::POSITION_REFERENCE_LOST, self.vessel_time_s);
                        Input::Ramping {
                            cycles: 0,
                            from: self.command,
                        }
                    }
                    Input::Ramping { cycles, from } => Input::Ramping {
                        cycles: cycles + 1,
                        from,
                    },
                    Input::Stopped => Input::Stopped,
                };
                if self.input != Input::NeverHad && self.estimator.is_initialised() {
                    // Keep predicting, so a short dropout resumes from a current estimate.
                    let t = self.stage_clock();
                    self.estimate =
                        self.estimator
                            .update(kind, h, None, tau_in, &self.params.observer);
                    self.stage_ns[0] += self.stage_clock() - t;
                }
                match self.input {
                    Input::DeadReckoning { .. } => {
                        flags |= command_flags::DEAD_RECKONING;
                        outcome = self.regulate(self.estimate.eta, now_ns);
                    }
                    Input::Holding { .. } => flags |= command_flags::HOLDING,
                    Input::Ramping { cycles, from } => {
                        let ramp = self.params.stale.ramp_down_s;
                        let left = if ramp > 0.0 {
                            (1.0 - (cycles + 1) as f64 * h / ramp).max(0.0)
                        } else {
                            0.0
                        };
                        for i in 0..from.count {
                            self.command.thrust_n[i] = from.thrust_n[i] * left;
                        }
                        flags |= command_flags::RAMPING_DOWN;
                        if left == 0.0 {
                            self.input = Input::Stopped;
                        }
                    }
                    Input::Stopped | Input::NeverHad => {
                        self.command.thrust_n = [0.0; shared_types::MAX_THRUSTERS]
                    }
                    Input::Fresh => {}
                }
            }
        }
        if !self.command.is_finite() {
            // Defensive: the allocator holds on bad input, so this should never happen.
            self.latch(alarm::NON_FINITE_OUTPUT, self.vessel_time_s);
            self.command = Actuation::idle(self.allocator.thrusters());
            self.allocator.set_actuation(self.command);
        }
        if self.alarms != 0 {
            flags |= command_flags::ALARM;
        }
        self.last_outcome = outcome.map(|(_, o)| o);
        self.output(state, fresh.is_some(), flags, outcome, now_ns)
    }

    /// Reference, motion control and allocation for one cycle at the pose `measured`
    /// (the measurement, or the prediction while dead reckoning).
    fn regulate(
        &mut self,
        measured: [f64; 3],
        now_ns: u64,
    ) -> Option<([f64; 3], AllocationOutcome)> {
        // A non-finite demand is counted by the allocator, which then holds.
        let h = self.h_s;
        match self.mode {
            SetpointMode::Standby => {
                self.reset_reference(measured);
                self.reset_motion_control();
                self.command.thrust_n = [0.0; shared_types::MAX_THRUSTERS];
                self.allocator.set_actuation(self.command);
                None
            }
            SetpointMode::PositionHold => {
                let t_control = self.stage_clock();
                match self.params.reference_filter {
                    Choice::Builtin(ReferenceFilterKind::ThirdOrder) => {
                        let limits = self.reference_limits();
                        self.reference.step(h, self.setpoint, &limits)
                    }
                    Choice::Plugin(i) => self.plugin_reference(i),
                    Choice::Builtin(ReferenceFilterKind::Off) | Choice::External => {
                        self.reference.reset(self.setpoint)
                    }
                }
                let saturated = self.saturated_dofs();
                let mut tau = self.motion_demand(measured, saturated);
                if !tau.iter().all(|t| t.is_finite()) {
                    // Never sent on: the allocation holds the previous command.
                    self.stage_faults.invalid_demand += 1;
                    self.latch(alarm::STAGE_OUTPUT_INVALID, self.vessel_time_s);
                }
                let wind = self.wind_feedforward(now_ns);
                for k in 0..3 {
                    tau[k] += wind[k];
                }
                let t_allocation = self.stage_clock();
                self.stage_ns[1] += t_allocation - t_control;
                let o = self.allocate(tau);
                self.stage_ns[2] += self.stage_clock() - t_allocation;
                tau = if tau.iter().all(|t| t.is_finite()) {
                    tau
                } else {
                    o.achieved
                };
                Some((tau, o))
            }
        }
    }

    /// The selected motion controller's demand. An external stage that fails hands over to its
    /// fallback (never external), which serves this same cycle.
    fn motion_demand(&mut self, pose: [f64; 3], saturated: [bool; 3]) -> [f64; 3] {
        match self.params.motion_controller {
            Choice::Builtin(MotionControllerKind::Pid) => self.pid_demand(pose, saturated),
            Choice::External => match self.external_demand(pose, saturated) {
                Some(tau) => tau,
                None => self.motion_demand(pose, saturated),
            },
            Choice::Plugin(i) => {
                let entry = &self.registry.motion_controllers()[i];
                let input = MotionInput {
                    cycle: self.cycle,
                    vessel_time_s: self.vessel_time_s,
                    step_s: self.h_s,
                    pose,
                    estimate: (self.params.estimator != EstimatorKind::None)
                        .then_some(&self.estimate),
                    reference_position: self.reference.position,
                    reference_velocity: self.reference.velocity,
                    reference_acceleration: self.reference.acceleration,
                    saturated,
                    model: self.estimator.model(),
                };
                let tau =
                    self.motion_plugins[i].update(&input, entry.values(&self.params.stage_values));
                // Absurd is as unusable as non-finite: both are held.
                if self.demand_is_sane(&tau) {
                    tau
                } else {
                    [f64::NAN; 3]
                }
            }
        }
    }

    /// The built-in PID's demand: on the measurement without an estimator (the seed paper's
    /// loop), else on the estimate with the bias fed forward.
    fn pid_demand(&mut self, measured: [f64; 3], saturated: [bool; 3]) -> [f64; 3] {
        let h = self.h_s;
        if self.params.estimator == EstimatorKind::None {
            let error = body_error(measured, self.reference.position);
            self.pid.step(h, error, None, &self.params.pid, saturated)
        } else {
            let e = &self.estimate;
            let psi = e.eta[2];
            let error = body_error(e.eta, self.reference.position);
            let v = self.reference.velocity;
            let (ur, vr) = ned_to_body_planar(psi, v[0], v[1]);
            let rate = [e.nu[0] - ur, e.nu[1] - vr, e.nu[2] - v[2]];
            let mut tau = self
                .pid
                .step(h, error, Some(rate), &self.params.pid, saturated);
            let (bx, by) = ned_to_body_planar(psi, e.bias[0], e.bias[1]);
            let ff = self.params.control.bias_feedforward;
            tau[0] -= ff * bx;
            tau[1] -= ff * by;
            tau[2] -= ff * e.bias[2];
            tau
        }
    }

    /// Allocates `tau` with the selected allocator, then passes its command through the safety
    /// layer ([`safety::enforce`]); the result is the new command.
    fn allocate(&mut self, tau: [f64; 3]) -> AllocationOutcome {
        let h = self.h_s;
        let settings = self.params.allocation.with_deselected(self.deselected);
        let previous = self.command;
        let bounds = StepBounds::new(self.allocator.thrusters(), &settings, &previous, h);
        let (proposed, builtin) = self.propose(tau, &settings, &bounds, &previous);
        let (command, verdict) =
            safety::enforce(self.allocator.thrusters(), &bounds, &previous, &proposed);
        match verdict {
            Verdict::Passed => {}
            Verdict::Clamped => self.stage_faults.clamped_command += 1,
            Verdict::Invalid => self.stage_faults.invalid_command += 1,
        }
        if verdict != Verdict::Passed {
            self.latch(alarm::STAGE_OUTPUT_INVALID, self.vessel_time_s);
        }
        if verdict != Verdict::Passed || builtin.is_none() {
            // The built-in allocator continues from what was really commanded.
            self.allocator.set_actuation(command);
        }
        self.command = command;
        match builtin {
            Some(o) if verdict == Verdict::Passed => o,
            _ => {
                let achieved = command.force(self.allocator.thrusters());
                let error = [0, 1, 2].map(|k| tau[k] - achieved[k]);
                AllocationOutcome {
                    status: AllocationStatus::Stage,
                    iterations: 0,
                    error,
                    achieved,
                    slack: error,
                }
            }
        }
    }

    /// The selected allocator's proposal for `tau` (with the built-in allocator's outcome when it
    /// answered). A non-finite demand is held; an external stage that fails hands over to its
    /// fallback (never external), which serves this same cycle.
    fn propose(
        &mut self,
        tau: [f64; 3],
        settings: &AllocationSettings,
        bounds: &StepBounds,
        previous: &Actuation,
    ) -> (Actuation, Option<AllocationOutcome>) {
        let finite = tau.iter().all(|t| t.is_finite());
        match self.params.allocator {
            Choice::Builtin(kind) => {
                let o = self.allocator.allocate(kind, tau, self.h_s, settings);
                (*self.allocator.actuation(), Some(o))
            }
            Choice::External | Choice::Plugin(_) if !finite => (*previous, None),
            Choice::External => match self.external_command(tau, bounds, previous) {
                Some(a) => (a, None),
                None => self.propose(tau, settings, bounds, previous),
            },
            Choice::Plugin(i) => {
                let entry = &self.registry.allocators()[i];
                let input = AllocationInput {
                    cycle: self.cycle,
                    step_s: self.h_s,
                    demand: tau,
                    thrusters: self.allocator.thrusters(),
                    previous,
                    bounds,
                    settings,
                    deselected: self.deselected,
                };
                let a = self.allocation_plugins[i]
                    .update(&input, entry.values(&self.params.stage_values));
                (a, None)
            }
        }
    }

    /// DOFs where the allocator could not deliver last cycle's demand (anti-windup).
    fn saturated_dofs(&self) -> [bool; 3] {
        let Some(o) = &self.last_outcome else {
            return [false; 3];
        };
        let floor = [1e3, 1e3, 6e4];
        let mut sat = [false; 3];
        for k in 0..3 {
            let demanded = o.achieved[k] + o.error[k];
            sat[k] = o.error[k].abs() > 0.02 * demanded.abs() + floor[k];
        }
        sat
    }

    fn output(
        &self,
        state: Option<&VesselState>,
        fresh: bool,
        flags: u32,
        outcome: Option<([f64; 3], AllocationOutcome)>,
        now_ns: u64,
    ) -> CycleOutput {
        let vessel_time_s = state
            .map(|s| s.header.vessel_time_s)
            .filter(|t| t.is_finite())
            .unwrap_or(0.0);
        let thrusters = self.allocator.thrusters();
        let mut command = ThrustCommand {
            controller_cycle: self.cycle,
            thruster_count: thrusters.len() as u32,
            flags: flags | command_flags::deselected(self.deselected),
            ..Default::default()
        };
        command.header.vessel_time_s = vessel_time_s;
        // The command derives from the state's measurement (0 without one: then it is its own).
        command.header.source_time_ns = state.map(|s| s.header.source_time_ns).unwrap_or(0);
        for i in 0..thrusters.len() {
            command.thrust_n[i] = self.command.thrust_n[i];
            command.azimuth_rad[i] = wrap_to_pi(self.command.azimuth_rad[i]);
        }
        let achieved = self.command.force(thrusters);
        let mut t = ControllerTelemetry {
            cycle: self.cycle,
            eta_desired: self.reference.position,
            eta_desired_rate: self.reference.velocity,
            tau_achieved: achieved,
            alarms: self.alarms,
            alarm_latched_at_s: self.alarm_latched_at_s,
            parameter_revision: self.revision,
            reference_filter: self.params.reference_filter.code(),
            motion_controller: self.params.motion_controller.code(),
            allocator: self.params.allocator.code(),
            setpoint: self.setpoint,
            mode: self.mode as u32,
            state_age_s: state
                .map(|s| age_s(s.header.host_time_ns, now_ns))
                .unwrap_or(f64::INFINITY),
            state_fresh: fresh as u32,
            estimator: self.params.estimator as u32,
            input_state: self.input_state() as u32,
            rejected_setpoints: self.rejected_setpoints.min(u32::MAX as u64) as u32,
            last_setpoint_refusal: self.last_refusal,
            ..Default::default()
        };
        t.header.vessel_time_s = vessel_time_s;
        match outcome {
            Some((tau, o)) => {
                t.tau_demanded = tau;
                t.allocation_slack = o.slack;
                t.allocation_status = o.status as u32;
                t.allocation_iterations = o.iterations;
            }
            None => {
                t.tau_demanded = achieved;
                t.allocation_status = AllocationStatus::Held as u32;
            }
        }
        let e = &self.estimate;
        let mut estimate = StateEstimate {
            cycle: self.cycle,
            eta: e.eta,
            nu: e.nu,
            bias: e.bias,
            wave: e.wave,
            innovation: e.innovation,
            wave_omega_rad_s: e.wave_omega_rad_s,
            force_input: self.force_input,
            estimator: self.params.estimator as u32,
            input_state: self.input_state() as u32,
            ..Default::default()
        };
        estimate.header.vessel_time_s = vessel_time_s;
        CycleOutput {
            command,
            telemetry: t,
            estimate,
        }
    }

    /// What this cycle regulated on, for telemetry.
    pub fn input_state(&self) -> InputState {
        match self.input {
            Input::NeverHad => InputState::NoState,
            Input::Fresh => InputState::Measured,
            Input::DeadReckoning { .. } => InputState::DeadReckoning,
            Input::Holding { .. } => InputState::Holding,
            Input::Ramping { .. } => InputState::RampingDown,
            Input::Stopped => InputState::Stopped,
        }
    }
}
