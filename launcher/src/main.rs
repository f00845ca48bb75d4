use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use holdfast::supervisor::{self, Outcome};
use operator::{format_param, Operator};
use shared_types::SetpointMode;

#[derive(Parser)]
#[command(
    name = "holdfast",
    version,
    about = "Holdfast DP test platform: start a process set, operate it"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(clap::Args)]
struct SetArgs {
    /// Process-set file (default: config/sets/<set>.toml).
    #[arg(long)]
    set: Option<PathBuf>,
    /// iceoryx2 file prefix of this run; other tools attach with the same prefix.
    #[arg(long, env = shared_types::ipc::PREFIX_ENV, default_value = shared_types::ipc::DEFAULT_PREFIX)]
    ipc_prefix: String,
    /// Record every topic into this folder (MCAP files, rotated; the set's recorder process).
    #[arg(long)]
    record: Option<PathBuf>,
}

#[derive(clap::Args)]
struct AttachArgs {
    /// iceoryx2 file prefix of the run to talk to.
    #[arg(long, global = true, env = shared_types::ipc::PREFIX_ENV, default_value = shared_types::ipc::DEFAULT_PREFIX)]
    ipc_prefix: String,
}

#[derive(Subcommand)]
enum ParamCmd {
    /// Every parameter with its value, unit and range.
    List,
    /// One parameter.
    Get { name: String },
    /// Change a parameter while the controller runs (a number, or a choice's name).
    Set {
        name: String,
        #[arg(allow_hyphen_values = true)]
        value: String,
    },
    /// Write every parameter to a file that `--params` (or a set's controller_params) loads.
    Save { file: PathBuf },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ThrusterAction {
    Enable,
    Disable,
    Reset,
    Status,
}

#[derive(Subcommand)]
enum PlantCmd {
    /// Hydrostatics beside a hand calculation, natural periods beside free decays, RAOs beside
    /// regular-wave runs, long-wave limits, A(0) from the kernel, B(ω) ≥ 0, drift beside the
    /// full-reflection limit and 2∫S·D dω, the Munk moment, and a load table per direction.
    /// Exits 1 when a check fails.
    Check {
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        /// Sea state, wind and current of the drift rows and the load table.
        #[arg(long, default_value = "config/environments/env1_45deg.toml")]
        environment: PathBuf,
        /// Also write every row as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum Emulate {
    /// A QTM real-time server streaming a rigid body on a known trajectory.
    Qtm {
        #[arg(long, default_value_t = 22223)]
        port: u16,
        #[arg(long, default_value = "tanker")]
        body: String,
        #[arg(long, default_value_t = 100)]
        rate_hz: u32,
        /// Every this many seconds the body goes unseen for --dropout-ms (0 = never).
        #[arg(long, default_value_t = 0.0)]
        dropout_every_s: f64,
        #[arg(long, default_value_t = 0.0)]
        dropout_ms: f64,
    },
    /// A thruster PLC on Modbus/TCP with the default map and a latched heartbeat watchdog.
    Plc {
        #[arg(long, default_value_t = 1502)]
        port: u16,
        #[arg(long, default_value_t = 300)]
        watchdog_ms: u64,
        #[arg(long, default_value_t = 3000.0)]
        max_rpm: f64,
    },
}

#[derive(Subcommand)]
enum AlarmCmd {
    /// The latched alarms with the vessel time each latched at.
    List,
    /// Clear the controller's latched alarms.
    Reset,
}

/// What a campaign or comparison does with the recordings of an earlier run in its output
/// folder.
#[derive(clap::Args)]
struct EarlierArgs {
    /// Replace the recordings of an earlier run in the output folder.
    #[arg(long, conflicts_with = "resume")]
    replace: bool,
    /// Keep the complete recordings already in the output folder and make only the missing
    /// runs (an interrupted run continues).
    #[arg(long)]
    resume: bool,
}

impl EarlierArgs {
    fn earlier(&self) -> holdfast::output_folder::Earlier {
        use holdfast::output_folder::Earlier;
        if self.replace {
            Earlier::Replace
        } else if self.resume {
            Earlier::Resume
        } else {
            Earlier::Refuse
        }
    }
}

/// How a campaign treats its output folder, and which share of the runs it makes.
#[derive(clap::Args)]
struct FolderArgs {
    #[command(flatten)]
    earlier: EarlierArgs,
    /// Make only shard K of N of the runs (`--shard 2/8`), into the same output folder as the
    /// other shards (implies --resume); `holdfast report` then merges them.
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    shard: campaign::shard::Shard,
}

impl FolderArgs {
    fn earlier(&self) -> holdfast::output_folder::Earlier {
        use holdfast::output_folder::Earlier;
        match self.earlier.earlier() {
            Earlier::Refuse if !self.shard.is_all() => Earlier::Resume,
            e => e,
        }
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Start the sim set (plant simulator + controller) and run until Ctrl-C.
    Sim(SetArgs),
    /// Start the basin set (hardware gateway + controller) and run until Ctrl-C.
    Basin {
        #[command(flatten)]
        set: SetArgs,
        /// Rehearse without the basin: also start a QTM and a PLC emulator on 127.0.0.1 and
        /// point the gateway at them. Closed loop: the body QTM streams is the plant (the set's
        /// `plant_config`, its `environment` or calm water), moved by the emulated drives.
        #[arg(long)]
        dry_run: bool,
    },
    /// Run an emulator of a basin peer on 127.0.0.1 until Ctrl-C.
    #[command(subcommand)]
    Emulate(Emulate),
    /// The plant model against independent numbers (run this first on your own WAMIT files).
    #[command(subcommand)]
    Plant(PlantCmd),
    /// Basin thrusters: enable, disable, fault reset (explicit operator actions only).
    Thrusters {
        #[command(flatten)]
        attach: AttachArgs,
        #[arg(value_enum)]
        action: ThrusterAction,
    },
    /// Controller parameters of a running set.
    Param {
        #[command(flatten)]
        attach: AttachArgs,
        #[command(subcommand)]
        cmd: ParamCmd,
    },
    /// Give the controller a position-hold setpoint (full scale, in the NED frame).
    Setpoint {
        #[command(flatten)]
        attach: AttachArgs,
        /// North (m).
        #[arg(allow_hyphen_values = true)]
        x_m: f64,
        /// East (m).
        #[arg(allow_hyphen_values = true)]
        y_m: f64,
        /// Heading (degrees).
        #[arg(allow_hyphen_values = true)]
        psi_deg: f64,
        /// Standby instead of position hold (zero thrust).
        #[arg(long)]
        standby: bool,
    },
    /// One line on the running set: position, heading, setpoint, thrust, alarms.
    Status {
        #[command(flatten)]
        attach: AttachArgs,
        /// Repeat every second until Ctrl-C.
        #[arg(long)]
        watch: bool,
        /// Vessel file, for the thrusters' names.
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
    },
    /// Controller alarms.
    Alarms {
        #[command(flatten)]
        attach: AttachArgs,
        #[command(subcommand)]
        cmd: AlarmCmd,
    },
    /// Foxglove WebSocket console on a running set: live topics, parameters, setpoints,
    /// thruster services, alarms (open ws://localhost:8765 in Foxglove; layout
    /// docs/foxglove/holdfast.json). Runs until Ctrl-C.
    Console {
        #[command(flatten)]
        attach: AttachArgs,
        #[command(flatten)]
        args: console::ConsoleArgs,
    },
    /// The latency benchmarker (same as the `bench` binary; heap-allocation counting only there).
    Bench(bench::cli::BenchArgs),
    /// Run a campaign file in-process, faster than real time, across cores; then its report.
    Campaign {
        file: PathBuf,
        /// Output folder (recordings, metrics, plots, report).
        #[arg(long, default_value = "campaign-out")]
        out: PathBuf,
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        /// Parameter file for the runs, instead of the one the campaign (or its scenario) names.
        #[arg(long)]
        controller_params: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        folder: FolderArgs,
    },
    /// Controllers side by side: a campaign's directions run with each `--controller` over the
    /// same wave-and-gust seeds (the campaign's own variants are not used); then `compare.md`.
    Compare {
        /// The campaign file (its scenario, directions and parameter file).
        file: PathBuf,
        /// A controller to compare, `[LABEL=]SPEC` (at least two): SPEC is a parameter file
        /// (`*.toml`, in place of the campaign's), overrides `name=value,...` on top of the
        /// campaign's parameters (`algorithm.allocator=pseudo-inverse,pid.kp_x=5e5`), or a motion
        /// controller's name (`pid`). Without LABEL the SPEC is the label.
        #[arg(long = "controller", value_name = "[LABEL=]SPEC", required = true)]
        controllers: Vec<String>,
        /// Wave-and-gust realisations per controller and direction: seed k adds k to the
        /// environment's wave `seed` and `gust_seed` (seed 0 is the campaign as written).
        #[arg(long, default_value_t = 1)]
        seeds: u32,
        /// Output folder (recordings, compare.md, plots); default: results/compare-<campaign
        /// file stem>.
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        earlier: EarlierArgs,
    },
    /// DP capability after DNV-ST-0111: Level 1, Level 2 (beside Level 1) with the
    /// consequence analysis, or Level 3 in the time domain (shardable, resumable).
    Capability(capability::cli::CapabilityArgs),
    /// Operational time windows from a site forecast: per step, can the vessel hold station
    /// (static balance, marginal steps confirmed in the time domain), and for how long.
    Window(capability::cli::WindowArgs),
    /// Run a scenario in real time through the sim process set, recording every message.
    Run {
        scenario: PathBuf,
        #[arg(long, default_value = "run-out")]
        out: PathBuf,
        #[arg(long, env = shared_types::ipc::PREFIX_ENV, default_value = shared_types::ipc::DEFAULT_PREFIX)]
        ipc_prefix: String,
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        /// Replace the recordings of an earlier run in the output folder.
        #[arg(long)]
        replace: bool,
    },
    /// Regenerate a campaign's (or a Level 3 capability run's) report from its recordings;
    /// merges the shards' recordings in one folder.
    Report {
        /// A campaign or capability output folder (with recordings/).
        out: PathBuf,
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        /// Start-up seconds left out of the metrics (default: the campaign's, as it recorded
        /// in the folder; else 300).
        #[arg(long)]
        transient_s: Option<f64>,
        /// Report title (default: the campaign's name, as recorded in the folder).
        #[arg(long)]
        title: Option<String>,
        /// Put two recordings side by side instead (e.g. a basin run and its simulated twin);
        /// the report goes into OUT.
        #[arg(long, num_args = 2, value_names = ["A.mcap", "B.mcap"])]
        compare: Vec<PathBuf>,
        /// With --compare: what to call A and B.
        #[arg(long, value_delimiter = ',', default_values = ["A", "B"])]
        labels: Vec<String>,
    },
    /// Run the simulated twin of a recording (same start, setpoints, parameter changes at the
    /// same times, its recorded parameters and environment) and put the two side by side.
    Twin {
        recording: PathBuf,
        #[arg(long, default_value = "twin-out")]
        out: PathBuf,
        #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
        vessel: PathBuf,
        #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
        plant_config: PathBuf,
        /// What to call the recording in the report.
        #[arg(long, default_value = "recorded")]
        label: String,
    },
    /// Run the controller again on a recording's inputs and compare its commands with the
    /// recorded ones: "identical", or the first cycle that differs.
    Replay {
        recording: PathBuf,
        /// Change a parameter from the start (`--set pid.kp_x=5e5`), to see where it matters.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        overrides: Vec<String>,
    },
    /// Write one CSV per topic of a recording (named columns, units in brackets).
    Export {
        recording: PathBuf,
        /// Folder for the CSV files.
        #[arg(long)]
        csv: PathBuf,
    },
    /// Make a recording cut short (a full disk, a crash: a `….partial` file) readable again, in
    /// place: everything up to its last complete chunk is kept.
    Salvage { recording: PathBuf },
    /// Run one process of a set (used by the launcher itself).
    #[command(hide = true, subcommand)]
    Proc(Proc),
}

#[derive(Subcommand)]
enum Proc {
    Controller(controller::process::ControllerArgs),
    PlantSim(plant_sim::process::PlantArgs),
    HwGateway(hw_gateway::process::GatewayArgs),
    Recorder(recorder::process::RecorderArgs),
}

/// `holdfast report --compare` and the end of `holdfast twin`.
fn compare_recordings(
    a: &std::path::Path,
    b: &std::path::Path,
    labels: &[String],
    vessel: &std::path::Path,
    skip_s: f64,
    out: &std::path::Path,
) -> anyhow::Result<()> {
    if labels.len() != 2 {
        anyhow::bail!("--labels needs two names, e.g. basin,sim");
    }
    let names: Vec<String> = shared_types::config::VesselConfig::load(vessel)?
        .thrusters
        .iter()
        .map(|t| t.name.clone())
        .collect();
    let ra = recorder::Recording::read(a)?;
    let rb = recorder::Recording::read(b)?;
    let c = campaign::twin::compare(&ra, &rb, [&labels[0], &labels[1]], &names, skip_s, out)?;
    println!(
        "position differs by {:.3} m RMS ({:.3} m at most), heading by {:.3}° RMS",
        c.rms_position_difference_m, c.max_position_difference_m, c.rms_heading_difference_deg
    );
    println!("report: {}", out.join("comparison.md").display());
    Ok(())
}

/// Worker threads when `--threads` is not given: one per core.
fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// `holdfast compare`: every controller choice is checked before the output folder is touched.
#[allow(clippy::too_many_arguments)]
fn compare_controllers(
    file: &std::path::Path,
    controllers: &[String],
    seeds: u32,
    out: Option<PathBuf>,
    vessel: &std::path::Path,
    plant_config: &std::path::Path,
    threads: Option<usize>,
    earlier: holdfast::output_folder::Earlier,
) -> anyhow::Result<()> {
    use campaign::compare::{Compare, ControllerChoice};
    let choices = controllers
        .iter()
        .map(|c| c.parse::<ControllerChoice>())
        .collect::<Result<Vec<_>, _>>()?;
    let models = campaign::runner::Models::load(vessel, plant_config, None)?;
    let plan = Compare::new(file, &models, choices, seeds)?;
    let out = out.unwrap_or_else(|| campaign::compare::default_out(file));
    let _lock = holdfast::output_folder::lock(&out, campaign::shard::Shard::ALL)?;
    holdfast::output_folder::prepare(&out, earlier)?;
    let threads = threads.unwrap_or_else(default_threads);
    let n = plan.controllers.len() * seeds as usize * plan.directions.len();
    println!(
        "compare `{}`: {} controllers x {seeds} seeds x {} directions = {n} runs of {} s on {threads} threads",
        plan.title,
        plan.controllers.len(),
        plan.directions.len(),
        plan.scenario.duration_s
    );
    if seeds > 1 && !plan.seeds_matter() {
        println!("note: nothing in this environment is random (no waves, no gusts): every seed is the same sea");
    }
    let digests = plan.digests(&models.vessel);
    let (wall, made) = plan.run(&models, &out, threads, Some(&digests))?;
    println!("wall time: {wall:.1} s for {made} runs");
    let report = plan.report(&out, &models.vessel, Some((wall, made)), Some(&digests))?;
    for c in &report.controllers {
        let (offset_worst, offset_mean) = c.overall(|m| m.max_position_offset_m);
        let (heading_worst, heading_mean) = c.overall(|m| m.max_heading_offset_deg);
        println!(
            "  {}: max offset worst {offset_worst:.2} m / mean {offset_mean:.2} m, max heading worst {heading_worst:.2}° / mean {heading_mean:.2}°",
            c.label
        );
    }
    println!(
        "report: {}",
        out.join(campaign::compare::REPORT_FILE).display()
    );
    Ok(())
}

fn exit_with(name: &str, r: anyhow::Result<()>) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_set(name: &str, args: SetArgs, extra_gateway_args: &[String]) -> ExitCode {
    let file = args
        .set
        .unwrap_or_else(|| supervisor::default_set_file(name));
    let run = supervisor::RunOptions {
        prefix: args.ipc_prefix,
        dry_run: !extra_gateway_args.is_empty(),
        extra_gateway_args: extra_gateway_args.to_vec(),
        record: args.record,
    };
    match supervisor::launch(&file, &run) {
        Ok(Outcome::Stopped) => {
            println!("[holdfast] set `{name}` stopped");
            ExitCode::SUCCESS
        }
        Ok(Outcome::Failed(why)) => {
            eprintln!("[holdfast] set `{name}` failed: {why}");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("holdfast: error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn param(attach: AttachArgs, cmd: ParamCmd) -> anyhow::Result<()> {
    let op = Operator::attach(&attach.ipc_prefix)?;
    match cmd {
        ParamCmd::List => {
            for p in op.list()? {
                println!("{}", format_param(&p));
            }
        }
        ParamCmd::Get { name } => println!("{}", format_param(&op.get(&name)?)),
        ParamCmd::Set { name, value } => {
            let p = op.set(&name, &value)?;
            println!("{}", format_param(&p));
            println!(
                "applied at controller cycle {}, parameter revision {}",
                p.applied_cycle, p.revision
            );
        }
        ParamCmd::Save { file } => {
            let n = op.save(&file)?;
            println!("saved {n} parameters to {}", file.display());
        }
    }
    Ok(())
}

impl From<Emulate> for holdfast::dry_run::Emulator {
    fn from(e: Emulate) -> Self {
        match e {
            Emulate::Qtm {
                port,
                body,
                rate_hz,
                dropout_every_s,
                dropout_ms,
            } => Self::Qtm {
                port,
                config: hw_gateway::emulator::qtm::QtmEmulatorConfig {
                    body,
                    camera_rate_hz: rate_hz,
                    dropout_every_s,
                    dropout_ms,
                    motion: Default::default(),
                    stream_priority: None,
                },
            },
            Emulate::Plc {
                port,
                watchdog_ms,
                max_rpm,
            } => Self::Plc {
                port,
                config: hw_gateway::emulator::plc::PlcEmulatorConfig {
                    watchdog: std::time::Duration::from_millis(watchdog_ms),
                    max_rpm,
                    ..Default::default()
                },
            },
        }
    }
}

/// Every loop counts the heap allocations its cycles make (reported in its health and summary).
#[global_allocator]
static ALLOCATOR: fixed_rate::alloc_counter::CountingAllocator =
    fixed_rate::alloc_counter::CountingAllocator;

fn main() -> ExitCode {
    // Every controller this process builds selects from these stages (built-in + plug-ins).
    if let Err(e) = plugins::registry().and_then(controller::stage::install) {
        eprintln!("holdfast: error: stage plug-ins: {e}");
        return ExitCode::FAILURE;
    }
    match Cli::parse().command {
        Cmd::Campaign { file, out, vessel, plant_config, controller_params, threads, folder } => exit_with(
            "holdfast campaign",
            (|| -> anyhow::Result<()> {
                let _lock = holdfast::output_folder::lock(&out, folder.shard)?;
                holdfast::output_folder::prepare(&out, folder.earlier())?;
                let (mut c, scenario) = campaign::scenario::CampaignFile::load(&file)?;
                if let Some(p) = controller_params {
                    // Relative to where the user is, not to the campaign file.
                    c.controller_params = Some(std::env::current_dir()?.join(p));
                }
                let variants = c.resolved_variants(&file, &scenario)?;
                let models = campaign::runner::Models::load(&vessel, &plant_config, None)?;
                let mut runs = Vec::new();
                for v in variants {
                    let params = models.params_for(&v)?;
                    runs.push((v, params));
                }
                let threads = threads.unwrap_or_else(default_threads);
                let dirs = c.directions();
                // A resumed campaign (or another shard of it) must be the same campaign.
                campaign::plan::Plan::of(&models, &runs, &scenario, &dirs)?.check_or_save(&out)?;
                let n = dirs.len() * runs.len();
                println!("campaign `{}`: {n} runs of {} s ({} variants) on {threads} threads", c.name, scenario.duration_s, runs.len());
                campaign::campaign::ReportSettings { title: c.name.clone(), transient_s: scenario.transient_s }.save(&out)?;
                // Each run is digested for the report while its data is in memory.
                let digests = campaign::campaign::Digests::new(&models.vessel, scenario.transient_s, true);
                let wall = campaign::campaign::run_sweep(&models, &runs, &scenario, &dirs, &out, threads, folder.shard, Some(&digests))?;
                if !folder.shard.is_all() {
                    println!("shard {} done in {wall:.1} s; when every shard is done: holdfast report {}", folder.shard, out.display());
                    return Ok(());
                }
                println!("campaign wall time: {wall:.1} s ({:.0}x real time overall)", n as f64 * scenario.duration_s / wall);
                let variants = campaign::campaign::report(&out, &vessel, scenario.transient_s, &c.name, Some(wall), Some(&digests))?;
                for v in &variants {
                    println!("  {}: worst direction {:.1} % within the allocation criterion", v.name, 100.0 * v.worst_within());
                }
                println!("report: {}", out.join("report.md").display());
                Ok(())
            })(),
        ),
        Cmd::Compare { file, controllers, seeds, out, vessel, plant_config, threads, earlier } => exit_with(
            "holdfast compare",
            compare_controllers(&file, &controllers, seeds, out, &vessel, &plant_config, threads, earlier.earlier()),
        ),
        Cmd::Run { scenario, out, ipc_prefix, vessel, replace } => exit_with(
            "holdfast run",
            holdfast::output_folder::lock(&out, campaign::shard::Shard::ALL)
                .and_then(|lock| {
                    holdfast::output_folder::prepare(&out, if replace { holdfast::output_folder::Earlier::Replace } else { holdfast::output_folder::Earlier::Refuse })?;
                    Ok(lock)
                })
                .and_then(|lock| holdfast::scenario_run::run(&scenario, &vessel, &out, &ipc_prefix).map(|_| lock))
                .and_then(|_| {
                let s = campaign::scenario::Scenario::load(&scenario)?;
                campaign::campaign::ReportSettings { title: s.name.clone(), transient_s: s.transient_s }.save(&out)?;
                campaign::campaign::report(&out, &vessel, s.transient_s, &s.name, None, None)?;
                println!("report: {}", out.join("report.md").display());
                Ok(())
            }),
        ),
        Cmd::Report { out, vessel, transient_s, title, compare, labels } => exit_with(
            "holdfast report",
            if !compare.is_empty() {
                compare_recordings(&compare[0], &compare[1], &labels, &vessel, transient_s.unwrap_or(0.0), &out)
            } else if out.join(capability::PLAN_FILE).exists() {
                capability::write_level3(&out).map(|n| match n {
                    Some(n) => println!("{n}\nreport: {}", out.join("capability.md").display()),
                    None => println!("incomplete: some tracks have no result yet; report: {}", out.join("capability.md").display()),
                })
            } else {
                campaign::campaign::ReportSettings::load(&out).and_then(|saved| {
                    let transient_s = transient_s.or(saved.as_ref().map(|s| s.transient_s)).unwrap_or(300.0);
                    let title = title.or(saved.map(|s| s.title)).unwrap_or_else(|| "Holdfast campaign report".into());
                    campaign::campaign::report(&out, &vessel, transient_s, &title, None, None)
                })
                .map(|v| println!("report: {} ({} variants)", out.join("report.md").display(), v.len()))
            },
        ),
        Cmd::Twin { recording, out, vessel, plant_config, label } => exit_with(
            "holdfast twin",
            (|| -> anyhow::Result<()> {
                let r = recorder::Recording::read(&recording)?;
                std::fs::create_dir_all(&out)?;
                let (params, twin) = campaign::twin::twin_files(&out);
                let sc = campaign::twin::twin_scenario(&r, &recording, &params)?;
                let models = campaign::runner::Models::load(&vessel, &plant_config, Some(&params))?;
                campaign::runner::run(&models, &sc, &twin)?;
                println!("twin: {} ({:.0} s, {} setpoints, {} parameter changes)", twin.display(), sc.duration_s, sc.setpoints.len(), sc.parameter_changes.len());
                compare_recordings(&recording, &twin, &[label, "simulated twin".into()], &vessel, 0.0, &out)
            })(),
        ),
        Cmd::Capability(args) => exit_with("holdfast capability", capability::cli::run(args)),
        Cmd::Window(args) => exit_with("holdfast window", capability::cli::run_window_command(args)),
        Cmd::Bench(args) => exit_with("holdfast bench", bench::cli::run(args)),
        Cmd::Param { attach, cmd } => exit_with("holdfast param", param(attach, cmd)),
        Cmd::Setpoint { attach, x_m, y_m, psi_deg, standby } => exit_with(
            "holdfast setpoint",
            Operator::attach(&attach.ipc_prefix).and_then(|op| {
                let mode = if standby { SetpointMode::Standby } else { SetpointMode::PositionHold };
                let cycle = op.setpoint(x_m, y_m, psi_deg.to_radians(), mode)?;
                println!("setpoint x {x_m} m, y {y_m} m, heading {psi_deg}° ({mode:?}) in force from controller cycle {cycle}");
                Ok(())
            }),
        ),
        Cmd::Status { attach, watch, vessel } => exit_with(
            "holdfast status",
            Operator::attach(&attach.ipc_prefix).and_then(|op| {
                fixed_rate::signals::install_stop_handlers();
                // Names are a convenience: without the vessel file, thrusters are numbered.
                let names: Vec<String> = match shared_types::config::VesselConfig::load(&vessel) {
                    Ok(v) => v.thrusters.iter().map(|t| t.name.clone()).collect(),
                    Err(_) => Vec::new(),
                };
                loop {
                    println!("{}", op.status(&names)?);
                    if !watch || fixed_rate::signals::stop_requested() {
                        return Ok(());
                    }
                    std::thread::sleep(std::time::Duration::from_secs(1));
                    if fixed_rate::signals::stop_requested() {
                        return Ok(());
                    }
                }
            }),
        ),
        Cmd::Alarms { attach, cmd: AlarmCmd::List } => exit_with(
            "holdfast alarms",
            Operator::attach(&attach.ipc_prefix).and_then(|op| {
                println!("{}", op.alarms()?);
                Ok(())
            }),
        ),
        Cmd::Alarms { attach, cmd: AlarmCmd::Reset } => exit_with(
            "holdfast alarms",
            Operator::attach(&attach.ipc_prefix).and_then(|op| {
                println!("{}", op.reset_alarms()?);
                Ok(())
            }),
        ),
        Cmd::Console { attach, args } => {
            let vessel = args.vessel.clone().unwrap_or_else(|| {
                supervisor::bundled_file("config/vessels/shuttle_tanker.toml")
            });
            exit_with(
                "holdfast console",
                console::run(&attach.ipc_prefix, &args, &vessel),
            )
        }
        Cmd::Sim(a) => run_set("sim", a, &[]),
        Cmd::Basin { set, dry_run: false } => run_set("basin", set, &[]),
        Cmd::Basin { set, dry_run: true } => match holdfast::dry_run::start_emulators(
            set.set.as_deref().unwrap_or(&supervisor::default_set_file("basin")),
        ) {
            Ok((qtm, plc)) => {
                println!("[holdfast] dry run: QTM emulator on {qtm}, PLC emulator on {plc}; the body they see and move is the plant");
                run_set("basin", set, &["--qtm-addr".into(), qtm.to_string(), "--plc-addr".into(), plc.to_string()])
            }
            Err(e) => exit_with("holdfast basin --dry-run", Err(e)),
        },
        Cmd::Emulate(e) => exit_with("holdfast emulate", holdfast::dry_run::emulate(e.into())),
        Cmd::Plant(PlantCmd::Check { vessel, plant_config, environment, json }) => exit_with(
            "holdfast plant check",
            (|| -> anyhow::Result<()> {
                let c = plant_sim::check::run_files(&vessel, &plant_config, Some(&environment))?;
                print!("{}", c.table());
                if let Some(f) = json {
                    shared_types::files::write_atomically(&f, serde_json::to_string_pretty(&c)?)
                        .map_err(|e| anyhow::anyhow!("writing {}: {e}", f.display()))?;
                }
                match c.failures() {
                    0 => Ok(()),
                    n => anyhow::bail!("{n} of {} checks failed", c.rows.len()),
                }
            })(),
        ),
        Cmd::Thrusters { attach, action } => exit_with(
            "holdfast thrusters",
            Operator::attach(&attach.ipc_prefix).and_then(|op| {
                let code = match action {
                    ThrusterAction::Enable => shared_types::thruster_op::ENABLE,
                    ThrusterAction::Disable => shared_types::thruster_op::DISABLE,
                    ThrusterAction::Reset => shared_types::thruster_op::RESET,
                    ThrusterAction::Status => shared_types::thruster_op::STATUS,
                };
                println!("{}", op.thrusters(code)?);
                Ok(())
            }),
        ),
        Cmd::Proc(Proc::Controller(a)) => exit_with("controller", controller::process::run(&a)),
        Cmd::Proc(Proc::PlantSim(a)) => exit_with("plant-sim", plant_sim::process::run(&a)),
        Cmd::Proc(Proc::HwGateway(a)) => exit_with("hw-gateway", hw_gateway::process::run(&a)),
        Cmd::Proc(Proc::Recorder(a)) => exit_with("recorder", recorder::process::run(&a)),
        Cmd::Replay { recording, overrides } => exit_with(
            "holdfast replay",
            (|| -> anyhow::Result<()> {
                let pairs = overrides
                    .iter()
                    .map(|o| {
                        o.split_once('=')
                            .map(|(n, v)| (n.trim().to_string(), v.trim().to_string()))
                            .ok_or_else(|| anyhow::anyhow!("--set {o}: expected NAME=VALUE"))
                    })
                    .collect::<anyhow::Result<Vec<_>>>()?;
                let (outcome, files) = holdfast::replay::replay(&recording, &pairs)?;
                if files.len() > 1 {
                    eprintln!(
                        "replaying the rotated run as one: {}",
                        files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
                    );
                }
                match outcome {
                    holdfast::replay::ReplayOutcome::Identical { cycles } => {
                        println!("identical: {cycles} controller cycles replayed, every command the same to the bit");
                        Ok(())
                    }
                    holdfast::replay::ReplayOutcome::Diverged { cycle, vessel_time_s, what } => {
                        anyhow::bail!("diverged at controller cycle {cycle} (vessel time {vessel_time_s:.2} s): {what}")
                    }
                }
            })(),
        ),
        Cmd::Salvage { recording } => exit_with(
            "holdfast salvage",
            recorder::salvage(&recording)
                .map(|s| {
                    println!(
                        "{}: kept {} bytes ({} complete records), cut {} bytes; readable now",
                        recording.display(),
                        s.kept_bytes,
                        s.records,
                        s.cut_bytes
                    );
                })
                .map_err(anyhow::Error::from),
        ),
        Cmd::Export { recording, csv } => exit_with(
            "holdfast export",
            recorder::export_csv(&recording, &csv)
                .map(|files| {
                    for f in files {
                        println!("{}", f.display());
                    }
                })
                .map_err(anyhow::Error::from),
        ),
    }
}
