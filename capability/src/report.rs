//! The capability report: Markdown with polar plots (SVG) and a JSON file of every number.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;
use campaign::svg::polar_series;
use serde::Serialize;

use crate::beaufort::SeaState;
use crate::beaufort::HIGHEST_NUMBER;
use crate::level1_loads::{prescriptive_loads, DnvLoads, Level1Hull};
use crate::quasi_static::{ConsequenceReport, LoadModel, QuasiStaticResult, LOAD_FACTOR};
use crate::time_domain::{HEADING_LIMIT_DEG, POSITION_LIMIT_M};

/// What the analysis was run on, stated at the top of the report.
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    pub vessel_file: String,
    pub plant_file: String,
    pub version: String,
    pub wall_time_s: f64,
}

/// Number and wind polars of one quasi-static result; returns the Markdown image links.
fn polars(out: &Path, r: &QuasiStaticResult) -> anyhow::Result<String> {
    let l = r.level_number();
    let mut numbers: Vec<(String, Vec<f64>)> = r
        .cases
        .iter()
        .map(|c| {
            (
                c.case.name.clone(),
                c.numbers().iter().map(|n| f64::from(*n)).collect(),
            )
        })
        .collect();
    let mut winds: Vec<(String, Vec<f64>)> = r
        .cases
        .iter()
        .map(|c| {
            (
                c.case.name.clone(),
                c.directions.iter().map(|d| d.limiting_wind_m_s).collect(),
            )
        })
        .collect();
    if let Some(w) = &r.wcsf {
        numbers.push((
            "combined WCSF".into(),
            w.iter().map(|n| f64::from(*n)).collect(),
        ));
        winds.push(("combined WCSF".into(), r.wcsf_wind()));
    }
    let files = [
        (
            format!("level{l}_numbers.svg"),
            format!("Level {l}: DP capability number (environment from, 0° = bow)"),
            "",
            &numbers,
        ),
        (
            format!("level{l}_wind.svg"),
            format!("Level {l}: limiting wind speed (environment from, 0° = bow)"),
            "m/s",
            &winds,
        ),
    ];
    let mut md = String::new();
    for (file, title, unit, series) in files {
        shared_types::files::write_atomically(
            out.join(&file),
            polar_series(&title, unit, &r.directions_deg, series),
        )
        .with_context(|| format!("writing {}", out.join(&file).display()))?;
        let _ = write!(md, "![{title}]({file}) ");
    }
    Ok(md + "\n")
}

fn level_section(out: &Path, r: &QuasiStaticResult) -> anyhow::Result<String> {
    let l = r.level_number();
    let mut md = format!("\n## Level {l}: **{}**\n\n", r.notation);
    md += &polars(out, r)?;
    md += "\n| from | ";
    for c in &r.cases {
        let _ = write!(md, "{} | ", c.case.name);
    }
    if r.wcsf.is_some() {
        md += "WCSF | ";
    }
    md += "limiting wind intact (m/s) | ";
    if r.wcsf.is_some() {
        md += "limiting wind WCSF (m/s) | ";
    }
    for n in &r.thruster_names {
        let _ = write!(md, "{n} | ");
    }
    md += "total |\n|";
    let cols = r.cases.len() + 2 * usize::from(r.wcsf.is_some()) + 2 + r.thruster_names.len() + 1;
    md += &"---|".repeat(cols);
    md += "\n";
    let wcsf_wind = r.wcsf_wind();
    for (k, d) in r.directions_deg.iter().enumerate() {
        let _ = write!(md, "| {d:.0}° | ");
        for c in &r.cases {
            let _ = write!(md, "{} | ", c.directions[k].number);
        }
        if let Some(w) = &r.wcsf {
            let _ = write!(md, "{} | ", w[k]);
        }
        let intact = &r.cases[0].directions[k];
        let _ = write!(md, "{:.1} | ", intact.limiting_wind_m_s);
        if r.wcsf.is_some() {
            let _ = write!(md, "{:.1} | ", wcsf_wind[k]);
        }
        for u in &intact.utilisation {
            match u {
                Some(u) => {
                    let _ = write!(md, "{:.0} % | ", 100.0 * u);
                }
                None => md += "n/a | ",
            }
        }
        let _ = writeln!(md, "{:.0} % |", 100.0 * intact.total_utilisation);
    }
    let _ = writeln!(md, "\nThruster utilisation: intact, at each direction's number, thrust before losses as a share of the maximum nominal thrust ({}).", r.thruster_names.iter().zip(&r.ratings_n).map(|(n, t)| format!("{n} {:.0} kN", t / 1e3)).collect::<Vec<_>>().join(", "));
    Ok(md)
}

/// Level 1 beside Level 2: the factored loads of both at Level 1's B number, every 30°.
fn load_comparison(hull: &Level1Hull, level2: &LoadModel<'_>, b_number: u8) -> String {
    let sea = SeaState::of_number(b_number.max(1));
    let mut md = format!("\n## Level 1 beside Level 2: loads at Beaufort {} (the Level 1 B number)\n\nFactored by {LOAD_FACTOR}; body frame (X forward, Y starboard, N bow to starboard).\n\n| from | L1 X (kN) | L2 X (kN) | L1 Y (kN) | L2 Y (kN) | L1 N (kN·m) | L2 N (kN·m) |\n|---|---|---|---|---|---|---|\n", b_number.max(1));
    for k in 0..12 {
        let d = 30.0 * k as f64;
        let b = d.to_radians();
        let l1 = DnvLoads::to_body(prescriptive_loads(hull, &sea, b).total())
            .map(|v| LOAD_FACTOR * v / 1e3);
        let l2 = level2.loads(&sea, b).map(|v| LOAD_FACTOR * v / 1e3);
        let _ = writeln!(
            md,
            "| {d:.0}° | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
            l1[0], l2[0], l1[1], l2[1], l1[2], l2[2]
        );
    }
    md += "\nThe standard asks for the differences to be justified. Level 1's formulas are fixed coefficients on areas; Level 2 is the plant's own models: Blendermann's loaded-tanker wind coefficients, Hoerner cross-flow drag with ITTC friction plus the Munk moment for current, and the BEM mean drift of the bundled hull in a long-crested PM sea.\n";
    md
}

fn consequence_section(c: &ConsequenceReport) -> String {
    let mut md = format!("\n## Consequence analysis: {}\n\nEach redundancy group lost against the environment turned to come from every direction, mean loads factored by {}, the project's load models and the vessel file's ratings with the standard's losses. Drift-off: the distance and heading change the unbalanced load gives from rest in {:.0} s against the low-frequency inertia, damping neglected (an upper bound).\n\n| case | directions it cannot hold | largest drift-off in {:.0} s (m) | largest heading drift (°) |\n|---|---|---|---|\n", c.environment, c.load_factor, c.drift_off_s, c.drift_off_s);
    for (case, rows) in &c.cases {
        let fails: Vec<String> = rows
            .iter()
            .filter(|r| !r.holds)
            .map(|r| format!("{:.0}°", r.direction_deg))
            .collect();
        let drift = rows.iter().map(|r| r.drift_off_m).fold(0.0, f64::max);
        let heading = rows.iter().map(|r| r.heading_drift_deg).fold(0.0, f64::max);
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} | {:.1} |",
            case.name,
            if fails.is_empty() {
                "none".into()
            } else {
                fails.join(", ")
            },
            drift,
            heading
        );
    }
    md += "\n### Single points of failure\n\nPer direction, the groups whose loss alone loses a position the intact vessel holds.\n\n| from | single points of failure |\n|---|---|\n";
    for (d, names) in c.single_points_of_failure() {
        let _ = writeln!(
            md,
            "| {d:.0}° | {} |",
            if names.is_empty() {
                "none".into()
            } else {
                names.join(", ")
            }
        );
    }
    md
}

#[derive(Serialize)]
struct QuasiStaticJson<'a> {
    run: &'a RunInfo,
    levels: &'a [QuasiStaticResult],
    consequences: Option<&'a ConsequenceReport>,
}

/// Writes `capability.md`, `capability.json` and the polars into `out`.
pub fn write_quasi_static(
    out: &Path,
    info: &RunInfo,
    results: &[QuasiStaticResult],
    comparison: Option<(&Level1Hull, &LoadModel<'_>)>,
    consequences: Option<&ConsequenceReport>,
    method_notes: &str,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let vessel = results.first().map(|r| r.vessel.as_str()).unwrap_or("");
    let mut md = format!("# DP capability: {vessel}\n\nDNV-ST-0111, computed by `holdfast capability` (Holdfast {}) from `{}` and `{}` in {:.1} s.\n\n", info.version, info.vessel_file, info.plant_file, info.wall_time_s);
    for r in results {
        let _ = writeln!(md, "- **{}**", r.notation);
    }
    md += "\nA, B: intact (lowest within ±30° of the bow, lowest over 360°); C, D: the same for the worst-case single failure (the lowest number over the redundancy groups, per direction). Directions are where the environment comes from, clockwise from the bow; wind, waves and current collinear.\n";
    md += method_notes;
    for r in results {
        md += &level_section(out, r)?;
    }
    if let (Some((hull, l2)), Some(l1)) =
        (comparison, results.iter().find(|r| r.level_number() == 1))
    {
        md += &load_comparison(hull, l2, l1.notation.b);
    }
    if let Some(c) = consequences {
        md += &consequence_section(c);
    }
    shared_types::files::write_atomically(out.join("capability.md"), md)?;
    shared_types::files::write_atomically(
        out.join("capability.json"),
        serde_json::to_string_pretty(&QuasiStaticJson {
            run: info,
            levels: results,
            consequences,
        })?,
    )?;
    Ok(())
}

/// What the shards recorded of their cost (`timing/*.json`).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Level3Cost {
    pub runs_made: usize,
    pub wall_time_s: f64,
    pub cpu_s: f64,
    pub simulated_s: f64,
}

fn level3_cost(out: &Path) -> Level3Cost {
    let mut c = Level3Cost::default();
    for e in std::fs::read_dir(out.join("timing"))
        .into_iter()
        .flatten()
        .flatten()
    {
        let Ok(text) = std::fs::read_to_string(e.path()) else {
            continue;
        };
        let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
            continue;
        };
        let f = |k: &str| v.get(k).and_then(|x| x.as_f64()).unwrap_or(0.0);
        c.runs_made += f("runs_made") as usize;
        c.wall_time_s += f("wall_time_s");
        c.cpu_s += f("wall_time_s") * f("threads");
        c.simulated_s += f("simulated_s");
    }
    c
}

#[derive(Serialize)]
struct Level3Json<'a> {
    plan: &'a crate::time_domain::Level3Plan,
    notation: Option<crate::numbers::Notation>,
    tracks: &'a [crate::time_domain::TrackResult],
}

/// Writes the Level 3 report (`capability.md`, `capability.json`, polars) from the recordings
/// in `out` alone; shards merged in one folder give the report of one run. Returns the
/// notation, or None while tracks are incomplete (they are listed).
pub fn write_level3(out: &Path) -> anyhow::Result<Option<crate::numbers::Notation>> {
    use crate::numbers::{combined_wcsf, Notation};
    let (plan, tracks) = crate::time_domain::level3_results(out)?;
    let nd = plan.directions_deg.len();
    let incomplete: Vec<String> = tracks
        .iter()
        .filter(|t| t.number.is_none())
        .map(|t| format!("{} from {:.0}°", t.case, t.direction_deg))
        .collect();
    let numbers: Vec<Vec<u8>> = plan
        .cases
        .iter()
        .enumerate()
        .map(|(c, _)| {
            (0..nd)
                .map(|d| tracks[c * nd + d].number.unwrap_or(0))
                .collect()
        })
        .collect();
    let intact = plan.cases.iter().position(|c| c == "intact");
    let groups: Vec<Vec<u8>> = plan
        .cases
        .iter()
        .zip(&numbers)
        .filter(|(c, _)| c.as_str() != "intact")
        .map(|(_, n)| n.clone())
        .collect();
    let wcsf = combined_wcsf(&groups);
    let notation = match (incomplete.is_empty(), intact) {
        (true, Some(i)) => Some(Notation::new(
            3,
            &plan.directions_deg,
            &numbers[i],
            wcsf.as_deref(),
        )),
        _ => None,
    };
    let mut md = String::from("# DP capability, Level 3 (time domain)\n\nComputed by `holdfast report` from the recordings in `recordings/` alone (DNV-ST-0111 [6]).\n\n");
    match &notation {
        Some(n) => {
            let _ = writeln!(md, "**{n}**\n");
        }
        None => {
            let _ = writeln!(md, "**Incomplete**: {} tracks have no result yet ({}). Run the missing shards (or `--resume`), then `holdfast report` again.\n", incomplete.len(), incomplete.join(", "));
        }
    }
    if nd < 36 {
        let _ = writeln!(
            md,
            "**Reduced analysis**: {nd} directions ({}); the standard asks for every 10°.\n",
            plan.directions_deg
                .iter()
                .map(|d| format!("{d:.0}°"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(md, "Plan: vessel `{}`, plant `{}`, controller parameters `{}`; {} directions, Beaufort rows 1 to {} stepped up until one fails, {} seed(s) × {:.0} s per row, first {:.0} s left out (the vessel starts at rest with the environment on); LF filter: 2nd-order Butterworth low-pass at {} Hz on the north, east and heading errors; pass: LF offset < {POSITION_LIMIT_M} m and |LF heading error| < {HEADING_LIMIT_DEG}° throughout the rest. Waves: long-crested Pierson-Moskowitz (the plant has no spreading yet) with slowly varying drift; wind with NPD gusts; current constant. {}",
        plan.vessel_file.display(), plan.plant_file.display(), plan.controller_params.display(), nd, plan.max_number, plan.seeds, plan.duration_s, plan.transient_s, plan.lf_cutoff_hz,
        match plan.failure_at_s { Some(t) => format!("Failures strike at {t:.0} s; the controller deselects the lost thrusters when the feedback reports them (its next cycle)."), None => "Failures are present from the start (the lost thrusters deselected).".into() });
    let cost = level3_cost(out);
    if cost.runs_made > 0 {
        let per_sim_hour = cost.cpu_s / (cost.simulated_s / 3600.0).max(1e-9);
        let full_runs = 36.0 * f64::from(HIGHEST_NUMBER) * 3.0 * plan.cases.len() as f64;
        let _ = writeln!(md, "\nCost: {} runs made, {:.0} s wall time, {:.2} CPU-hours for {:.1} simulated hours ({:.0} CPU-s per simulated hour). The full Level 3 of these cases (36 directions × at most 11 rows × 3 seeds × 3 h) is at most {:.0} runs, {:.1} CPU-hours at that rate; stepping up stops at the first failing row, so it is less.",
            cost.runs_made, cost.wall_time_s, cost.cpu_s / 3600.0, cost.simulated_s / 3600.0, per_sim_hour, full_runs, full_runs * 3.0 * per_sim_hour / 3600.0);
    }
    let mut series: Vec<(String, Vec<f64>)> = plan
        .cases
        .iter()
        .zip(&numbers)
        .map(|(c, n)| (c.clone(), n.iter().map(|v| f64::from(*v)).collect()))
        .collect();
    if let Some(w) = &wcsf {
        series.push((
            "combined WCSF".into(),
            w.iter().map(|v| f64::from(*v)).collect(),
        ));
    }
    let winds: Vec<(String, Vec<f64>)> = series
        .iter()
        .map(|(l, v)| {
            (
                l.clone(),
                v.iter()
                    .map(|n| SeaState::of_number(*n as u8).wind_m_s)
                    .collect(),
            )
        })
        .collect();
    shared_types::files::write_atomically(
        out.join("level3_numbers.svg"),
        polar_series(
            "Level 3: DP capability number (environment from, 0° = bow)",
            "",
            &plan.directions_deg,
            &series,
        ),
    )?;
    shared_types::files::write_atomically(
        out.join("level3_wind.svg"),
        polar_series(
            "Level 3: wind speed of the number (environment from, 0° = bow)",
            "m/s",
            &plan.directions_deg,
            &winds,
        ),
    )?;
    md += "\n![numbers](level3_numbers.svg) ![wind](level3_wind.svg)\n\nThe wind plot gives Table 2-1's wind of each number (no bisection between rows in Level 3).\n\n";
    md += "| case | from | number | LF offset mean / std / max (m) | LF heading mean / std / max abs (°) | thrust utilisation mean / max | runs |";
    if plan.failure_at_s.is_some() {
        md += " max offset after the failure (m) | time to recover (s) |";
    }
    md += "\n|---|---|---|---|---|---|---|";
    if plan.failure_at_s.is_some() {
        md += "---|---|";
    }
    md += "\n";
    for t in &tracks {
        let runs: usize = t.rows.iter().map(|r| r.len()).sum();
        let stats = match t.at_limit() {
            Some(v) => {
                let k = v.len() as f64;
                let mean = |f: &dyn Fn(&crate::time_domain::RunVerdict) -> f64| {
                    v.iter().map(f).sum::<f64>() / k
                };
                let max = |f: &dyn Fn(&crate::time_domain::RunVerdict) -> f64| {
                    v.iter().map(f).fold(f64::MIN, f64::max)
                };
                format!(
                    "{:.2} / {:.2} / {:.2} | {:.2} / {:.2} / {:.2} | {:.0} % / {:.0} % |",
                    mean(&|r| r.mean_offset_m),
                    mean(&|r| r.std_offset_m),
                    max(&|r| r.max_offset_m),
                    mean(&|r| r.mean_heading_deg),
                    mean(&|r| r.std_heading_deg),
                    max(&|r| r.max_abs_heading_deg),
                    100.0 * mean(&|r| r.mean_thrust_utilisation),
                    100.0 * max(&|r| r.max_thrust_utilisation)
                )
            }
            None => "n/a | n/a | n/a |".into(),
        };
        let _ = write!(
            md,
            "| {} | {:.0}° | {} | {stats} {runs} |",
            t.case,
            t.direction_deg,
            t.number
                .map(|n| n.to_string())
                .unwrap_or_else(|| "incomplete".into())
        );
        if plan.failure_at_s.is_some() {
            let v = t
                .at_limit()
                .or_else(|| t.rows.first().map(|r| r.as_slice()));
            let after = v.map(|v| {
                v.iter()
                    .filter_map(|r| r.max_offset_after_failure_m)
                    .fold(0.0, f64::max)
            });
            let rec = v.map(|v| v.iter().map(|r| r.recovery_s).collect::<Option<Vec<f64>>>());
            let _ = write!(
                md,
                " {} | {} |",
                after
                    .map(|a| format!("{a:.2}"))
                    .unwrap_or_else(|| "n/a".into()),
                match rec {
                    Some(Some(r)) => format!("{:.0}", r.iter().cloned().fold(0.0, f64::max)),
                    Some(None) => "not recovered".into(),
                    None => "n/a".into(),
                }
            );
        }
        md += "\n";
    }
    md += "\nStatistics at the limiting condition (the number's row), over its seeds: means of the per-run mean and standard deviation, the largest maximum.\n";
    shared_types::files::write_atomically(out.join("capability.md"), md)?;
    shared_types::files::write_atomically(
        out.join("capability.json"),
        serde_json::to_string_pretty(&Level3Json {
            plan: &plan,
            notation,
            tracks: &tracks,
        })?,
    )?;
    Ok(notation)
}
