//! The plant-sim process.
//!
//! Subscribes: `THRUST_COMMAND`. Publishes: `VESSEL_STATE`, `THRUSTER_FEEDBACK`,
//! `ENVIRONMENT_TRUTH`, `LOOP_HEALTH`.
//!
//! Real-time mode: one fixed step per period of the wall clock (vessel time = wall time), using
//! the newest command. Lock-step mode: advances exactly one controller period per received
//! command, as fast as the two processes can go; until the first command it re-publishes its
//! state every 100 ms so a controller started later can begin.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use std::time::Duration;

use fixed_rate::{Flow, LockStepLoop, LoopArgs, Task, Tick};
use shared_types::ipc::{
    self, TopicPublisher, TopicSubscriber, ENVIRONMENT_TRUTH, LOOP_HEALTH, THRUSTER_FEEDBACK,
    THRUST_COMMAND, VESSEL_STATE,
};
use shared_types::time::{age_s, monotonic_ns, ChangeWatch};
use shared_types::{EnvironmentTruth, ThrustCommand, ThrusterFeedback, VesselState};

use crate::plant::Plant;

/// Default plant rate (Hz): dt = 0.05 s, the step the time-domain hydrodynamics is accurate at.
pub const DEFAULT_RATE_HZ: f64 = 20.0;

#[derive(Debug, Clone, Args)]
pub struct PlantArgs {
    #[command(flatten)]
    pub loop_args: LoopArgs,
    /// Vessel file.
    #[arg(long)]
    pub vessel: PathBuf,
    /// Plant file (hydrodynamic data and added models).
    #[arg(long)]
    pub plant_config: PathBuf,
    /// Environment file (waves, wind, current); calm water without one.
    #[arg(long)]
    pub environment: Option<PathBuf>,
    /// Advance one controller period per received command instead of running in real time.
    #[arg(long)]
    pub lock_step: bool,
    /// Lock-step: the plant's own integration step (s).
    #[arg(long, default_value_t = 0.05)]
    pub dt_s: f64,
    /// Lock-step: the controller period each command stands for (s).
    #[arg(long, default_value_t = 0.1)]
    pub command_period_s: f64,
    /// Real time: a command older than this (wall ms) is replaced by zero thrust — as the
    /// basin gateway does (its `plc.command_timeout_ms`), so sim and basin fail the same way.
    #[arg(long, default_value_t = 500)]
    pub command_timeout_ms: u64,
}

/// How the plant advances: on the wall clock with the newest command, or one controller period
/// per received command.
enum Pace {
    RealTime {
        /// A command older than this (wall s), or frozen, becomes zero thrust.
        command_timeout_s: f64,
        last_command: Option<ThrustCommand>,
        timed_out: bool,
        cycles: ChangeWatch,
    },
    LockStep {
        /// Plant steps per command.
        substeps: usize,
        /// The command that started the cycle.
        command: Option<ThrustCommand>,
        /// A command came: the first state no longer needs re-publishing.
        started: bool,
    },
}

/// The plant's ports and model; the runtime calls one cycle per loop iteration.
pub struct PlantModule {
    name: String,
    plant: Plant,
    commands: TopicSubscriber<ThrustCommand>,
    states: TopicPublisher<VesselState>,
    feedback: TopicPublisher<ThrusterFeedback>,
    truth: TopicPublisher<EnvironmentTruth>,
    pace: Pace,
}

impl PlantModule {
    /// Loads the plant from `args` with its integration step `dt_s` and opens its ports.
    pub fn setup(
        args: &PlantArgs,
        name: &str,
        dt_s: f64,
        node: &ipc::IpcNode,
    ) -> anyhow::Result<Self> {
        let plant = Plant::from_files(
            &args.vessel,
            &args.plant_config,
            args.environment.as_deref(),
            dt_s,
        )
        .with_context(|| format!("setting up the plant from {}", args.plant_config.display()))?;
        let pace = if args.lock_step {
            Pace::LockStep {
                substeps: (args.command_period_s / dt_s).round().max(1.0) as usize,
                command: None,
                started: false,
            }
        } else {
            if args.command_timeout_ms == 0 {
                anyhow::bail!("--command-timeout-ms must be > 0");
            }
            Pace::RealTime {
                command_timeout_s: args.command_timeout_ms as f64 / 1e3,
                last_command: None,
                timed_out: false,
                cycles: ChangeWatch::default(),
            }
        };
        Ok(Self {
            name: name.to_string(),
            plant,
            commands: THRUST_COMMAND.subscriber(node)?,
            states: VESSEL_STATE.publisher(node)?,
            feedback: THRUSTER_FEEDBACK.publisher(node)?,
            truth: ENVIRONMENT_TRUTH.publisher(node)?,
            pace,
        })
    }

    fn publish(&mut self) -> Result<(), ipc::IpcError> {
        self.states.publish(self.plant.state())?;
        self.feedback.publish(self.plant.feedback())?;
        self.truth.publish(self.plant.truth())?;
        Ok(())
    }

    /// Real time: takes the newest command; an old or frozen one becomes zero thrust, as the
    /// basin gateway does.
    fn take_command(&mut self) -> Result<(), ipc::IpcError> {
        let Pace::RealTime {
            command_timeout_s,
            last_command,
            timed_out,
            cycles,
        } = &mut self.pace
        else {
            return Ok(());
        };
        if let Some(cmd) = self.commands.latest()? {
            self.plant.command(&cmd);
            *last_command = Some(cmd);
        }
        let Some(c) = last_command else {
            return Ok(());
        };
        // Old, or frozen: new samples whose controller cycle stopped moving.
        let now = monotonic_ns();
        let stale = age_s(c.header.host_time_ns, now) > *command_timeout_s
            || cycles.observe(c.controller_cycle, now) > *command_timeout_s;
        if stale {
            // Zero thrust, azimuths where they were; the thrusters' lag applies.
            let mut zero = *c;
            zero.thrust_n = [0.0; shared_types::MAX_THRUSTERS];
            self.plant.command(&zero);
        }
        if stale && !*timed_out {
            eprintln!(
                "[{}] ALARM: thrust commands stopped or froze (older than {} ms): zero thrust, as the basin gateway does",
                self.name,
                (*command_timeout_s * 1e3).round()
            );
        } else if !stale && *timed_out {
            eprintln!("[{}] thrust commands are back", self.name);
        }
        *timed_out = stale;
        Ok(())
    }
}

impl Task for PlantModule {
    type Error = ipc::IpcError;

    /// Lock-step: waits for a command. Until the controller answers, the first state goes out
    /// again every wait (it may have missed it while starting).
    fn wait_for_input(&mut self, timeout: Duration) -> Result<Option<u64>, ipc::IpcError> {
        let woke = self.commands.wait(timeout)?;
        let command = self.commands.latest()?;
        if let Pace::LockStep {
            command: c,
            started,
            ..
        } = &mut self.pace
        {
            *c = command;
            if command.is_none() && !woke && !*started {
                self.publish()?;
            }
        }
        Ok(command.map(|c| c.header.host_time_ns))
    }

    fn run_cycle(&mut self, _tick: &Tick) -> Result<Flow, ipc::IpcError> {
        match &mut self.pace {
            Pace::LockStep {
                substeps,
                command,
                started,
            } => {
                let Some(c) = command.take() else {
                    return Ok(Flow::Continue);
                };
                *started = true;
                self.plant.command(&c);
                for _ in 0..*substeps {
                    self.plant.step();
                }
            }
            Pace::RealTime { .. } => {
                self.take_command()?;
                self.plant.step();
            }
        }
        self.publish()?;
        Ok(Flow::Continue)
    }

    fn vessel_time_s(&self) -> f64 {
        self.plant.vessel_time_s()
    }
}

pub fn run(args: &PlantArgs) -> anyhow::Result<()> {
    let options = args.loop_args.options("plant-sim", DEFAULT_RATE_HZ)?;
    let dt_s = if args.lock_step {
        args.dt_s
    } else {
        options.period.as_secs_f64()
    };
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node(&options.name, &ipc_config)?;
    let mut module = PlantModule::setup(args, &options.name, dt_s, &node)?;
    let health = LOOP_HEALTH.publisher(&node)?;
    println!(
        "[{}] 6-DOF Cummins model, {} thrusters, step {dt_s} s{}{}",
        options.name,
        module.plant.thruster_count(),
        if args.lock_step { ", lock-step" } else { "" },
        args.environment
            .as_ref()
            .map(|e| format!(", environment {}", e.display()))
            .unwrap_or_default()
    );
    let finished = if args.lock_step {
        module.publish()?;
        let rt = LockStepLoop::start(
            &options.name,
            "lock-step (one controller period per command)",
            health,
        )
        .with_stop(options.stop.clone());
        fixed_rate::run_lock_step(rt, &mut module)
    } else {
        fixed_rate::run(&options, &mut module, health)?
    };
    let result = finished.report().context("plant-sim cycle");
    println!(
        "[{}] rejected thrust commands: {}, non-finite steps refused: {}",
        options.name,
        module.plant.rejected_commands(),
        module.plant.non_finite_steps()
    );
    result
}
