//! The hw-gateway process: the basin side of the platform. Three loops, each a module run by
//! the fixed-rate runtime on its own thread and iceoryx2 node, sharing only atomics and one
//! stop token (any loop ending ends the others):
//! - position ([`position`]): QTM frames → `VESSEL_STATE`, one cycle per frame;
//! - thrusters ([`thrusters`]): `THRUST_COMMAND` → PLC registers → `THRUSTER_FEEDBACK`, one
//!   cycle per command, the PLC rate as the backup;
//! - operator ([`operator`]): serves `THRUSTER_CONTROL` at the set's rate.
//!
//! The set's real-time settings for the gateway (priority, core) go to the position and
//! thruster loops, which carry the frame → PLC path; the operator loop runs under SCHED_OTHER.
//! Each publishes its `LOOP_HEALTH`.

mod operator;
mod position;
mod thrusters;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use anyhow::Context;
use clap::Args;
use fixed_rate::{signals, LoopArgs, LoopOptions, StopToken};
use shared_types::config::{Trigger, VesselConfig};
use shared_types::froude::FroudeScale;
use shared_types::ipc::{self, LOOP_HEALTH};

use crate::config::GatewayConfig;
use crate::plc::link::{OperatorState, PlcScaling};
use operator::OperatorModule;
use position::{PositionModule, QtmCounters};
use thrusters::{PlcTotals, ThrusterModule};

pub const DEFAULT_RATE_HZ: f64 = 20.0;

#[derive(Debug, Clone, Args)]
pub struct GatewayArgs {
    #[command(flatten)]
    pub loop_args: LoopArgs,
    /// Vessel file.
    #[arg(long)]
    pub vessel: PathBuf,
    /// Gateway file (QTM, basin frame, scale, PLC).
    #[arg(long)]
    pub gateway_config: PathBuf,
    /// Override the QTM host:port of the gateway file (e.g. an emulator).
    #[arg(long)]
    pub qtm_addr: Option<SocketAddr>,
    /// Override the PLC host:port of the gateway file.
    #[arg(long)]
    pub plc_addr: Option<SocketAddr>,
}

/// Options of the position or thruster loop: input-triggered at `period`, with the real-time
/// settings the set gives the gateway (these two carry the frame → PLC path), stopped by the
/// gateway's shared token.
fn io_loop_options(name: &str, period: std::time::Duration, gateway: &LoopOptions) -> LoopOptions {
    LoopOptions {
        name: name.to_string(),
        period,
        spin_margin: std::time::Duration::ZERO,
        trigger: Trigger::State,
        ..gateway.clone()
    }
}

/// The position loop's thread body.
fn position_loop(
    cfg: GatewayConfig,
    counters: Arc<QtmCounters>,
    gateway: LoopOptions,
) -> anyhow::Result<()> {
    let name = "hw-gateway-qtm";
    let node = ipc::create_node(name, &ipc::config_for_prefix(&ipc::prefix_from_env())?)?;
    let options = io_loop_options(name, PositionModule::period(&cfg), &gateway);
    let mut module = PositionModule::setup(cfg, counters, &node)?;
    fixed_rate::run(&options, &mut module, LOOP_HEALTH.publisher(&node)?)?.report()
}

/// The thruster loop's thread body.
fn thruster_loop(
    cfg: GatewayConfig,
    vessel: VesselConfig,
    op: Arc<OperatorState>,
    gateway: LoopOptions,
) -> anyhow::Result<PlcTotals> {
    let name = "hw-gateway-plc";
    let node = ipc::create_node(name, &ipc::config_for_prefix(&ipc::prefix_from_env())?)?;
    let options = io_loop_options(name, ThrusterModule::period(&cfg), &gateway);
    let mut module = ThrusterModule::setup(&cfg, &vessel, op, &node)?;
    fixed_rate::run(&options, &mut module, LOOP_HEALTH.publisher(&node)?)?.report()?;
    Ok(module.totals())
}

/// Spawns a gateway loop that trips `stop` when it ends, however it ends.
fn spawn_loop<R: Send + 'static>(
    name: &str,
    stop: &StopToken,
    body: impl FnOnce() -> anyhow::Result<R> + Send + 'static,
) -> anyhow::Result<std::thread::JoinHandle<anyhow::Result<R>>> {
    let stop = stop.clone();
    Ok(std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            let r = body();
            stop.stop();
            r
        })?)
}

pub fn run(args: &GatewayArgs) -> anyhow::Result<()> {
    let options = args.loop_args.options("hw-gateway", DEFAULT_RATE_HZ)?;
    let vessel = VesselConfig::load(&args.vessel)?;
    let mut cfg = GatewayConfig::load(&args.gateway_config)?;
    if let Some(a) = args.qtm_addr {
        (cfg.qtm.host, cfg.qtm.port) = (a.ip().to_string(), a.port());
    }
    if let Some(a) = args.plc_addr {
        (cfg.plc.host, cfg.plc.port) = (a.ip().to_string(), a.port());
    }
    // Validate the PLC side before starting anything.
    PlcScaling::new(
        FroudeScale::new(cfg.scale.lambda, cfg.scale.gamma)?,
        &vessel.thrusters,
        cfg.plc.thruster.clone(),
        cfg.scale.model_water_density_kg_m3,
    )
    .map_err(|e| anyhow::anyhow!("{}: plc.thruster: {e}", args.gateway_config.display()))?;
    signals::install_stop_handlers();
    let counters = Arc::new(QtmCounters::default());
    let op = Arc::new(OperatorState::default());
    let stop = &options.stop;
    let qtm = {
        let (cfg, counters, o) = (cfg.clone(), counters.clone(), options.clone());
        spawn_loop("qtm", stop, move || position_loop(cfg, counters, o))?
    };
    let plc = {
        let (cfg, vessel, op, o) = (cfg.clone(), vessel.clone(), op.clone(), options.clone());
        spawn_loop("plc", stop, move || thruster_loop(cfg, vessel, op, o))?
    };
    println!(
        "[{}] λ = {}, γ = {}; QTM {}:{} body `{}`; PLC {}:{}; thrusters disabled: a PLC starts with its watchdog tripped, so `holdfast thrusters reset`, then `holdfast thrusters enable`",
        options.name, cfg.scale.lambda, cfg.scale.gamma, cfg.qtm.host, cfg.qtm.port, cfg.qtm.body, cfg.plc.host, cfg.plc.port
    );
    let result = (|| -> anyhow::Result<()> {
        let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
        let node = ipc::create_node(&options.name, &ipc_config)?;
        let mut module = OperatorModule::setup(op.clone(), &node)?;
        // Operator requests are not on the frame → PLC path: no priority, no core of theirs.
        let operator = LoopOptions {
            priority: None,
            core: None,
            cpu_dma_latency: false,
            ..options.clone()
        };
        fixed_rate::run(&operator, &mut module, LOOP_HEALTH.publisher(&node)?)?.report()?;
        Ok(())
    })();
    // The gateway's three loops share one token: the QTM and PLC threads stop with this one.
    stop.stop();
    let qtm_result = qtm
        .join()
        .map_err(|_| anyhow::anyhow!("QTM thread panicked"))?;
    let plc_result = plc
        .join()
        .map_err(|_| anyhow::anyhow!("PLC thread panicked"))?;
    let c = &counters;
    println!(
        "[{}] QTM: {} datagrams, {} malformed, {} not from the QTM stream, {} out of order or replayed, {} without the body, {} frames with the body unseen; states published: {} valid, {} stale, {} invalid; {} reconnects",
        options.name,
        c.datagrams.load(Ordering::Relaxed),
        c.parse_errors.load(Ordering::Relaxed),
        c.foreign.load(Ordering::Relaxed),
        c.out_of_order.load(Ordering::Relaxed),
        c.body_missing.load(Ordering::Relaxed),
        c.unseen.load(Ordering::Relaxed),
        c.published_valid.load(Ordering::Relaxed),
        c.published_stale.load(Ordering::Relaxed),
        c.published_invalid.load(Ordering::Relaxed),
        c.reconnects.load(Ordering::Relaxed)
    );
    qtm_result.context("QTM thread")?;
    let plc = plc_result.context("PLC thread")?;
    println!(
        "[{}] PLC: {} transactions, {} failures{}",
        options.name,
        plc.transactions,
        plc.failures,
        plc.last_error
            .map(|l| format!(" (last: {l})"))
            .unwrap_or_default()
    );
    result
}
