//! The bench command line, shared by the `bench` binary and `holdfast bench`.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use serde::Serialize;

use crate::ipc_latency::Transport;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Write every figure to this JSON file (schema: docs/bench.md, "bench JSON").
    #[arg(long, global = true)]
    pub json: Option<PathBuf>,
    #[command(subcommand)]
    pub cmd: BenchCmd,
}

#[derive(Debug, Subcommand)]
pub enum BenchCmd {
    /// Loop wake-up lateness of the fixed-rate runtime beside cyclictest.
    ///
    /// Interleaved rounds (each round: cyclictest at every interval, then every case, --seconds
    /// each), so host noise falls on both: per-round ratios to that round's cyclictest, their
    /// median and spread over the rounds, and the pooled distributions. Goal: the spread (half
    /// the interquartile range) of the p99 and p99.9 ratios within ±25 % of their median. Takes
    /// about rounds × seconds × (cases + intervals): 70 s with the defaults.
    Jitter {
        #[arg(long, default_value_t = 1000.0)]
        rate_hz: f64,
        /// The basin controller's wall rate, measured too (default: the controller's `rate_hz`
        /// in config/sets/basin.toml, 100 Hz: one cycle per QTM frame).
        #[arg(long)]
        basin_rate_hz: Option<f64>,
        /// Interleaved rounds.
        #[arg(long, default_value_t = 10)]
        rounds: u32,
        /// Seconds per round for cyclictest (at each interval) and for each case.
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
        /// Every combination of FIFO / pinning / spin / cpu_dma_latency.
        #[arg(long)]
        all: bool,
    },
    /// Round trips between two processes: iceoryx2 (event, busy-poll), UDP, TCP.
    ///
    /// Interleaved passes (each pass: every transport in turn, rounds / passes round trips
    /// each), so host noise falls on all: the pooled distributions, and the per-pass ratios to
    /// iceoryx2-event with their median and spread over the passes (goal: the spread, half the
    /// interquartile range, within ±25 % of the median).
    Ipc {
        /// Round trips per transport, in all (split over the passes).
        #[arg(long, default_value_t = 20_000)]
        rounds: u64,
        /// Interleaved passes over the transports.
        #[arg(long, default_value_t = 10)]
        passes: u64,
        /// Pin the two processes to cores 0 and 1.
        #[arg(long)]
        pin: bool,
        /// One round trip per this many ms, as a loop of that period sees its input (0: back
        /// to back).
        #[arg(long, default_value_t = 0.0)]
        pace_ms: f64,
    },
    /// External-stage round trip (the controller's own exchange) against a Rust server and the
    /// Python example, beside the raw iceoryx2 round trip of the same run.
    External {
        #[arg(long, default_value_t = 2000)]
        rounds: u64,
        /// One exchange per this many ms (the controller's period is 100).
        #[arg(long, default_value_t = 10.0)]
        pace_ms: f64,
        /// Python interpreter with the `holdfast` package installed (`pip install ./python`);
        /// without it the Python server is left out.
        #[arg(long)]
        python: Option<String>,
    },
    /// The Rust external-stage server of `bench external` (started by it).
    #[command(hide = true)]
    StageServer,
    /// Controller cycle compute time per allocator, each estimator's update, and heap
    /// allocations per cycle.
    Controller {
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        /// Plant file naming the BEM database (the estimators' M = M_RB + A(0)).
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        #[arg(long, default_value_t = 20_000)]
        cycles: u64,
        /// Sleep this long between the allocators' cycles, as a live loop does (e.g. 100 with
        /// --cycles 300): shows the cost with caches gone cold between cycles.
        #[arg(long, default_value_t = 0)]
        pause_ms: u64,
    },
    /// Plant step cost and real-time factor.
    Plant {
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        #[arg(long, default_value = "config/environments/env1_45deg.toml")]
        environment: PathBuf,
        #[arg(long, default_value_t = 200_000)]
        steps: u64,
        #[arg(long, default_value_t = 0.05)]
        dt_s: f64,
    },
    /// A campaign's cost, report included, beside its goal: the first variant of the campaign
    /// file (the Env.1 sweep's default) in every direction; also the report from the
    /// recordings alone, the recordings' size, and the same runs recording nothing (the floor).
    Campaign {
        #[arg(long, default_value = "config/campaigns/position_keeping_sweep.toml")]
        file: PathBuf,
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// A DNV Level 3 analysis' cost in CPU seconds per simulated hour, beside its goal: verdicts
    /// only, intact, one direction, Beaufort rows up to --rows, one seed.
    Level3 {
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        #[arg(long, default_value = "config/controller/shuttle_tanker.toml")]
        controller_params: PathBuf,
        /// Where the environment comes from (deg from the bow).
        #[arg(long, default_value_t = 0.0)]
        direction_deg: f64,
        #[arg(long, default_value_t = 3)]
        rows: u8,
        /// Simulated time per run (s).
        #[arg(long, default_value_t = 1800.0)]
        duration_s: f64,
    },
    /// What recording costs per message and how many bytes a message takes, per topic.
    Recorder {
        #[arg(long, default_value_t = 20_000)]
        messages: u64,
    },
    /// Attach to a running set and report its loops and state → command latency.
    Live {
        #[arg(long, default_value_t = 10.0)]
        seconds: f64,
        /// Raw iceoryx2 event round trips measured after the window, for comparison (0: none).
        #[arg(long, default_value_t = 3000)]
        raw_rounds: u64,
        /// The set's Froude scale λ, to give latencies in vessel time too (1: the sim).
        #[arg(long, default_value_t = 1.0)]
        froude_scale: f64,
        /// The running set's file: during the window a raw round trip runs once per controller
        /// period, between the cores and just below the priorities of the state's source and
        /// the controller, as the set's own state → command hop does.
        #[arg(long, default_value = "config/sets/sim.toml")]
        set: PathBuf,
        #[arg(long, env = shared_types::ipc::PREFIX_ENV, default_value = shared_types::ipc::DEFAULT_PREFIX)]
        ipc_prefix: String,
    },
    /// The echo peer of `ipc` (started by it).
    #[command(hide = true)]
    IpcEcho {
        #[arg(long, value_enum)]
        transport: Transport,
        #[arg(long)]
        core: Option<usize>,
        #[arg(long)]
        priority: Option<i32>,
    },
}

fn emit<T: Serialize>(json: &Option<PathBuf>, table: String, value: &T) -> anyhow::Result<()> {
    print!("{table}");
    if let Some(f) = json {
        shared_types::files::write_atomically(f, serde_json::to_string_pretty(value)?)?;
        println!("figures written to {}", f.display());
    }
    Ok(())
}

/// The wall rate of the bundled basin set's controller.
fn basin_controller_rate_hz() -> anyhow::Result<f64> {
    let file = std::path::Path::new("config/sets/basin.toml");
    let set = shared_types::config::ProcessSetConfig::load(file)?;
    set.processes
        .iter()
        .find(|p| p.program == shared_types::config::Program::Controller)
        .map(|p| p.rate_hz)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{}: no controller process (give --basin-rate-hz)",
                file.display()
            )
        })
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    use crate::*;
    match args.cmd {
        BenchCmd::Jitter {
            rate_hz,
            basin_rate_hz,
            rounds,
            seconds,
            all,
        } => {
            let basin_rate_hz = match basin_rate_hz {
                Some(r) => r,
                None => basin_controller_rate_hz()?,
            };
            let r = jitter::measure(rate_hz, basin_rate_hz, rounds, seconds, all)?;
            emit(&args.json, jitter::table(&r), &r)
        }
        BenchCmd::Ipc {
            rounds,
            passes,
            pin,
            pace_ms,
        } => {
            if !(pace_ms.is_finite() && (0.0..=10_000.0).contains(&pace_ms)) {
                anyhow::bail!("--pace-ms must be within [0, 10000], got {pace_ms}");
            }
            let pace = (pace_ms > 0.0).then(|| std::time::Duration::from_secs_f64(pace_ms / 1e3));
            if passes == 0 || passes > rounds {
                anyhow::bail!("--passes must be within [1, --rounds ({rounds})], got {passes}");
            }
            let r = ipc_latency::measure(rounds, passes, pin, pace)?;
            emit(&args.json, ipc_latency::table(&r), &r)
        }
        BenchCmd::Controller {
            vessel,
            plant_config,
            cycles,
            pause_ms,
        } => {
            let r = controller_cost::measure(
                &vessel,
                &plant_config,
                cycles,
                std::time::Duration::from_millis(pause_ms),
            )?;
            emit(&args.json, controller_cost::table(&r), &r)
        }
        BenchCmd::Plant {
            vessel,
            plant_config,
            environment,
            steps,
            dt_s,
        } => {
            let r = plant_cost::measure(&vessel, &plant_config, &environment, steps, dt_s)?;
            emit(&args.json, plant_cost::table(&r), &r)
        }
        BenchCmd::Campaign {
            file,
            vessel,
            plant_config,
            threads,
        } => {
            let r = campaign_cost::campaign(
                &file,
                &vessel,
                &plant_config,
                threads.unwrap_or_else(cores),
            )?;
            emit(&args.json, campaign_cost::campaign_table(&r), &r)
        }
        BenchCmd::Level3 {
            vessel,
            plant_config,
            controller_params,
            direction_deg,
            rows,
            duration_s,
        } => {
            let r = campaign_cost::level3(
                &vessel,
                &plant_config,
                &controller_params,
                direction_deg,
                rows,
                duration_s,
            )?;
            emit(&args.json, campaign_cost::level3_table(&r), &r)
        }
        BenchCmd::Recorder { messages } => {
            let r = recorder_cost::measure(messages.max(1))?;
            emit(&args.json, recorder_cost::table(&r), &r)
        }
        BenchCmd::Live {
            seconds,
            raw_rounds,
            froude_scale,
            ipc_prefix,
            set,
        } => {
            let r = live::measure(&ipc_prefix, seconds, raw_rounds, froude_scale, &set)?;
            emit(&args.json, live::table(&r), &r)
        }
        BenchCmd::External {
            rounds,
            pace_ms,
            python,
        } => {
            if !(pace_ms.is_finite() && (0.1..=10_000.0).contains(&pace_ms)) {
                anyhow::bail!("--pace-ms must be within [0.1, 10000], got {pace_ms}");
            }
            let pace = std::time::Duration::from_secs_f64(pace_ms / 1e3);
            let r = external_latency::measure(rounds, pace, python.as_deref())?;
            emit(&args.json, external_latency::table(&r), &r)
        }
        BenchCmd::StageServer => external_latency::serve(),
        BenchCmd::IpcEcho {
            transport,
            core,
            priority,
        } => ipc_latency::echo(transport, ipc_latency::Placement { core, priority }),
    }
}
