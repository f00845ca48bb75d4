//! The controller process: the DP pipeline ([`crate::dp`]) in a deadline-monitored loop.
//!
//! Subscribes: `VESSEL_STATE`, `SETPOINT`, `THRUSTER_FEEDBACK`, `ENVIRONMENT_TRUTH` (the measured
//! wind, for the optional wind feed-forward). Publishes: `THRUST_COMMAND`,
//! `CONTROLLER_TELEMETRY`, `STATE_ESTIMATE`, `LOOP_HEALTH`, and for recordings and replay
//! `SETPOINT_RECEIVED` (each setpoint taken), `CONTROLLER_CYCLE_INPUTS`, `PARAMETER_CHANGE`. Serves: `CONTROLLER_PARAMETERS` (list, get, set,
//! reset alarms), applied at the start of a cycle and answered in it.
//!
//! Fixed-rate mode runs one cycle per period of the wall clock (the set file's rate is
//! √λ / h in the basin, 1 / h in the sim). With `trigger = "state"` a cycle starts when the
//! state one step h newer than the last arrives, with a backup deadline at 1.5 periods that runs
//! the cycle (and so the stale-state policy) when none does. Lock-step mode runs one cycle per
//! received state, for the plant's lock-step mode.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use fixed_rate::{Flow, LockStepLoop, LoopArgs, Task, Tick};
use shared_types::config::{Trigger, VesselConfig};
use shared_types::ipc::{
    self, RpcServer, TopicPublisher, TopicSubscriber, CONTROLLER_PARAMETERS, CONTROLLER_TELEMETRY,
    LOOP_HEALTH, SETPOINT, STATE_ESTIMATE, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE,
};
use shared_types::time::monotonic_ns;
use shared_types::{
    param_kind, param_op, param_status, read_fixed_str, write_fixed_str, ControllerCycleInputs,
    ControllerTelemetry, ParamRequest, ParamResponse, ParameterChange, Setpoint, StateEstimate,
    ThrustCommand, ThrusterFeedback, VesselState,
};
use vessel_model::VesselModel;

use crate::allocation::ThrusterGeometry;
use crate::dp::{CycleInputs, DpController, WindMeasurement};
use crate::observer::ObserverModel;
use crate::params::{ControllerParams, ParamInput, ParamValue};
use crate::stage::external::{self, Waiting};

/// Default wall rate (Hz) for the default step: the sim's 1 / h.
pub const DEFAULT_RATE_HZ: f64 = 10.0;

#[derive(Debug, Clone, Args)]
pub struct ControllerArgs {
    #[command(flatten)]
    pub loop_args: LoopArgs,
    /// Vessel file.
    #[arg(long)]
    pub vessel: PathBuf,
    /// Parameter file applied at start (the format `holdfast param save` writes).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Plant file naming the vessel's BEM database: the estimator's low-frequency inertia
    /// M_RB + A(0) is read from it (the same file the plant simulator uses).
    #[arg(long)]
    pub plant_config: PathBuf,
    /// Controller step h in full-scale vessel time (s).
    #[arg(long, default_value_t = shared_types::config::DEFAULT_CONTROLLER_STEP_S)]
    pub step_s: f64,
    /// One cycle per received state instead of a fixed rate.
    #[arg(long)]
    pub lock_step: bool,
    /// Start in standby (zero thrust) instead of holding the first measured position.
    #[arg(long)]
    pub standby: bool,
}

/// The controller's ports and pipeline; the runtime ([`fixed_rate::run`]) calls one cycle per
/// loop iteration.
pub struct ControllerModule {
    dp: DpController,
    states: TopicSubscriber<VesselState>,
    setpoints: TopicSubscriber<Setpoint>,
    /// Each setpoint taken, re-published for the recorder ([`ipc::SETPOINT_RECEIVED`]).
    setpoints_received: TopicPublisher<Setpoint>,
    feedback: TopicSubscriber<ThrusterFeedback>,
    /// The measured wind (the sim's environment truth stands for an anemometer).
    wind: TopicSubscriber<shared_types::EnvironmentTruth>,
    commands: TopicPublisher<ThrustCommand>,
    telemetry: TopicPublisher<ControllerTelemetry>,
    estimates: TopicPublisher<StateEstimate>,
    /// What each cycle consumed and the parameter changes it applied (for replay).
    cycle_inputs: TopicPublisher<ControllerCycleInputs>,
    parameter_changes: TopicPublisher<ParameterChange>,
    parameters: RpcServer<ParamRequest, ParamResponse>,
    latest_state: Option<VesselState>,
    /// Vessel time of the state that last started a cycle (input-triggered mode).
    trigger_vessel_time_s: f64,
    /// One cycle per received state (the plant's lock-step mode).
    lock_step: bool,
    /// A second controller of the same vessel and parameters (stages selected alike, never
    /// connected to an external stage) whose cycle runs in the spin window before each state
    /// ([`Task::warm_up`]): the pipeline's code, branch history and shared tables are then
    /// warm when the state comes, instead of gone cold over a period asleep. Its outputs are
    /// dropped; it changes nothing the real controller computes.
    rehearsal: Option<DpController>,
}

impl ControllerModule {
    /// Opens the controller's ports on `node` around the pipeline `dp`.
    pub fn setup(
        dp: DpController,
        node: &ipc::IpcNode,
        lock_step: bool,
    ) -> Result<Self, ipc::IpcError> {
        Ok(Self {
            dp,
            states: VESSEL_STATE.subscriber(node)?,
            setpoints: SETPOINT.subscriber(node)?,
            setpoints_received: ipc::SETPOINT_RECEIVED.publisher(node)?,
            feedback: THRUSTER_FEEDBACK.subscriber(node)?,
            wind: ipc::ENVIRONMENT_TRUTH.subscriber(node)?,
            commands: THRUST_COMMAND.publisher(node)?,
            telemetry: CONTROLLER_TELEMETRY.publisher(node)?,
            estimates: STATE_ESTIMATE.publisher(node)?,
            cycle_inputs: ipc::CONTROLLER_CYCLE_INPUTS.publisher(node)?,
            parameter_changes: ipc::PARAMETER_CHANGE.publisher(node)?,
            parameters: CONTROLLER_PARAMETERS.server(node)?,
            latest_state: None,
            trigger_vessel_time_s: f64::NAN,
            lock_step,
            rehearsal: None,
        })
    }

    /// Rehearses each cycle on `rehearsal` before its state comes (see the field's doc).
    pub fn with_rehearsal(mut self, rehearsal: DpController) -> Self {
        self.rehearsal = Some(rehearsal);
        self
    }

    /// Input-triggered mode: waits at most `timeout` for the state that starts the next cycle,
    /// one step h (in vessel time) after the last such state, so a source publishing faster than
    /// 1 / h is decimated and the step stays exact. Returns its host time when it came. States
    /// in between are kept as the newest state; a state older than the last by more than a step
    /// (a restarted source) or without a finite time starts a cycle at once.
    fn wait_for_state(&mut self, timeout: Duration) -> Result<Option<u64>, ipc::IpcError> {
        self.states.wait(timeout)?;
        let Some(s) = self.states.latest()? else {
            return Ok(None);
        };
        self.latest_state = Some(s);
        let h = self.dp.step_s();
        let t = s.header.vessel_time_s;
        let last = self.trigger_vessel_time_s;
        // A quarter step of tolerance: a source's time may carry rounding or frame jitter.
        let due = !t.is_finite() || !last.is_finite() || t >= last + 0.75 * h || t < last - h;
        if !due {
            return Ok(None);
        }
        self.trigger_vessel_time_s = t;
        Ok(Some(s.header.host_time_ns))
    }

    /// Serves parameter requests, takes the newest setpoint and state, runs the pipeline and
    /// publishes. `woke_ns` is when the cycle started; the telemetry carries its compute time.
    fn cycle(
        &mut self,
        woke_ns: u64,
        lateness_ns: u64,
        deadline_misses: u64,
    ) -> Result<(), ipc::IpcError> {
        let vessel_time_s = self
            .latest_state
            .map(|s| s.header.vessel_time_s)
            .unwrap_or(0.0);
        let mut inputs = ControllerCycleInputs {
            cycle: self.dp.cycle() + 1,
            ..Default::default()
        };
        inputs.header.vessel_time_s = vessel_time_s;
        let t_parameters = monotonic_ns();
        let dp = &mut self.dp;
        let rehearsal = &mut self.rehearsal;
        let changes = &mut self.parameter_changes;
        let mut change_error = None;
        self.parameters.serve(|req| {
            let r = answer(dp, req);
            if let Some(x) = rehearsal
                .as_mut()
                .filter(|_| req.op == param_op::SET && r.status == param_status::OK)
            {
                // The same stages and values; an `external` it cannot take leaves it on the
                // stage that would take over.
                let _ = answer(x, req);
            }
            if let Some(mut c) = applied_change(dp, req, &r) {
                inputs.parameter_changes += 1;
                c.header.vessel_time_s = vessel_time_s;
                if let Err(e) = changes.publish(c) {
                    change_error = Some(e);
                }
            }
            r
        })?;
        if let Some(e) = change_error {
            return Err(e);
        }
        let t_receive = monotonic_ns();
        let setpoint = self.setpoints.latest()?;
        let feedback = self.feedback.latest()?;
        if let Some(fb) = &feedback {
            inputs.feedback_seq = fb.header.seq;
        }
        let wind = self.wind.latest()?;
        if let Some(w) = &wind {
            inputs.wind_seq = w.header.seq;
        }
        if let Some(s) = self.states.latest()? {
            self.latest_state = Some(s);
        }
        inputs.state_seq = self.latest_state.map(|s| s.header.seq).unwrap_or(0);
        inputs.now_ns = monotonic_ns();
        let received = inputs.now_ns - t_receive;
        let mut out = self.dp.run_cycle(&CycleInputs {
            state: self.latest_state.as_ref(),
            setpoint: setpoint.as_ref(),
            feedback: feedback.as_ref(),
            wind: wind.as_ref().map(WindMeasurement::from_truth),
            now_ns: inputs.now_ns,
        });
        inputs.header.vessel_time_s = out.command.header.vessel_time_s;
        let t_publish = monotonic_ns();
        if let Some(mut sp) = setpoint {
            sp.header.vessel_time_s = out.command.header.vessel_time_s;
            inputs.setpoint_seq = self.setpoints_received.publish(sp)?.seq;
        }
        self.commands.publish(out.command)?;
        self.estimates.publish(out.estimate)?;
        self.cycle_inputs.publish(inputs)?;
        let [estimate, control, allocation] = self.dp.stage_ns();
        out.telemetry.stage_ns = [
            received,
            estimate,
            control,
            allocation,
            monotonic_ns() - t_publish,
            t_receive - t_parameters,
        ];
        out.telemetry.wake_lateness_ns = lateness_ns;
        out.telemetry.deadline_misses = deadline_misses;
        out.telemetry.compute_time_ns = monotonic_ns().saturating_sub(woke_ns);
        self.telemetry.publish(out.telemetry)?;
        Ok(())
    }
}

/// Builds the pipeline from the vessel and the optional parameter file.
pub fn build_controller(args: &ControllerArgs) -> anyhow::Result<DpController> {
    if !(args.step_s.is_finite() && args.step_s > 0.0 && args.step_s <= 10.0) {
        anyhow::bail!("--step-s must be within (0, 10] s, got {}", args.step_s);
    }
    let vessel = VesselConfig::load(&args.vessel)?;
    let geometry = ThrusterGeometry::from_vessel(&vessel)
        .with_context(|| format!("{}", args.vessel.display()))?;
    let plant = VesselModel::load(&vessel, &args.plant_config)?;
    let model = ObserverModel::from_vessel_model(&vessel, &plant)?;
    let mut params = ControllerParams::defaults(&geometry);
    let table = crate::params::ParamTable::new(&geometry, model.inertia);
    if let Some(file) = &args.params {
        table.load_file(&mut params, file)?;
    }
    let mut dp = DpController::new(geometry, params, args.step_s, !args.standby, model)?;
    dp.set_wind_model(plant.wind);
    Ok(dp)
}

/// The estimator's model of `vessel`: M_RB + A(0) from the BEM database named in `plant`.
pub fn observer_model(
    vessel: &VesselConfig,
    plant: &std::path::Path,
) -> anyhow::Result<ObserverModel> {
    let model = VesselModel::load(vessel, plant)?;
    Ok(ObserverModel::from_vessel_model(vessel, &model)?)
}

impl Task for ControllerModule {
    type Error = ipc::IpcError;

    /// Lock-step: any new state starts the cycle. Input-triggered: the state one step newer
    /// ([`ControllerModule::wait_for_state`]).
    fn wait_for_input(&mut self, timeout: Duration) -> Result<Option<u64>, ipc::IpcError> {
        if self.lock_step {
            return Ok(self.states.wait(timeout)?.then(monotonic_ns));
        }
        self.wait_for_state(timeout)
    }

    fn run_cycle(&mut self, tick: &Tick) -> Result<Flow, ipc::IpcError> {
        self.cycle(tick.woke_ns, tick.lateness_ns, tick.deadline_misses)?;
        Ok(Flow::Continue)
    }

    fn vessel_time_s(&self) -> f64 {
        self.dp.cycle() as f64 * self.dp.step_s()
    }

    fn warm_up(&mut self) {
        let (Some(rehearsal), Some(last)) = (self.rehearsal.as_mut(), self.latest_state) else {
            return;
        };
        // The state it is waiting for, as far as is known: the last one, a step on, fresh.
        let mut next = last;
        next.header.vessel_time_s += rehearsal.step_s();
        next.header.host_time_ns = monotonic_ns();
        let _ = rehearsal.run_cycle(&CycleInputs {
            state: Some(&next),
            now_ns: next.header.host_time_ns,
            ..Default::default()
        });
    }
}

pub fn run(args: &ControllerArgs) -> anyhow::Result<()> {
    let options = args.loop_args.options("controller", DEFAULT_RATE_HZ)?;
    let mut dp = build_controller(args)?;
    dp.time_stages(true);
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node(&options.name, &ipc_config)?;
    // Either stage may be served by another process (`external`), selectable while it is alive.
    external::connect(&mut dp, &node, Waiting::Budget)?;
    let mut module = ControllerModule::setup(dp, &node, args.lock_step)?;
    if !args.lock_step && options.trigger == Trigger::State && !options.spin_margin.is_zero() {
        module = module.with_rehearsal(build_controller(args)?);
    }
    let health = LOOP_HEALTH.publisher(&node)?;
    println!(
        "[{}] step h = {} s (vessel time), {} thrusters, estimator {}, motion controller {}, allocator {}{}",
        options.name,
        module.dp.step_s(),
        module.dp.allocator().thrusters().len(),
        module.dp.params().estimator.name(),
        module
            .dp
            .registry()
            .motion_controller_name(module.dp.params().motion_controller),
        module.dp.registry().allocator_name(module.dp.params().allocator),
        if args.lock_step {
            ", lock-step"
        } else if options.trigger == Trigger::State {
            ", cycles start on each state one step newer (backup 1.5 periods)"
        } else {
            ""
        }
    );
    let finished = if args.lock_step {
        let rt = LockStepLoop::start(&options.name, "lock-step (one cycle per state)", health)
            .with_stop(options.stop.clone());
        fixed_rate::run_lock_step(rt, &mut module)
    } else {
        fixed_rate::run(&options, &mut module, health)?
    };
    let result = finished.report().context("controller cycle");
    let c = &module.dp.allocator().counters;
    let f = module.dp.stage_faults();
    let x = module.dp.external_faults();
    println!(
        "[{}] allocation: {} solved, {} accepted inexact, {} held, {} fallback, {} pseudo-inverse, {} bad demands; safety layer: {} invalid references, {} invalid demands, {} invalid commands, {} clamped; external stages: {} late, {} invalid, {} lost; {} setpoints refused; alarms {:#x}",
        options.name, c.solved, c.accepted_inexact, c.held, c.fallback, c.pseudo_inverse, c.bad_demand,
        f.invalid_reference, f.invalid_demand, f.invalid_command, f.clamped_command, x.late, x.invalid, x.lost,
        module.dp.rejected_setpoints(), module.dp.alarms()
    );
    result
}

/// The change `req` made, when it was an accepted set or alarm reset (for the recording).
fn applied_change(
    dp: &DpController,
    req: &ParamRequest,
    r: &ParamResponse,
) -> Option<ParameterChange> {
    use shared_types::parameter_change_op as op;
    if r.status != param_status::OK {
        return None;
    }
    let (cycle, revision) = (dp.cycle() + 1, dp.revision());
    let c = match req.op {
        param_op::SET => ParameterChange::set(
            cycle,
            revision,
            read_fixed_str(&req.name),
            req.value,
            read_fixed_str(&req.text),
        ),
        param_op::RESET_ALARMS => ParameterChange {
            cycle,
            revision,
            op: op::RESET_ALARMS,
            ..Default::default()
        },
        _ => return None,
    };
    Some(c)
}

/// Answers one parameter request. Runs inside the loop: writes only fixed-size buffers.
fn answer(dp: &mut DpController, req: &ParamRequest) -> ParamResponse {
    let mut r = ParamResponse {
        count: dp.table().specs().len() as u32,
        revision: dp.revision(),
        ..Default::default()
    };
    let name = read_fixed_str(&req.name);
    match req.op {
        param_op::DESCRIBE | param_op::GET => {
            let spec = if req.op == param_op::DESCRIBE {
                dp.table().specs().get(req.index as usize)
            } else {
                dp.table().find(name)
            };
            let Some(spec) = spec else {
                r.status = param_status::UNKNOWN_NAME;
                write_fixed_str(
                    &mut r.detail,
                    "no such parameter (see `holdfast param list`)",
                );
                return r;
            };
            describe(dp, spec, &mut r);
        }
        param_op::SET => {
            let text = read_fixed_str(&req.text);
            let input = if text.is_empty() {
                ParamInput::Number(req.value)
            } else {
                ParamInput::Text(text)
            };
            match dp.set_param(name, input) {
                Ok(rev) => {
                    r.status = param_status::OK;
                    r.revision = rev;
                    r.applied_cycle = dp.cycle() + 1;
                    if let Some(spec) = dp.table().find(name) {
                        describe(dp, spec, &mut r);
                        r.status = param_status::OK;
                    }
                }
                Err(why) => {
                    r.status = if dp.table().find(name).is_some() {
                        param_status::REJECTED
                    } else {
                        param_status::UNKNOWN_NAME
                    };
                    write_fixed_str(&mut r.name, name);
                    write_fixed_str(&mut r.detail, &why);
                }
            }
        }
        param_op::RESET_ALARMS => {
            dp.reset_alarms();
            r.status = param_status::OK;
        }
        _ => write_fixed_str(&mut r.detail, "unknown operation"),
    }
    r
}

fn describe(dp: &DpController, spec: &crate::params::ParamSpec, r: &mut ParamResponse) {
    r.status = param_status::OK;
    r.index = dp
        .table()
        .specs()
        .iter()
        .position(|s| s.id == spec.id)
        .unwrap_or(0) as u32;
    write_fixed_str(&mut r.name, &spec.name);
    r.min = spec.min;
    r.max = spec.max;
    let mut detail = crate::params::Reason::new();
    let _ = write!(detail, "{}", spec.description);
    match dp.table().get(dp.params(), spec.id) {
        ParamValue::Number(v) => {
            r.kind = param_kind::NUMBER;
            r.value = v;
            write_fixed_str(&mut r.text, spec.unit);
            if let ParamValue::Number(d) = spec.default {
                let _ = write!(detail, " (default {})", crate::params::readable(d));
            }
        }
        ParamValue::Choice(c) => {
            r.kind = param_kind::CHOICE;
            write_fixed_str(&mut r.text, c);
            let _ = write!(detail, " (one of");
            for (i, ch) in spec.choices.iter().enumerate() {
                let _ = write!(detail, "{} {ch}", if i > 0 { "," } else { "" });
            }
            if let ParamValue::Choice(d) = spec.default {
                let _ = write!(detail, "; default {d}");
            }
            let _ = write!(detail, ")");
        }
    }
    write_fixed_str(&mut r.detail, &detail);
}
