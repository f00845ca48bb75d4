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
use fixed_rate::health::HealthReporter;
use fixed_rate::{FixedRateLoop, LockStepLoop, LoopArgs};
use shared_types::ipc::{
    self, ENVIRONMENT_TRUTH, LOOP_HEALTH, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE,
};
use shared_types::time::{age_s, monotonic_ns};
use shared_types::ThrustCommand;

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

pub fn run(args: &PlantArgs) -> anyhow::Result<()> {
    let options = args.loop_args.options("plant-sim", DEFAULT_RATE_HZ)?;
    let dt_s = if args.lock_step {
        args.dt_s
    } else {
        options.period.as_secs_f64()
    };
    let mut plant = Plant::from_files(
        &args.vessel,
        &args.plant_config,
        args.environment.as_deref(),
        dt_s,
    )
    .with_context(|| format!("setting up the plant from {}", args.plant_config.display()))?;
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node(&options.name, &ipc_config)?;
    let mut commands = THRUST_COMMAND.subscriber(&node)?;
    let mut states = VESSEL_STATE.publisher(&node)?;
    let mut feedback = THRUSTER_FEEDBACK.publisher(&node)?;
    let mut truth = ENVIRONMENT_TRUTH.publisher(&node)?;
    let health_pub = LOOP_HEALTH.publisher(&node)?;
    println!(
        "[{}] 6-DOF Cummins model, {} thrusters, step {dt_s} s{}{}",
        options.name,
        plant.thruster_count(),
        if args.lock_step { ", lock-step" } else { "" },
        args.environment
            .as_ref()
            .map(|e| format!(", environment {}", e.display()))
            .unwrap_or_default()
    );
    let mut publish = |plant: &Plant| -> anyhow::Result<()> {
        states.publish(plant.state())?;
        feedback.publish(plant.feedback())?;
        truth.publish(plant.truth())?;
        Ok(())
    };
    let result = if args.lock_step {
        let substeps = (args.command_period_s / dt_s).round().max(1.0) as usize;
        let mut rt = LockStepLoop::start(
            &options.name,
            "lock-step (one controller period per command)",
            health_pub,
        );
        publish(&plant)?;
        let mut started = false;
        let mut cmd = None;
        let result = (|| -> anyhow::Result<()> {
            loop {
                let next = rt.wait(|timeout| -> anyhow::Result<bool> {
                    let woke = commands.wait(timeout)?;
                    cmd = commands.latest()?;
                    // Until the controller answers, the first state goes out again (it may have
                    // missed it while starting).
                    if cmd.is_none() && !woke && !started {
                        publish(&plant)?;
                    }
                    Ok(cmd.is_some())
                })?;
                let Some(c) = cmd.filter(|_| next) else { break };
                started = true;
                plant.command(&c);
                for _ in 0..substeps {
                    plant.step();
                }
                publish(&plant)?;
            }
            rt.finish_cycle()?;
            Ok(())
        })();
        // The summary also when the loop ended on an error.
        println!("{}", rt.summary());
        result
    } else {
        if args.command_timeout_ms == 0 {
            anyhow::bail!("--command-timeout-ms must be > 0");
        }
        let timeout_s = args.command_timeout_ms as f64 / 1e3;
        let mut rt = FixedRateLoop::start(&options)?;
        let mut health = HealthReporter::new(health_pub, rt.period_ns(), 1.0);
        let mut result = Ok(());
        let mut last_command: Option<ThrustCommand> = None;
        let mut timed_out = false;
        let mut cycles = shared_types::time::ChangeWatch::default();
        while let Some(_tick) = rt.wait() {
            let cycle = (|| -> anyhow::Result<()> {
                if let Some(cmd) = commands.latest()? {
                    plant.command(&cmd);
                    last_command = Some(cmd);
                }
                if let Some(c) = &last_command {
                    // Old, or frozen: new samples whose controller cycle stopped moving.
                    let now = monotonic_ns();
                    let stale = age_s(c.header.host_time_ns, now) > timeout_s
                        || cycles.observe(c.controller_cycle, now) > timeout_s;
                    if stale {
                        // Zero thrust, azimuths where they were; the thrusters' lag applies.
                        let mut zero = *c;
                        zero.thrust_n = [0.0; shared_types::MAX_THRUSTERS];
                        plant.command(&zero);
                    }
                    if stale && !timed_out {
                        eprintln!(
                            "[{}] ALARM: thrust commands stopped or froze (older than {} ms): zero thrust, as the basin gateway does",
                            options.name, args.command_timeout_ms
                        );
                    } else if !stale && timed_out {
                        eprintln!("[{}] thrust commands are back", options.name);
                    }
                    timed_out = stale;
                }
                plant.step();
                publish(&plant)?;
                health.cycle(&rt, plant.vessel_time_s())?;
                Ok(())
            })();
            if let Err(e) = cycle {
                result = Err(e.context("plant-sim cycle"));
                break;
            }
        }
        rt.finish_cycle();
        println!("{}", rt.summary());
        result
    };
    println!(
        "[{}] rejected thrust commands: {}, non-finite steps refused: {}",
        options.name,
        plant.rejected_commands(),
        plant.non_finite_steps()
    );
    result
}
