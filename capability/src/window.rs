//! Operational time windows from a site forecast (the seed paper's "determine the operational
//! time window"): for each forecast step, can the vessel hold station at its heading — first by
//! the static balance (Level 2 loads, not necessarily collinear), then, for the marginal steps,
//! confirmed by time-domain runs of the full plant and controller — and which stretches of
//! steps are long enough for the operation.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{bail, Context};
use campaign::runner::{run_with, Models};
use campaign::scenario::{Scenario, SetpointStep, StartPose};
use campaign::shard::Shard;
use campaign::svg::line_plot;
use plant_sim::environment::{
    CurrentConditions, EnvironmentConfig, GustKind, WaveConditions, WindConditions,
};
use plant_sim::plant::PlantFiles;
use serde::{Deserialize, Serialize};

use crate::beaufort::SeaState;
use crate::quasi_static::{parallel, Analysis, Case, Level, LoadModel, QuasiStaticInputs};
use crate::time_domain::{lose, verdict_of, Criterion, RunVerdict, LOWEST_LF_CUTOFF_HZ};

/// One forecast step. Waves and wind come from their direction (meteorological convention),
/// the current goes towards its own (oceanographic); degrees from north.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForecastStep {
    /// Hours from the forecast's start.
    pub time_h: f64,
    pub hs_m: f64,
    pub tp_s: f64,
    pub wave_from_deg: f64,
    pub wind_m_s: f64,
    pub wind_from_deg: f64,
    pub current_m_s: f64,
    pub current_towards_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ForecastToml {
    #[serde(rename = "step")]
    steps: Vec<ForecastStep>,
}

const COLUMNS: [&str; 8] = [
    "time_h",
    "hs_m",
    "tp_s",
    "wave_from_deg",
    "wind_m_s",
    "wind_from_deg",
    "current_m_s",
    "current_towards_deg",
];

/// Reads a forecast: CSV with a header naming the eight columns (any order), or TOML with
/// `[[step]]` tables. Every value is checked; an error names the file, the line and the column.
pub fn load_forecast(file: &Path) -> anyhow::Result<Vec<ForecastStep>> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let steps = if file.extension().and_then(|e| e.to_str()) == Some("toml") {
        toml::from_str::<ForecastToml>(&text)
            .with_context(|| format!("{}", file.display()))?
            .steps
    } else {
        parse_csv(file, &text)?
    };
    validate(file, &steps)?;
    Ok(steps)
}

fn parse_csv(file: &Path, text: &str) -> anyhow::Result<Vec<ForecastStep>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .with_context(|| format!("{}: empty forecast", file.display()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut index = [0usize; 8];
    for (k, col) in COLUMNS.iter().enumerate() {
        index[k] = names.iter().position(|n| n == col).with_context(|| {
            format!(
                "{}: the header has no column `{col}` (it needs {})",
                file.display(),
                COLUMNS.join(", ")
            )
        })?;
    }
    if let Some(extra) = names.iter().find(|n| !COLUMNS.contains(n)) {
        bail!(
            "{}: unknown column `{extra}` (the columns are {})",
            file.display(),
            COLUMNS.join(", ")
        );
    }
    let mut steps = Vec::new();
    for (line, l) in lines {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            bail!(
                "{}:{}: {} values for {} columns",
                file.display(),
                line + 1,
                cells.len(),
                names.len()
            );
        }
        let mut v = [0.0; 8];
        for k in 0..8 {
            v[k] = cells[index[k]].parse().map_err(|_| {
                anyhow::anyhow!(
                    "{}:{}: `{}` = `{}` is not a number",
                    file.display(),
                    line + 1,
                    COLUMNS[k],
                    cells[index[k]]
                )
            })?;
        }
        steps.push(ForecastStep {
            time_h: v[0],
            hs_m: v[1],
            tp_s: v[2],
            wave_from_deg: v[3],
            wind_m_s: v[4],
            wind_from_deg: v[5],
            current_m_s: v[6],
            current_towards_deg: v[7],
        });
    }
    Ok(steps)
}

fn validate(file: &Path, steps: &[ForecastStep]) -> anyhow::Result<()> {
    if steps.len() < 2 {
        bail!(
            "{}: a forecast needs at least two steps (each lasts until the next)",
            file.display()
        );
    }
    for (i, s) in steps.iter().enumerate() {
        let all = [
            s.time_h,
            s.hs_m,
            s.tp_s,
            s.wave_from_deg,
            s.wind_m_s,
            s.wind_from_deg,
            s.current_m_s,
            s.current_towards_deg,
        ];
        if let Some(k) = all.iter().position(|v| !v.is_finite()) {
            bail!(
                "{}: step {i}: `{}` is not finite",
                file.display(),
                COLUMNS[k]
            );
        }
        for (name, v, max) in [
            ("hs_m", s.hs_m, 30.0),
            ("wind_m_s", s.wind_m_s, 80.0),
            ("current_m_s", s.current_m_s, 5.0),
        ] {
            if !(0.0..=max).contains(&v) {
                bail!(
                    "{}: step {i}: `{name}` = {v} is outside [0, {max}]",
                    file.display()
                );
            }
        }
        if s.hs_m > 0.0 && !(1.0..=30.0).contains(&s.tp_s) {
            bail!(
                "{}: step {i}: `tp_s` = {} must be within [1, 30] s with waves",
                file.display(),
                s.tp_s
            );
        }
        if i > 0 && s.time_h <= steps[i - 1].time_h {
            bail!(
                "{}: step {i}: `time_h` must increase ({} after {})",
                file.display(),
                s.time_h,
                steps[i - 1].time_h
            );
        }
    }
    Ok(())
}

/// The vessel's heading: fixed, or per step the one that needs the least of the busiest
/// thruster within ±range of the nominal (5° apart).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeadingChoice {
    pub nominal_deg: f64,
    pub range_deg: f64,
}

impl HeadingChoice {
    fn candidates(&self) -> Vec<f64> {
        let n = (self.range_deg / 5.0).floor() as i32;
        let mut c: Vec<f64> = (-n..=n)
            .map(|k| (self.nominal_deg + 5.0 * f64::from(k)).rem_euclid(360.0))
            .collect();
        // Nominal first, so that ties keep it.
        c.sort_by(|a, b| {
            angle_off(*a, self.nominal_deg).total_cmp(&angle_off(*b, self.nominal_deg))
        });
        c
    }
}

fn angle_off(a: f64, b: f64) -> f64 {
    shared_types::frames::angle_difference(a.to_radians(), b.to_radians()).abs()
}

/// What the operation needs, and how steps are judged.
#[derive(Debug, Clone, Serialize)]
pub struct WindowOptions {
    pub heading: HeadingChoice,
    /// Hold with every redundancy group lost too (worst-case single failure), not only intact.
    pub wcsf: bool,
    pub min_duration_h: f64,
    pub max_offset_m: f64,
    pub max_heading_deg: f64,
    pub load_factor: f64,
    /// A step whose busiest thruster needs at least this share of its limit is marginal.
    pub marginal_utilisation: f64,
    pub confirm: Confirm,
    pub confirm_duration_s: f64,
    pub transient_s: f64,
    pub gamma: f64,
    pub controller_params: PathBuf,
    #[serde(skip)]
    pub threads: usize,
    /// Only this shard of the time-domain confirmations (in step order).
    #[serde(skip)]
    pub shard: Shard,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
pub enum Confirm {
    /// Statics only.
    None,
    /// Time-domain runs for the marginal steps.
    Marginal,
    /// Time-domain runs for every step that holds statically.
    All,
}

#[derive(Debug, Clone, Serialize)]
pub struct StepResult {
    pub time_h: f64,
    pub heading_deg: f64,
    /// The static balance holds (for every case the operation needs).
    pub holds: bool,
    /// The busiest thruster's share of its limit, in the worst case needed.
    pub utilisation: f64,
    /// The case that limits the step (intact, or the worst group).
    pub limiting_case: String,
    pub confirmed: Option<RunVerdict>,
    pub ok: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct Window {
    pub start_h: f64,
    pub end_h: f64,
    pub duration_h: f64,
    pub long_enough: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct WindowReport {
    pub forecast: String,
    pub options: WindowOptions,
    pub steps: Vec<StepResult>,
    pub windows: Vec<Window>,
}

/// A forecast step as a plant environment (no gusts: mean loads; `gusts` for a time run).
pub(crate) fn environment(
    s: &ForecastStep,
    seed: u64,
    gamma: f64,
    gusts: bool,
) -> EnvironmentConfig {
    EnvironmentConfig {
        waves: (s.hs_m > 0.0).then_some(WaveConditions {
            hs_m: s.hs_m,
            tp_s: s.tp_s,
            gamma,
            direction_deg: (s.wave_from_deg + 180.0).rem_euclid(360.0),
            seed,
            components: 200,
            drift: true,
            first_order: true,
        }),
        wind: (s.wind_m_s > 0.0).then_some(WindConditions {
            speed_m_s: s.wind_m_s,
            direction_deg: (s.wind_from_deg + 180.0).rem_euclid(360.0),
            gust: gusts.then_some(GustKind::Npd),
            gust_seed: seed,
        }),
        current: (s.current_m_s > 0.0).then_some(CurrentConditions {
            speed_m_s: s.current_m_s,
            direction_deg: s.current_towards_deg,
        }),
        thruster_faults: Vec::new(),
    }
}

/// The windows: runs of consecutive good steps, each step lasting until the next (the last as
/// long as the one before it).
pub fn windows(steps: &[StepResult], min_duration_h: f64) -> Vec<Window> {
    let end_of = |k: usize| {
        if k + 1 < steps.len() {
            steps[k + 1].time_h
        } else {
            steps[k].time_h + (steps[k].time_h - steps[k.saturating_sub(1)].time_h)
        }
    };
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for k in 0..=steps.len() {
        let good = k < steps.len() && steps[k].ok;
        match (good, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                let (a, b) = (steps[s].time_h, end_of(k - 1));
                out.push(Window {
                    start_h: a,
                    end_h: b,
                    duration_h: b - a,
                    long_enough: b - a >= min_duration_h - 1e-9,
                });
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Runs the window analysis of `forecast` into `out`.
pub fn run_window(
    forecast_file: &Path,
    vessel: &Path,
    plant: &Path,
    o: &WindowOptions,
    out: &Path,
) -> anyhow::Result<WindowReport> {
    if !(o.max_offset_m > 0.0
        && o.max_heading_deg > 0.0
        && o.min_duration_h >= 0.0
        && o.load_factor > 0.0)
    {
        bail!("--max-offset-m, --max-heading-deg and --load-factor must be positive, --min-duration-h ≥ 0");
    }
    if !(0.0..=180.0).contains(&o.heading.range_deg) {
        bail!(
            "--heading-range-deg {} must be within [0, 180]",
            o.heading.range_deg
        );
    }
    let forecast = load_forecast(forecast_file)?;
    let f = PlantFiles::load(vessel, plant, None)?;
    let inp = QuasiStaticInputs {
        vessel: &f.vessel,
        plant: &f.config,
        db: &f.db,
        level: Level::Two,
        step_deg: 10.0,
        threads: o.threads,
    };
    let analysis = Analysis::level2(&inp)?;
    let LoadModel::Project(model) = &analysis.loads else {
        unreachable!("level 2")
    };
    let all = Case::all(&f.vessel);
    let cases: Vec<Case> = if o.wcsf {
        all
    } else {
        all.into_iter().take(1).collect()
    };
    // Statics, per step: the heading that needs the least of the busiest thruster.
    let statics = parallel(
        forecast.len(),
        o.threads,
        |k| -> anyhow::Result<(f64, bool, f64, String)> {
            let s = &forecast[k];
            let sea = SeaState {
                wind_m_s: s.wind_m_s,
                hs_m: s.hs_m,
                tp_s: if s.hs_m > 0.0 { s.tp_s } else { 1.0 },
                current_m_s: s.current_m_s,
            };
            let env = environment(s, 0, o.gamma, false);
            let mut best: Option<(f64, bool, f64, String)> = None;
            for psi in o.heading.candidates() {
                let load = model.loads(&env, psi.to_radians()).total();
                let demand = load.map(|v| -o.load_factor * v);
                let beta = (s.wave_from_deg - psi).to_radians();
                let (mut holds, mut worst, mut limiting) = (true, 0.0f64, String::from("intact"));
                for case in &cases {
                    let (limits, _) = analysis.limits(case, &sea, beta)?;
                    let b = crate::balance::balance(analysis.vessel, &limits, demand, None)?;
                    let u = (0..limits.ahead_n.len())
                        .filter(|i| !limits.lost[*i])
                        .map(|i| {
                            let lim = if b.actuation.thrust_n[i] >= 0.0 {
                                limits.ahead_n[i]
                            } else {
                                limits.astern_n[i]
                            };
                            b.actuation.thrust_n[i].abs() / lim.max(1.0)
                        })
                        .fold(0.0, f64::max);
                    if !b.holds || u > worst {
                        limiting = case.name.clone();
                    }
                    holds &= b.holds;
                    worst = worst.max(if b.holds { u } else { f64::INFINITY });
                }
                let better = match &best {
                    None => true,
                    Some((_, h, w, _)) => (holds && !h) || (holds == *h && worst < *w - 1e-6),
                };
                if better {
                    best = Some((psi, holds, worst, limiting));
                }
            }
            Ok(best.expect("at least the nominal heading"))
        },
    );
    let statics = statics.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
    // Time-domain confirmation of the steps that need it, in step order (shardable).
    let need: Vec<usize> = (0..forecast.len())
        .filter(|k| {
            let (_, holds, u, _) = &statics[*k];
            *holds
                && match o.confirm {
                    Confirm::None => false,
                    Confirm::Marginal => *u >= o.marginal_utilisation,
                    Confirm::All => true,
                }
        })
        .collect();
    let criterion = Criterion {
        transient_s: o.transient_s,
        lf_cutoff_hz: LOWEST_LF_CUTOFF_HZ,
        failure_at_s: None,
        position_limit_m: o.max_offset_m,
        heading_limit_deg: o.max_heading_deg,
    };
    let ratings: Vec<f64> = f.vessel.thrusters.iter().map(|t| t.max_thrust_n).collect();
    let recordings = out.join("recordings");
    std::fs::create_dir_all(&recordings)?;
    let file_of = |k: usize| recordings.join(format!("step_{k:04}.mcap"));
    let mine: Vec<usize> = need
        .iter()
        .enumerate()
        .filter(|(p, _)| o.shard.takes(*p))
        .map(|(_, k)| *k)
        .collect();
    // Steps confirmed in this folder before (a rerun, a resumed shard) are not run again.
    let mut mine_todo = Vec::with_capacity(mine.len());
    for k in mine {
        if verdict_of(&file_of(k), &criterion, &ratings)?.is_none() {
            mine_todo.push(k);
        }
    }
    let mine = mine_todo;
    if !mine.is_empty() {
        let models = Models::load(vessel, plant, Some(&o.controller_params))?;
        println!(
            "confirming {} of {} steps with {:.0} s time-domain runs on {} threads",
            mine.len(),
            forecast.len(),
            o.confirm_duration_s,
            o.threads
        );
        let (started, done) = (std::time::Instant::now(), AtomicUsize::new(0));
        let made = parallel(mine.len(), o.threads, |j| -> anyhow::Result<()> {
            let k = mine[j];
            let file = file_of(k);
            let (psi, _, _, limiting) = &statics[k];
            let psi = *psi;
            let mut sc = Scenario {
                name: format!(
                    "window step {k} at {:.1} h, heading {psi:.0}°",
                    forecast[k].time_h
                ),
                duration_s: o.confirm_duration_s,
                environment: environment(&forecast[k], k as u64 + 1, o.gamma, true),
                setpoints: vec![SetpointStep {
                    at_s: 0.0,
                    x_m: 0.0,
                    y_m: 0.0,
                    psi_deg: psi,
                }],
                controller_params: None,
                controller: Default::default(),
                transient_s: o.transient_s,
                parameter_changes: Vec::new(),
                start: Some(StartPose {
                    x_m: 0.0,
                    y_m: 0.0,
                    psi_deg: psi,
                }),
                controller_step_s: campaign::runner::CONTROLLER_STEP_S,
            };
            // The limiting case is the one confirmed (a group lost from the start).
            if let Some(case) = cases.iter().find(|c| &c.name == limiting) {
                lose(&mut sc, case, None);
            }
            run_with(&models, &models.params, &sc, &file).with_context(|| sc.name.clone())?;
            let verdict = verdict_of(&file, &criterion, &ratings)?;
            let finished = done.fetch_add(1, Ordering::SeqCst) + 1;
            let elapsed = started.elapsed().as_secs_f64();
            println!(
                "[{finished}/{}] step {k} at {:.1} h: {} ({elapsed:.0} s; about {:.0} s left)",
                mine.len(),
                forecast[k].time_h,
                match verdict {
                    Some(v) if v.pass => "holds",
                    Some(_) => "does not hold",
                    None => "no verdict",
                },
                elapsed / finished as f64 * (mine.len() - finished) as f64
            );
            Ok(())
        });
        made.into_iter().collect::<anyhow::Result<Vec<_>>>()?;
    }
    let mut steps = Vec::with_capacity(forecast.len());
    for (k, (psi, holds, u, limiting)) in statics.into_iter().enumerate() {
        let confirmed = if need.contains(&k) {
            verdict_of(&file_of(k), &criterion, &ratings)?
        } else {
            None
        };
        let ok = holds
            && confirmed
                .as_ref()
                .map(|v| v.pass)
                .unwrap_or(!need.contains(&k));
        steps.push(StepResult {
            time_h: forecast[k].time_h,
            heading_deg: psi,
            holds,
            utilisation: u,
            limiting_case: limiting,
            confirmed,
            ok,
        });
    }
    let pending = need
        .iter()
        .filter(|k| steps[**k].confirmed.is_none())
        .count();
    let report = WindowReport {
        forecast: forecast_file.display().to_string(),
        options: o.clone(),
        windows: windows(&steps, o.min_duration_h),
        steps,
    };
    write_report(out, &forecast, &report, pending)?;
    Ok(report)
}

fn write_report(
    out: &Path,
    forecast: &[ForecastStep],
    r: &WindowReport,
    pending: usize,
) -> anyhow::Result<()> {
    let o = &r.options;
    let t: Vec<f64> = r.steps.iter().map(|s| s.time_h).collect();
    let series = |f: &dyn Fn(usize) -> f64| {
        t.iter()
            .enumerate()
            .map(|(k, t)| (*t, f(k)))
            .collect::<Vec<_>>()
    };
    shared_types::files::write_atomically(
        out.join("timeline.svg"),
        line_plot(
            "Operational window: busiest thruster and the window",
            "time (h)",
            "%",
            &[
                (
                    "busiest thruster (% of limit)".into(),
                    series(&|k| (100.0 * r.steps[k].utilisation).min(150.0)),
                ),
                (
                    "window open (100) / closed (0)".into(),
                    series(&|k| if r.steps[k].ok { 100.0 } else { 0.0 }),
                ),
            ],
        ),
    )?;
    shared_types::files::write_atomically(
        out.join("metocean.svg"),
        line_plot(
            "Forecast",
            "time (h)",
            "m, m/s, m/s x10",
            &[
                ("Hs (m)".into(), series(&|k| forecast[k].hs_m)),
                ("wind (m/s)".into(), series(&|k| forecast[k].wind_m_s)),
                (
                    "current (m/s x10)".into(),
                    series(&|k| 10.0 * forecast[k].current_m_s),
                ),
            ],
        ),
    )?;
    let mut md = format!("# Operational windows: {}\n\nComputed by `holdfast window`. Operation: at least {:.1} h with the LF offset within {} m and heading within {}°, {}; heading {}. Each step holds when the static balance of {} × the mean loads (the project's models, waves JONSWAP γ {}) is met by the thrusters (the controller's allocator, the vessel file's ratings with DNV-ST-0111 losses); ",
        r.forecast, o.min_duration_h, o.max_offset_m, o.max_heading_deg,
        if o.wcsf { "intact and with every redundancy group lost (worst-case single failure)" } else { "intact" },
        if o.heading.range_deg > 0.0 { format!("chosen per step within {:.0}° ± {:.0}° (least busiest thruster)", o.heading.nominal_deg, o.heading.range_deg) } else { format!("fixed at {:.0}°", o.heading.nominal_deg) },
        o.load_factor, o.gamma);
    md += &match o.confirm {
        Confirm::None => "no time-domain confirmation.\n".to_string(),
        Confirm::Marginal => format!("steps whose busiest thruster needs {:.0} % or more are confirmed by a {:.0} s time-domain run (first {:.0} s left out).\n", 100.0 * o.marginal_utilisation, o.confirm_duration_s, o.transient_s),
        Confirm::All => format!("every step that holds is confirmed by a {:.0} s time-domain run (first {:.0} s left out).\n", o.confirm_duration_s, o.transient_s),
    };
    if pending > 0 {
        let _ = writeln!(md, "\n**Incomplete**: {pending} time-domain confirmations are not done yet (other shards); their steps count as closed.");
    }
    md += "\n![timeline](timeline.svg)\n\n![forecast](metocean.svg)\n\n## Windows\n\n| start (h) | end (h) | duration (h) | long enough |\n|---|---|---|---|\n";
    for w in &r.windows {
        let _ = writeln!(
            md,
            "| {:.1} | {:.1} | {:.1} | {} |",
            w.start_h,
            w.end_h,
            w.duration_h,
            if w.long_enough { "yes" } else { "no" }
        );
    }
    if r.windows.is_empty() {
        md += "| none | | | |\n";
    }
    md += "\n## Steps\n\n| time (h) | Hs (m) | Tp (s) | waves from | wind (m/s) | wind from | current (m/s) | current towards | heading | holds | busiest thruster | limiting case | time domain: max LF offset (m) / heading (°) | open |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (s, f) in r.steps.iter().zip(forecast) {
        let td = s
            .confirmed
            .as_ref()
            .map(|v| format!("{:.2} / {:.2}", v.max_offset_m, v.max_abs_heading_deg))
            .unwrap_or_else(|| "n/a".into());
        let _ = writeln!(md, "| {:.1} | {:.1} | {:.1} | {:.0}° | {:.1} | {:.0}° | {:.2} | {:.0}° | {:.0}° | {} | {} | {} | {} | {} |", s.time_h, f.hs_m, f.tp_s, f.wave_from_deg, f.wind_m_s, f.wind_from_deg, f.current_m_s, f.current_towards_deg, s.heading_deg, if s.holds { "yes" } else { "no" }, if s.utilisation.is_finite() { format!("{:.0} %", 100.0 * s.utilisation) } else { "n/a".into() }, s.limiting_case, td, if s.ok { "yes" } else { "no" });
    }
    shared_types::files::write_atomically(out.join("window.md"), md)?;
    shared_types::files::write_atomically(
        out.join("window.json"),
        serde_json::to_string_pretty(r)?,
    )?;
    Ok(())
}
