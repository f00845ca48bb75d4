//! Level 3: time-domain runs of the full plant (6-DOF Cummins, PM waves with slowly varying
//! drift, NPD gusts, current) and the real controller through the campaign engine, per
//! direction and Beaufort row, intact and with each redundancy group lost. A row holds when
//! every seed keeps the low-frequency position within 5 m and the heading within 3° of the
//! setpoint after the start-up transient; rows are stepped up until one fails [6.1].
//!
//! Each (case, direction) is a track whose rows run in order; shard K of N takes every N-th
//! track. Recordings are the results: a track resumes where its recordings end, and the
//! report is computed from the recordings alone, so shards merge by sharing the folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context};
use campaign::runner::{run_kept, run_unrecorded, Models};
use campaign::scenario::{Scenario, SetpointStep};
use campaign::shard::Shard;
use plant_sim::environment::{FaultKind, ThrusterFault};
use recorder::Recording;
use serde::{Deserialize, Serialize};
use shared_types::frames::angle_difference;

use crate::beaufort::{SeaState, HIGHEST_NUMBER};
use crate::quasi_static::{collinear_environment, Case};

/// The pass criterion [6.1.4.1]: LF position within 5 m, heading within 3°.
pub const POSITION_LIMIT_M: f64 = 5.0;
pub const HEADING_LIMIT_DEG: f64 = 3.0;
/// The standard's lowest low-pass cut-off for the LF signal (Hz).
pub const LOWEST_LF_CUTOFF_HZ: f64 = 0.04;
/// The plan's file in the output folder.
pub const PLAN_FILE: &str = "capability-plan.toml";

/// What a Level 3 analysis runs; written to the output folder so every shard runs the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level3Plan {
    pub vessel_file: PathBuf,
    pub plant_file: PathBuf,
    pub controller_params: PathBuf,
    /// Where the environment comes from, clockwise from the bow (deg).
    pub directions_deg: Vec<f64>,
    /// Highest Beaufort row tried.
    pub max_number: u8,
    pub seeds: u32,
    pub duration_s: f64,
    /// Left out of the criterion: the vessel starts at rest with the environment on.
    pub transient_s: f64,
    pub lf_cutoff_hz: f64,
    /// None: the groups are lost from the start; Some(t): at t (transient consequence).
    pub failure_at_s: Option<f64>,
    /// The cases run: "intact" and redundancy group names.
    pub cases: Vec<String>,
}

impl Level3Plan {
    pub fn validate(&self) -> anyhow::Result<()> {
        if self.directions_deg.is_empty() || self.cases.is_empty() {
            bail!("a Level 3 plan needs at least one direction and one case");
        }
        if !(1..=HIGHEST_NUMBER).contains(&self.max_number) {
            bail!(
                "--max-number {} must be within 1..={HIGHEST_NUMBER}",
                self.max_number
            );
        }
        if self.seeds == 0 {
            bail!("--seeds must be at least 1 (the standard asks for 3)");
        }
        if !(self.transient_s >= 0.0 && self.duration_s > self.transient_s + 60.0) {
            bail!(
                "--duration-s {} must exceed --transient-s {} by more than 60 s",
                self.duration_s,
                self.transient_s
            );
        }
        if !(self.lf_cutoff_hz >= LOWEST_LF_CUTOFF_HZ && self.lf_cutoff_hz <= 1.0) {
            bail!(
                "--lf-cutoff-hz {} must be within [{LOWEST_LF_CUTOFF_HZ}, 1]: the standard lets the LF filter remove nothing below 0.04 Hz",
                self.lf_cutoff_hz
            );
        }
        if let Some(t) = self.failure_at_s {
            if !(t >= self.transient_s && t < self.duration_s - 60.0) {
                bail!("--failure-at-s {t} must lie after the transient and at least 60 s before the end");
            }
        }
        Ok(())
    }
}

/// A 2nd-order Butterworth low-pass (bilinear transform, pre-warped), started at rest at its
/// first input.
pub struct LowPass {
    b: [f64; 3],
    a: [f64; 2],
    x: [f64; 2],
    y: [f64; 2],
    started: bool,
}

impl LowPass {
    pub fn new(cutoff_hz: f64, sample_hz: f64) -> Self {
        let k = (std::f64::consts::PI * cutoff_hz / sample_hz).tan();
        let norm = 1.0 / (1.0 + std::f64::consts::SQRT_2 * k + k * k);
        let b0 = k * k * norm;
        Self {
            b: [b0, 2.0 * b0, b0],
            a: [
                2.0 * (k * k - 1.0) * norm,
                (1.0 - std::f64::consts::SQRT_2 * k + k * k) * norm,
            ],
            x: [0.0; 2],
            y: [0.0; 2],
            started: false,
        }
    }

    pub fn step(&mut self, x: f64) -> f64 {
        if !self.started {
            (self.x, self.y, self.started) = ([x; 2], [x; 2], true);
        }
        let y = self.b[0] * x + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }
}

/// One run judged by the criterion, from its recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunVerdict {
    pub pass: bool,
    pub samples: usize,
    pub max_offset_m: f64,
    pub mean_offset_m: f64,
    pub std_offset_m: f64,
    /// Signed LF heading deviation (deg).
    pub mean_heading_deg: f64,
    pub std_heading_deg: f64,
    pub max_abs_heading_deg: f64,
    /// Mean Σ|u| / Σ rating of the commands after the transient.
    pub mean_thrust_utilisation: f64,
    pub max_thrust_utilisation: f64,
    /// With a failure at a chosen time: the largest LF offset after it (m), and how long the
    /// LF offset stayed above the largest of the last 600 s before it (s; None = not back by
    /// the end).
    pub max_offset_after_failure_m: Option<f64>,
    pub recovery_s: Option<f64>,
}

/// How a run is judged: the LF filter, what is left out, the limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    pub transient_s: f64,
    pub lf_cutoff_hz: f64,
    pub failure_at_s: Option<f64>,
    pub position_limit_m: f64,
    pub heading_limit_deg: f64,
}

impl Level3Plan {
    /// The standard's criterion with this plan's filter and transient.
    pub fn criterion(&self) -> Criterion {
        Criterion {
            transient_s: self.transient_s,
            lf_cutoff_hz: self.lf_cutoff_hz,
            failure_at_s: self.failure_at_s,
            position_limit_m: POSITION_LIMIT_M,
            heading_limit_deg: HEADING_LIMIT_DEG,
        }
    }
}

/// Judges a recording: LF position and heading error against the setpoint in force.
pub fn judge(r: &Recording, plan: &Criterion, ratings_n: &[f64]) -> RunVerdict {
    let dt = match r.states.as_slice() {
        [a, b, ..] => (b.header.vessel_time_s - a.header.vessel_time_s).max(1e-3),
        _ => 0.1,
    };
    let mut lp = [0, 1, 2].map(|_| LowPass::new(plan.lf_cutoff_hz, 1.0 / dt));
    let (mut n, mut sum, mut sum2, mut max) = (0usize, 0.0, 0.0, 0.0f64);
    let (mut hsum, mut hsum2, mut hmax) = (0.0, 0.0, 0.0f64);
    let mut lf: Vec<(f64, f64)> = Vec::with_capacity(r.states.len());
    for (t, s) in r.telemetry_with_states() {
        let e = [
            s.eta[0] - t.setpoint[0],
            s.eta[1] - t.setpoint[1],
            angle_difference(s.eta[5], t.setpoint[2]).to_degrees(),
        ];
        let f = [lp[0].step(e[0]), lp[1].step(e[1]), lp[2].step(e[2])];
        let time = s.header.vessel_time_s;
        let offset = f[0].hypot(f[1]);
        lf.push((time, offset));
        if time < plan.transient_s {
            continue;
        }
        n += 1;
        sum += offset;
        sum2 += offset * offset;
        max = max.max(offset);
        hsum += f[2];
        hsum2 += f[2] * f[2];
        hmax = hmax.max(f[2].abs());
    }
    let count = n.max(1) as f64;
    let std = |s: f64, s2: f64| (s2 / count - (s / count).powi(2)).max(0.0).sqrt();
    let rated: f64 = ratings_n.iter().sum::<f64>().max(1.0);
    let (mut usum, mut umax, mut un) = (0.0, 0.0f64, 0usize);
    for c in r
        .commands
        .iter()
        .filter(|c| c.header.vessel_time_s >= plan.transient_s)
    {
        let u = c.thrust_n[..ratings_n.len()]
            .iter()
            .map(|v| v.abs())
            .sum::<f64>()
            / rated;
        usum += u;
        umax = umax.max(u);
        un += 1;
    }
    let (after, recovery) = match plan.failure_at_s {
        Some(tf) => {
            let before = lf
                .iter()
                .filter(|(t, _)| *t < tf && *t >= tf - 600.0)
                .map(|(_, o)| *o)
                .fold(0.0, f64::max);
            let after = lf
                .iter()
                .filter(|(t, _)| *t >= tf)
                .map(|(_, o)| *o)
                .fold(0.0, f64::max);
            let last_above = lf
                .iter()
                .rev()
                .find(|(t, o)| *t >= tf && *o > before)
                .map(|(t, _)| *t);
            let end = lf.last().map(|(t, _)| *t).unwrap_or(tf);
            let recovery = match last_above {
                None => Some(0.0),
                Some(t) if end - t > 2.0 * dt => Some(t - tf),
                Some(_) => None,
            };
            (Some(after), recovery)
        }
        None => (None, None),
    };
    RunVerdict {
        pass: n > 0 && max < plan.position_limit_m && hmax < plan.heading_limit_deg,
        samples: n,
        max_offset_m: max,
        mean_offset_m: sum / count,
        std_offset_m: std(sum, sum2),
        mean_heading_deg: hsum / count,
        std_heading_deg: std(hsum, hsum2),
        max_abs_heading_deg: hmax,
        mean_thrust_utilisation: usum / un.max(1) as f64,
        max_thrust_utilisation: umax,
        max_offset_after_failure_m: after,
        recovery_s: recovery,
    }
}

/// The recording of one run.
pub fn recording_path(
    out: &Path,
    case: &str,
    direction_deg: f64,
    number: u8,
    seed: u32,
) -> PathBuf {
    out.join("recordings")
        .join(campaign::scenario::slug(case))
        .join(format!("from_{direction_deg:05.1}"))
        .join(format!("bf{number:02}_seed{seed}.mcap"))
}

/// Loses `case`'s thrusters in `sc`: a plant fault at `failure_at_s` (None: from the start).
/// The controller deselects a thruster the feedback reports failed on its next cycle; one lost
/// from the start is also out of the allocation from the first cycle (limit zero, as an
/// operator deselects a thruster known to be lost before the vessel goes on DP).
pub(crate) fn lose(sc: &mut Scenario, case: &Case, failure_at_s: Option<f64>) {
    for &i in &case.lost {
        sc.environment.thruster_faults.push(ThrusterFault {
            at_s: failure_at_s.unwrap_or(0.0),
            thruster: i + 1,
            kind: FaultKind::Lost,
            fraction: None,
        });
        if failure_at_s.is_none() {
            let name = format!("thruster.{}.max_thrust_n", i + 1);
            sc.controller.insert(name, toml::Value::Float(0.0));
        }
    }
}

/// The scenario of one run.
pub fn scenario(
    plan: &Level3Plan,
    case: &Case,
    direction_deg: f64,
    number: u8,
    seed: u32,
) -> Scenario {
    let sea = SeaState::of_number(number);
    let mut sc = Scenario {
        name: format!(
            "Level 3, {}, from {direction_deg:.0}°, Beaufort {number}, seed {seed}",
            case.name
        ),
        duration_s: plan.duration_s,
        environment: collinear_environment(&sea, direction_deg.to_radians(), u64::from(seed), true),
        setpoints: vec![SetpointStep {
            at_s: 0.0,
            x_m: 0.0,
            y_m: 0.0,
            psi_deg: 0.0,
        }],
        controller_params: None,
        controller: Default::default(),
        transient_s: plan.transient_s,
        parameter_changes: Vec::new(),
        start: None,
        controller_step_s: campaign::runner::CONTROLLER_STEP_S,
    };
    lose(&mut sc, case, plan.failure_at_s);
    sc
}

/// One track's outcome as far as its recordings go.
#[derive(Debug, Clone, Serialize)]
pub struct TrackResult {
    pub case: String,
    pub direction_deg: f64,
    /// None while the track is incomplete (a row neither failed nor reached the plan's top).
    pub number: Option<u8>,
    /// Per row tried, each seed's verdict.
    pub rows: Vec<Vec<RunVerdict>>,
}

impl TrackResult {
    /// Statistics at the limiting condition (the number's row), pooled over the seeds.
    pub fn at_limit(&self) -> Option<&[RunVerdict]> {
        let n = usize::from(self.number?);
        (n >= 1).then(|| self.rows[n - 1].as_slice())
    }
}

fn cases_of(plan: &Level3Plan, all: &[Case]) -> anyhow::Result<Vec<Case>> {
    plan.cases
        .iter()
        .map(|name| {
            all.iter()
                .find(|c| &c.name == name)
                .cloned()
                .with_context(|| {
                    format!(
                    "case `{name}` is neither `intact` nor a redundancy group of the vessel ({})",
                    all.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                )
                })
        })
        .collect()
}

/// The verdict kept beside (or instead of) a run's recording.
fn verdict_path(recording: &Path) -> PathBuf {
    recording.with_extension("verdict.json")
}

/// What a Level 3 run keeps of each run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    /// The recording (≈ 32 MB per simulated hour) and its verdict.
    Recordings,
    /// Only the verdict (the run is judged from memory, no recording is written): for
    /// full-size analyses.
    Verdicts,
}

/// A run's verdict: its verdict file, else judged from its recording (and the verdict kept);
/// None when neither exists.
pub(crate) fn verdict_of(
    file: &Path,
    criterion: &Criterion,
    ratings: &[f64],
) -> anyhow::Result<Option<RunVerdict>> {
    let vfile = verdict_path(file);
    if let Ok(text) = std::fs::read_to_string(&vfile) {
        return Ok(Some(
            serde_json::from_str(&text).with_context(|| format!("reading {}", vfile.display()))?,
        ));
    }
    if !file.exists() {
        return Ok(None);
    }
    let r = Recording::read(file).with_context(|| format!("reading {}", file.display()))?;
    Ok(Some(judged(file, &r, criterion, ratings)?))
}

/// The verdict of the run of `file` from what it recorded, kept beside `file`.
fn judged(
    file: &Path,
    r: &Recording,
    criterion: &Criterion,
    ratings: &[f64],
) -> anyhow::Result<RunVerdict> {
    let v = judge(r, criterion, ratings);
    let vfile = verdict_path(file);
    shared_types::files::write_atomically(&vfile, serde_json::to_string_pretty(&v)?)
        .with_context(|| format!("writing {}", vfile.display()))?;
    Ok(v)
}

/// Walks (and with `models`, runs) one track; a run already recorded or judged is not run
/// again.
#[allow(clippy::too_many_arguments)]
fn track(
    out: &Path,
    plan: &Level3Plan,
    case: &Case,
    direction_deg: f64,
    models: Option<&Models>,
    keep: Keep,
    ratings: &[f64],
    made: &AtomicUsize,
) -> anyhow::Result<TrackResult> {
    let mut rows = Vec::new();
    let mut number = None;
    for n in 1..=plan.max_number {
        let mut verdicts = Vec::new();
        for seed in 1..=plan.seeds {
            let file = recording_path(out, &case.name, direction_deg, n, seed);
            let v = match (verdict_of(&file, &plan.criterion(), ratings)?, models) {
                (Some(v), _) => v,
                (None, None) => {
                    return Ok(TrackResult {
                        case: case.name.clone(),
                        direction_deg,
                        number: None,
                        rows,
                    })
                }
                (None, Some(m)) => {
                    std::fs::create_dir_all(file.parent().expect("a folder"))?;
                    let sc = scenario(plan, case, direction_deg, n, seed);
                    // Judged from memory; a verdict-only analysis writes no recording at all.
                    let r = match keep {
                        Keep::Recordings => run_kept(m, &m.params, &sc, &file),
                        Keep::Verdicts => run_unrecorded(m, &m.params, &sc),
                    }
                    .with_context(|| sc.name.clone())?;
                    made.fetch_add(1, Ordering::SeqCst);
                    judged(&file, &r, &plan.criterion(), ratings)?
                }
            };
            let pass = v.pass;
            verdicts.push(v);
            if !pass {
                break;
            }
        }
        let all_pass = verdicts.len() == plan.seeds as usize && verdicts.iter().all(|v| v.pass);
        rows.push(verdicts);
        if !all_pass {
            number = Some(n - 1);
            break;
        }
        if n == plan.max_number {
            number = Some(n);
        }
    }
    Ok(TrackResult {
        case: case.name.clone(),
        direction_deg,
        number,
        rows,
    })
}

/// Runs shard `shard` of `plan` into `out` on `threads` threads (each track's rows in order).
/// Returns (runs made, wall time s).
pub fn run_level3(
    out: &Path,
    plan: &Level3Plan,
    shard: Shard,
    threads: usize,
    keep: Keep,
) -> anyhow::Result<(usize, f64)> {
    plan.validate()?;
    std::fs::create_dir_all(out.join("recordings"))?;
    let plan_file = out.join(PLAN_FILE);
    match std::fs::read_to_string(&plan_file) {
        Ok(text) => {
            let earlier: Level3Plan = toml::from_str(&text)
                .with_context(|| format!("reading {}", plan_file.display()))?;
            if &earlier != plan {
                bail!("{} holds a different plan (another shard's or an earlier run's): use the same arguments, another --out, or --replace", plan_file.display());
            }
        }
        Err(_) => shared_types::files::write_atomically(&plan_file, toml::to_string(plan)?)?,
    }
    let models = Models::load(
        &plan.vessel_file,
        &plan.plant_file,
        Some(&plan.controller_params),
    )?;
    let ratings: Vec<f64> = models
        .vessel
        .thrusters
        .iter()
        .map(|t| t.max_thrust_n)
        .collect();
    let cases = cases_of(plan, &Case::all(&models.vessel))?;
    let tracks: Vec<(usize, f64)> = (0..cases.len())
        .flat_map(|c| plan.directions_deg.iter().map(move |d| (c, *d)))
        .enumerate()
        .filter(|(k, _)| shard.takes(*k))
        .map(|(_, t)| t)
        .collect();
    let start = Instant::now();
    let (next, made, done) = (
        AtomicUsize::new(0),
        AtomicUsize::new(0),
        AtomicUsize::new(0),
    );
    let errors = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, tracks.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(&(c, d)) = tracks.get(k) else { break };
                match track(out, plan, &cases[c], d, Some(&models), keep, &ratings, &made) {
                    Ok(t) => {
                        let finished = done.fetch_add(1, Ordering::SeqCst) + 1;
                        let elapsed = start.elapsed().as_secs_f64();
                        println!(
                            "[{finished}/{}] {} from {d:.0}°: number {} ({} runs made so far, {elapsed:.0} s; about {:.0} s left)",
                            tracks.len(),
                            cases[c].name,
                            t.number.map(|n| n.to_string()).unwrap_or_else(|| "?".into()),
                            made.load(Ordering::SeqCst),
                            elapsed / finished as f64 * (tracks.len() - finished) as f64
                        );
                    }
                    Err(e) => errors.lock().expect("errors").push(format!("{} from {d:.0}°: {e:#}", cases[c].name)),
                }
            });
        }
    });
    let errors = errors.into_inner().expect("errors");
    if !errors.is_empty() {
        bail!("{} tracks failed:\n{}", errors.len(), errors.join("\n"));
    }
    let wall = start.elapsed().as_secs_f64();
    let made = made.into_inner();
    // Each shard leaves its timing beside the recordings, for the report's CPU-hours.
    let timing = out.join("timing");
    std::fs::create_dir_all(&timing)?;
    shared_types::files::write_atomically(
        timing.join(format!("shard-{}-of-{}.json", shard.index, shard.count)),
        serde_json::to_string_pretty(&serde_json::json!({
            "runs_made": made, "wall_time_s": wall, "threads": threads,
            "simulated_s": made as f64 * plan.duration_s,
        }))?,
    )?;
    Ok((made, wall))
}

/// The results of every track from the recordings in `out` (nothing is run).
pub fn level3_results(out: &Path) -> anyhow::Result<(Level3Plan, Vec<TrackResult>)> {
    let plan_file = out.join(PLAN_FILE);
    let text = std::fs::read_to_string(&plan_file)
        .with_context(|| format!("reading {}", plan_file.display()))?;
    let plan: Level3Plan =
        toml::from_str(&text).with_context(|| format!("reading {}", plan_file.display()))?;
    let vessel = shared_types::config::VesselConfig::load(&plan.vessel_file)?;
    let ratings: Vec<f64> = vessel.thrusters.iter().map(|t| t.max_thrust_n).collect();
    let cases = cases_of(&plan, &Case::all(&vessel))?;
    let made = AtomicUsize::new(0);
    let mut tracks = Vec::new();
    for c in &cases {
        for d in &plan.directions_deg {
            tracks.push(track(
                out,
                &plan,
                c,
                *d,
                None,
                Keep::Verdicts,
                &ratings,
                &made,
            )?);
        }
    }
    Ok((plan, tracks))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A loss from the start is also out of the allocation from the first cycle; one during
    /// the run is only a plant fault, which the controller deselects from its feedback.
    #[test]
    fn a_lost_group_is_a_plant_fault_and_from_the_start_also_a_zero_limit() {
        let case = Case {
            name: "T2 lost".into(),
            lost: vec![1],
        };
        let empty = || toml::from_str::<Scenario>("name = \"s\"\nduration_s = 900.0").unwrap();
        let mut from_start = empty();
        lose(&mut from_start, &case, None);
        let f = &from_start.environment.thruster_faults;
        assert_eq!((f.len(), f[0].at_s, f[0].thruster), (1, 0.0, 2));
        assert_eq!(
            from_start.controller.get("thruster.2.max_thrust_n"),
            Some(&toml::Value::Float(0.0))
        );
        let mut during = empty();
        lose(&mut during, &case, Some(600.0));
        let f = &during.environment.thruster_faults;
        assert_eq!((f.len(), f[0].at_s, f[0].thruster), (1, 600.0, 2));
        assert!(during.controller.is_empty() && during.parameter_changes.is_empty());
    }

    /// DC gain 1 and −3 dB at the cut-off: the Butterworth response, not the code's own.
    #[test]
    fn low_pass_gain() {
        let (fc, fs) = (0.04, 10.0);
        let gain = |f: f64| {
            let mut lp = LowPass::new(fc, fs);
            let w = 2.0 * std::f64::consts::PI * f;
            let n = (200.0 / f * fs) as usize;
            let mut peak: f64 = 0.0;
            for k in 0..n {
                let y = lp.step((w * k as f64 / fs).sin());
                if k > n / 2 {
                    peak = peak.max(y.abs());
                }
            }
            peak
        };
        let mut dc = LowPass::new(fc, fs);
        let y = (0..2000).map(|_| dc.step(2.5)).last().unwrap();
        assert!((y - 2.5).abs() < 1e-9);
        assert!(
            (gain(fc) - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01,
            "{}",
            gain(fc)
        );
        // 2nd order: 1 / sqrt(1 + (f/fc)^4) at 0.2 Hz = 0.0400.
        assert!(
            (gain(0.2) - 1.0 / (1.0f64 + 625.0).sqrt()).abs() < 0.003,
            "{}",
            gain(0.2)
        );
    }
}
