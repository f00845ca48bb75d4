//! `holdfast capability`: its arguments and what it does with them.

use std::path::PathBuf;

use anyhow::bail;
use campaign::shard::Shard;

use crate::driver::{run_quasi_static_report, QuasiStaticRun};
use crate::quasi_static::{directions, Case, Level};
use crate::report::write_level3;
use crate::time_domain::{run_level3, Keep, Level3Plan, PLAN_FILE};

#[derive(clap::Args, Debug)]
pub struct CapabilityArgs {
    /// 1: the standard's prescriptive static balance; 2: the same with the project's load
    /// models, beside Level 1; 3: time-domain runs with the full plant and the controller.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub level: u8,
    /// Output folder (report, plots, and for Level 3 the recordings).
    #[arg(long, default_value = "capability-out")]
    pub out: PathBuf,
    #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
    pub vessel: PathBuf,
    #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
    pub plant_config: PathBuf,
    /// Direction step (deg); the standard asks for 10° or finer.
    #[arg(long, default_value_t = 10.0)]
    pub step_deg: f64,
    /// Level 3: only these directions (deg from the bow, comma-separated) instead of the full
    /// circle at --step-deg: a reduced analysis (the report says so), e.g. to try a plan.
    #[arg(long, value_delimiter = ',')]
    pub directions: Vec<f64>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Levels 1–2: the environment of the consequence analysis (each redundancy group lost,
    /// the environment turned to every direction).
    #[arg(long, default_value = "config/environments/env1_45deg.toml")]
    pub consequence_environment: PathBuf,
    /// Levels 1–2: leave out the consequence analysis.
    #[arg(long)]
    pub no_consequence: bool,
    /// Factor on the consequence environment's mean loads.
    #[arg(long, default_value_t = 1.25)]
    pub consequence_factor: f64,
    /// The drift-off time of the consequence analysis (s).
    #[arg(long, default_value_t = 60.0)]
    pub drift_off_s: f64,
    /// Level 3: controller parameter file of the runs.
    #[arg(long, default_value = "config/controller/shuttle_tanker.toml")]
    pub controller_params: PathBuf,
    /// Level 3: highest Beaufort row tried (rows stop at the first that fails).
    #[arg(long, default_value_t = 11)]
    pub max_number: u8,
    /// Level 3: wave and gust realisations per row (the standard: at least 3).
    #[arg(long, default_value_t = 3)]
    pub seeds: u32,
    /// Level 3: simulated time per run (s; the standard: 3 h).
    #[arg(long, default_value_t = 10800.0)]
    pub duration_s: f64,
    /// Level 3: start-up time left out of the criterion (s).
    #[arg(long, default_value_t = 300.0)]
    pub transient_s: f64,
    /// Level 3: cut-off of the low-pass that gives the LF motion (Hz, ≥ 0.04).
    #[arg(long, default_value_t = 0.04)]
    pub lf_cutoff_hz: f64,
    /// Level 3: the groups fail at this vessel time (s) instead of from the start — a
    /// transient consequence analysis (excursion after the failure, time to recover).
    #[arg(long)]
    pub failure_at_s: Option<f64>,
    /// Level 3: the cases, comma-separated: `intact`, `groups` (every redundancy group), or
    /// group names.
    #[arg(long, default_value = "intact,groups")]
    pub cases: String,
    /// Level 3: only shard K of N of the (case, direction) tracks (`--shard 3/8`), into the
    /// same --out as the other shards; `holdfast report OUT` merges them.
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    pub shard: Shard,
    /// Level 3: remove the recordings of an earlier run first (default: keep and resume).
    #[arg(long)]
    pub replace: bool,
    /// Level 3: keep only each run's verdict: runs are judged from memory and write no
    /// recording (a 3-h run would record about 96 MB; a full analysis is thousands of runs).
    #[arg(long)]
    pub verdicts_only: bool,
}

impl CapabilityArgs {
    fn threads(&self) -> usize {
        self.threads.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
    }

    /// The Level 3 plan these arguments describe.
    pub fn level3_plan(&self) -> anyhow::Result<Level3Plan> {
        let vessel = shared_types::config::VesselConfig::load(&self.vessel)?;
        let all = Case::all(&vessel);
        let mut cases = Vec::new();
        for name in self
            .cases
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
        {
            match name {
                "groups" => cases.extend(all[1..].iter().map(|c| c.name.clone())),
                n if all.iter().any(|c| c.name == n) => cases.push(n.to_string()),
                n => bail!(
                    "--cases: `{n}` is neither `intact`, `groups` nor a redundancy group ({})",
                    all.iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }
        }
        cases.dedup();
        Ok(Level3Plan {
            vessel_file: self.vessel.clone(),
            plant_file: self.plant_config.clone(),
            controller_params: self.controller_params.clone(),
            directions_deg: if self.directions.is_empty() {
                directions(self.step_deg)
            } else {
                self.directions
                    .iter()
                    .map(|d| d.rem_euclid(360.0))
                    .collect()
            },
            max_number: self.max_number,
            seeds: self.seeds,
            duration_s: self.duration_s,
            transient_s: self.transient_s,
            lf_cutoff_hz: self.lf_cutoff_hz,
            failure_at_s: self.failure_at_s,
            cases,
        })
    }
}

pub fn run(args: CapabilityArgs) -> anyhow::Result<()> {
    if !(args.step_deg > 0.0 && args.step_deg <= 10.0) {
        bail!(
            "--step-deg {}: the standard asks for 10° or finer (0 < step ≤ 10)",
            args.step_deg
        );
    }
    let threads = args.threads();
    if args.level < 3 && !args.directions.is_empty() {
        bail!("--directions is for Level 3; Levels 1 and 2 always cover 360° at --step-deg");
    }
    if args.directions.iter().any(|d| !d.is_finite()) {
        bail!("--directions: every direction must be a finite number of degrees");
    }
    if args.level < 3 {
        let results = run_quasi_static_report(&QuasiStaticRun {
            vessel: args.vessel.clone(),
            plant: args.plant_config.clone(),
            level: if args.level == 1 {
                Level::One
            } else {
                Level::Two
            },
            step_deg: args.step_deg,
            threads,
            consequence_environment: (!args.no_consequence)
                .then(|| args.consequence_environment.clone()),
            consequence_factor: args.consequence_factor,
            drift_off_s: args.drift_off_s,
            out: args.out.clone(),
        })?;
        for r in &results {
            println!("{}", r.notation);
        }
        println!("report: {}", args.out.join("capability.md").display());
        return Ok(());
    }
    let plan = args.level3_plan()?;
    plan.validate()?;
    if args.replace {
        for sub in ["recordings", "timing"] {
            let _ = std::fs::remove_dir_all(args.out.join(sub));
        }
        let _ = std::fs::remove_file(args.out.join(PLAN_FILE));
    }
    println!(
        "Level 3: {} cases × {} directions, rows 1..{} × {} seeds × {:.0} s, shard {} on {threads} threads",
        plan.cases.len(),
        plan.directions_deg.len(),
        plan.max_number,
        plan.seeds,
        plan.duration_s,
        args.shard
    );
    let keep = if args.verdicts_only {
        Keep::Verdicts
    } else {
        Keep::Recordings
    };
    let (made, wall) = run_level3(&args.out, &plan, args.shard, threads, keep)?;
    println!("{made} runs made in {wall:.0} s");
    if !args.shard.is_all() {
        println!(
            "shard {} done; when every shard is done: holdfast report {}",
            args.shard,
            args.out.display()
        );
        return Ok(());
    }
    match write_level3(&args.out)? {
        Some(n) => println!("{n}"),
        None => println!("incomplete: see the report"),
    }
    println!("report: {}", args.out.join("capability.md").display());
    Ok(())
}

#[derive(clap::Args, Debug)]
pub struct WindowArgs {
    /// The forecast: CSV with the columns time_h, hs_m, tp_s, wave_from_deg, wind_m_s,
    /// wind_from_deg, current_m_s, current_towards_deg (or TOML `[[step]]` tables).
    pub forecast: PathBuf,
    #[arg(long, default_value = "window-out")]
    pub out: PathBuf,
    #[arg(long, default_value = "config/vessels/shuttle_tanker.toml")]
    pub vessel: PathBuf,
    #[arg(long, default_value = "config/plant/shuttle_tanker.toml")]
    pub plant_config: PathBuf,
    #[arg(long, default_value = "config/controller/shuttle_tanker.toml")]
    pub controller_params: PathBuf,
    /// The vessel's heading (deg from north).
    #[arg(long, default_value_t = 0.0)]
    pub heading_deg: f64,
    /// Choose the heading per step within ± this of --heading-deg (0: fixed).
    #[arg(long, default_value_t = 0.0)]
    pub heading_range_deg: f64,
    /// The operation must survive the worst-case single failure (every redundancy group lost).
    #[arg(long)]
    pub wcsf: bool,
    /// Shortest window the operation can use (h).
    #[arg(long, default_value_t = 6.0)]
    pub min_duration_h: f64,
    #[arg(long, default_value_t = 5.0)]
    pub max_offset_m: f64,
    #[arg(long, default_value_t = 3.0)]
    pub max_heading_deg: f64,
    /// Factor on the mean loads of the static check.
    #[arg(long, default_value_t = 1.25)]
    pub load_factor: f64,
    /// Which steps get a time-domain run.
    #[arg(long, value_enum, default_value = "marginal")]
    pub confirm: crate::window::Confirm,
    /// A step is marginal when its busiest thruster needs at least this share of its limit.
    #[arg(long, default_value_t = 0.8)]
    pub marginal_utilisation: f64,
    #[arg(long, default_value_t = 3600.0)]
    pub confirm_duration_s: f64,
    #[arg(long, default_value_t = 300.0)]
    pub transient_s: f64,
    /// JONSWAP γ of the forecast's seas (1 = Pierson-Moskowitz).
    #[arg(long, default_value_t = 3.3)]
    pub gamma: f64,
    #[arg(long)]
    pub threads: Option<usize>,
    /// Only shard K of N of the time-domain confirmations (same --out; rerun without --shard
    /// to make the report once every shard is done).
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    pub shard: Shard,
}

pub fn run_window_command(a: WindowArgs) -> anyhow::Result<()> {
    if a.confirm_duration_s <= a.transient_s + 60.0 || !a.confirm_duration_s.is_finite() {
        bail!(
            "--confirm-duration-s {} must exceed --transient-s {} by more than 60 s",
            a.confirm_duration_s,
            a.transient_s
        );
    }
    if !(0.0..=1.0).contains(&a.marginal_utilisation) {
        bail!(
            "--marginal-utilisation {} must be within [0, 1]",
            a.marginal_utilisation
        );
    }
    if !(a.gamma >= 1.0 && a.gamma <= 10.0) {
        bail!("--gamma {} must be within [1, 10]", a.gamma);
    }
    let threads = a.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let o = crate::window::WindowOptions {
        heading: crate::window::HeadingChoice {
            nominal_deg: a.heading_deg,
            range_deg: a.heading_range_deg,
        },
        wcsf: a.wcsf,
        min_duration_h: a.min_duration_h,
        max_offset_m: a.max_offset_m,
        max_heading_deg: a.max_heading_deg,
        load_factor: a.load_factor,
        marginal_utilisation: a.marginal_utilisation,
        confirm: a.confirm,
        confirm_duration_s: a.confirm_duration_s,
        transient_s: a.transient_s,
        gamma: a.gamma,
        controller_params: a.controller_params.clone(),
        threads,
        shard: a.shard,
    };
    std::fs::create_dir_all(&a.out)?;
    let r = crate::window::run_window(&a.forecast, &a.vessel, &a.plant_config, &o, &a.out)?;
    for w in &r.windows {
        println!(
            "window {:.1} h to {:.1} h ({:.1} h){}",
            w.start_h,
            w.end_h,
            w.duration_h,
            if w.long_enough {
                ""
            } else {
                " — shorter than the operation needs"
            }
        );
    }
    if r.windows.is_empty() {
        println!("no window: no step can hold station");
    }
    println!("report: {}", a.out.join("window.md").display());
    Ok(())
}
