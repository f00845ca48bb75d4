//! `bench campaign` and `bench level3`: what a campaign and a DNV Level 3 analysis cost, in
//! process, beside their goals (issue "speed round 3" in the project's issues).
//!
//! - The campaign is the Env.1 sweep's default variant (its first): every direction, full
//!   duration, with its report written from what the runs kept in memory — the time a user
//!   waits for `holdfast campaign`. The report from the recordings alone (`holdfast report`)
//!   and the recordings' size are measured too.
//! - Level 3 is a small verdict-only analysis (intact, one direction, the first Beaufort rows,
//!   one seed): CPU seconds per simulated hour, which is what a full study's cost scales with.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use campaign::campaign::{report, run_sweep, Digests};
use campaign::runner::Models;
use campaign::scenario::CampaignFile;
use campaign::shard::Shard;
use serde::Serialize;

/// Goal for the default variant's campaign, report included (s).
pub const CAMPAIGN_GOAL_S: f64 = 15.0;
/// Goal for the recordings' size (MB per simulated hour), from the viewer issue.
pub const RECORDING_GOAL_MB_PER_H: f64 = 10.0;
/// Goal for a Level 3 analysis (CPU s per simulated hour).
pub const LEVEL3_GOAL_CPU_S_PER_H: f64 = 2.0;

#[derive(Debug, Serialize)]
pub struct CampaignCost {
    pub campaign: String,
    pub variant: String,
    pub runs: usize,
    pub duration_s: f64,
    pub threads: usize,
    pub runs_s: f64,
    pub report_s: f64,
    pub total_s: f64,
    pub real_time_factor: f64,
    /// The same runs recording nothing (kept in memory, no report): the floor of this machine
    /// for the simulation and the controller alone.
    pub runs_unrecorded_s: f64,
    /// `holdfast report` on the same folder: every recording read and decoded.
    pub report_from_recordings_s: f64,
    pub recordings_mb: f64,
    pub recordings_mb_per_simulated_h: f64,
    pub goal_total_s: f64,
    pub goal_recordings_mb_per_simulated_h: f64,
}

/// CPU time of this process so far (s): user + system.
fn process_cpu_s() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage fills the struct it is given.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn scratch(tag: &str) -> anyhow::Result<PathBuf> {
    let d = std::env::temp_dir().join(format!("holdfast-bench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).with_context(|| format!("creating {}", d.display()))?;
    Ok(d)
}

fn folder_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| match e.file_type() {
                    Ok(t) if t.is_dir() => folder_bytes(&e.path()),
                    _ => e.metadata().map(|m| m.len()).unwrap_or(0),
                })
                .sum()
        })
        .unwrap_or(0)
}

/// Runs the first variant of `campaign_file` (every direction) on `threads` threads into a
/// scratch folder, with its report; then the report again from the recordings alone.
pub fn campaign(
    campaign_file: &Path,
    vessel: &Path,
    plant: &Path,
    threads: usize,
) -> anyhow::Result<CampaignCost> {
    let (c, scenario) = CampaignFile::load(campaign_file)?;
    let variant = c
        .resolved_variants(campaign_file, &scenario)?
        .into_iter()
        .next()
        .context("the campaign has no variant")?;
    let models = Models::load(vessel, plant, None)?;
    let params = models.params_for(&variant)?;
    let runs = vec![(variant.clone(), params)];
    let directions = c.directions();
    let out = scratch("campaign")?;
    let digests = Digests::new(&models.vessel, scenario.transient_s, true);
    let start = Instant::now();
    let runs_s = run_sweep(
        &models,
        &runs,
        &scenario,
        &directions,
        &out,
        threads,
        Shard::ALL,
        Some(&digests),
    )?;
    let t = Instant::now();
    report(
        &out,
        vessel,
        scenario.transient_s,
        &c.name,
        Some(runs_s),
        Some(&digests),
    )?;
    let report_s = t.elapsed().as_secs_f64();
    let total_s = start.elapsed().as_secs_f64();
    let t = Instant::now();
    report(&out, vessel, scenario.transient_s, &c.name, None, None)?;
    let report_from_recordings_s = t.elapsed().as_secs_f64();
    let recordings_mb = folder_bytes(&out.join("recordings")) as f64 / 1e6;
    let simulated_h = directions.len() as f64 * scenario.duration_s / 3600.0;
    let _ = std::fs::remove_dir_all(&out);
    let runs_unrecorded_s = unrecorded(&models, &runs[0].1, &scenario, &directions, threads)?;
    Ok(CampaignCost {
        campaign: c.name.clone(),
        variant: variant.name,
        runs: directions.len(),
        duration_s: scenario.duration_s,
        threads,
        runs_s,
        report_s,
        total_s,
        real_time_factor: simulated_h * 3600.0 / runs_s.max(1e-9),
        runs_unrecorded_s,
        report_from_recordings_s,
        recordings_mb,
        recordings_mb_per_simulated_h: recordings_mb / simulated_h.max(1e-9),
        goal_total_s: CAMPAIGN_GOAL_S,
        goal_recordings_mb_per_simulated_h: RECORDING_GOAL_MB_PER_H,
    })
}

/// Wall time of `scenario` towards every direction, recording nothing, on `threads` threads.
fn unrecorded(
    models: &Models,
    params: &controller::params::ControllerParams,
    scenario: &campaign::scenario::Scenario,
    directions: &[f64],
    threads: usize,
) -> anyhow::Result<f64> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let start = Instant::now();
    std::thread::scope(|s| -> anyhow::Result<()> {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                s.spawn(|| -> anyhow::Result<()> {
                    while let Some(d) = directions.get(next.fetch_add(1, Ordering::SeqCst)) {
                        campaign::runner::run_unrecorded(models, params, &scenario.towards(*d))?;
                    }
                    Ok(())
                })
            })
            .collect();
        for w in workers {
            w.join().map_err(|_| anyhow::anyhow!("a run panicked"))??;
        }
        Ok(())
    })?;
    Ok(start.elapsed().as_secs_f64())
}

pub fn campaign_table(c: &CampaignCost) -> String {
    let verdict = |ok: bool| if ok { "met" } else { "not met" };
    format!(
        "campaign `{}`, variant `{}`: {} runs × {} s on {} threads\n\
         {:<46} {:>10} {:>10}\n\
         {:<46} {:>10.1}\n\
         {:<46} {:>10.2}\n\
         {:<46} {:>10.1} {:>10} {}\n\
         {:<46} {:>9.0}×\n\
         {:<46} {:>10.1}\n\
         {:<46} {:>10.1}\n\
         {:<46} {:>10.1} {:>10} {}\n",
        c.campaign,
        c.variant,
        c.runs,
        c.duration_s,
        c.threads,
        "",
        "now",
        "goal",
        "runs (s)",
        c.runs_s,
        "report from the runs' memory (s)",
        c.report_s,
        "campaign wall, report included (s)",
        c.total_s,
        format!("≤ {}", c.goal_total_s),
        verdict(c.total_s <= c.goal_total_s),
        "real time (all threads)",
        c.real_time_factor,
        "floor: the same runs recording nothing (s)",
        c.runs_unrecorded_s,
        "report from the recordings alone (s)",
        c.report_from_recordings_s,
        "recordings (MB per simulated hour)",
        c.recordings_mb_per_simulated_h,
        format!("≤ {}", c.goal_recordings_mb_per_simulated_h),
        verdict(c.recordings_mb_per_simulated_h <= c.goal_recordings_mb_per_simulated_h),
    )
}

#[derive(Debug, Serialize)]
pub struct Level3Cost {
    pub runs: usize,
    pub duration_s: f64,
    pub wall_s: f64,
    pub cpu_s: f64,
    pub cpu_s_per_simulated_h: f64,
    pub goal_cpu_s_per_simulated_h: f64,
}

/// A verdict-only Level 3 analysis of the intact vessel from `direction_deg`, Beaufort rows up
/// to `max_number`, one seed, `duration_s` per run, on one thread.
pub fn level3(
    vessel: &Path,
    plant: &Path,
    controller_params: &Path,
    direction_deg: f64,
    max_number: u8,
    duration_s: f64,
) -> anyhow::Result<Level3Cost> {
    let out = scratch("level3")?;
    let plan = capability::Level3Plan {
        vessel_file: vessel.to_path_buf(),
        plant_file: plant.to_path_buf(),
        controller_params: controller_params.to_path_buf(),
        directions_deg: vec![direction_deg],
        max_number,
        seeds: 1,
        duration_s,
        transient_s: (duration_s / 6.0).min(600.0),
        lf_cutoff_hz: 0.04,
        failure_at_s: None,
        cases: vec!["intact".into()],
    };
    let cpu0 = process_cpu_s();
    let (runs, wall_s) =
        capability::run_level3(&out, &plan, Shard::ALL, 1, capability::Keep::Verdicts)?;
    let cpu_s = process_cpu_s() - cpu0;
    let _ = std::fs::remove_dir_all(&out);
    let simulated_h = runs as f64 * duration_s / 3600.0;
    Ok(Level3Cost {
        runs,
        duration_s,
        wall_s,
        cpu_s,
        cpu_s_per_simulated_h: cpu_s / simulated_h.max(1e-9),
        goal_cpu_s_per_simulated_h: LEVEL3_GOAL_CPU_S_PER_H,
    })
}

pub fn level3_table(l: &Level3Cost) -> String {
    let ok = l.cpu_s_per_simulated_h <= l.goal_cpu_s_per_simulated_h;
    format!(
        "Level 3, verdicts only: {} runs × {} s, {:.1} s wall, {:.1} CPU s\n{:<46} {:>10} {:>10}\n{:<46} {:>10.2} {:>10} {}\n",
        l.runs, l.duration_s, l.wall_s, l.cpu_s,
        "", "now", "goal",
        "CPU s per simulated hour", l.cpu_s_per_simulated_h, format!("≤ {}", l.goal_cpu_s_per_simulated_h), if ok { "met" } else { "not met" },
    )
}
