//! Many scenarios in-process across cores, and the report, which is computed from the
//! recordings alone (plus the vessel file for thruster ratings).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context;
use shared_types::config::VesselConfig;

use crate::metrics::{self, meets_allocation_criterion, RunMetrics};
use crate::runner::{self, Models};
use crate::scenario::{Scenario, Variant};
use crate::settings::RunSettings;
use crate::shard::Shard;
use crate::svg;
use controller::params::ControllerParams;
use recorder::Recording;

/// Recording file of the run towards `direction_deg`.
pub fn recording_name(direction_deg: f64) -> String {
    format!("towards_{:05.1}.mcap", direction_deg)
}

fn direction_of(file: &Path) -> Option<f64> {
    file.file_name()?
        .to_str()?
        .strip_prefix("towards_")?
        .strip_suffix(".mcap")?
        .parse()
        .ok()
}

/// Runs `scenario` towards every direction for every variant on `threads` threads;
/// recordings go to `out/recordings/<variant folder>/`. Only the runs of `shard` are made, and
/// a run whose recording is already there (complete: recordings get their name when finished)
/// is skipped, so an interrupted campaign resumes. Prints progress. Returns the wall time.
#[allow(clippy::too_many_arguments)]
pub fn run_sweep(
    models: &Models,
    variants: &[(Variant, ControllerParams)],
    scenario: &Scenario,
    directions: &[f64],
    out: &Path,
    threads: usize,
    shard: Shard,
    digests: Option<&Digests>,
) -> anyhow::Result<f64> {
    let mut runs = Vec::new();
    let mut position = 0;
    for (v, params) in variants {
        let dir = out.join("recordings").join(&v.folder);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        if !v.folder.is_empty() {
            shared_types::files::write_atomically(dir.join(VARIANT_NAME_FILE), &v.name)?;
        }
        for d in directions {
            let file = dir.join(recording_name(*d));
            if shard.takes(position) && !(file.exists() && reads_back(&file, digests)) {
                runs.push(SweepRun {
                    variant: v.name.clone(),
                    params,
                    scenario: scenario.towards(*d),
                    recording: file,
                });
            }
            position += 1;
        }
    }
    run_all(models, &runs, threads, digests)
}

/// Whether the complete recording `file`, made by an earlier run of this campaign, is kept:
/// it reads back whole (every chunk and message decodes; it is then digested for the report).
/// One that does not (a crash or a second writer corrupted it) is moved aside as
/// `<file>.corrupt` and made again; one that cannot be moved aside is kept, never overwritten,
/// and the report names it when it reads it.
fn reads_back(file: &Path, digests: Option<&Digests>) -> bool {
    let outcome = Recording::read(file)
        .map_err(anyhow::Error::from)
        .and_then(|r| match digests {
            Some(d) => d.add(file, r),
            None => Ok(()),
        });
    let Err(e) = outcome else {
        return true;
    };
    let mut aside = file.as_os_str().to_os_string();
    aside.push(".corrupt");
    match std::fs::rename(file, &aside) {
        Ok(()) => {
            println!(
                "[campaign] {} does not read back ({e:#}): kept as {}, made again",
                file.display(),
                Path::new(&aside).display()
            );
            false
        }
        Err(m) => {
            println!(
                "[campaign] {} does not read back ({e:#}) and cannot be moved aside ({m})",
                file.display()
            );
            true
        }
    }
}

/// One run of a sweep: a variant's parameters, the scenario as this run sees it (turned to its
/// direction, its sea's seeds), and the recording it makes.
pub struct SweepRun<'a> {
    /// The variant's name (in progress and error messages).
    pub variant: String,
    pub params: &'a ControllerParams,
    pub scenario: Scenario,
    pub recording: PathBuf,
}

/// Makes `runs` in-process on `threads` threads (each takes the next run not yet taken), printing
/// progress. Every run is made even when some fail; the error lists those that failed. With
/// `digests`, each run's digest is made from what it recorded while it is in memory. Returns
/// the wall time.
pub fn run_all(
    models: &Models,
    runs: &[SweepRun<'_>],
    threads: usize,
    digests: Option<&Digests>,
) -> anyhow::Result<f64> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let errors = Mutex::new(Vec::new());
    let start = Instant::now();
    let n = runs.len();
    std::thread::scope(|s| {
        for _ in 0..threads.max(1).min(n.max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= n {
                    break;
                }
                let run = &runs[k];
                let made = match digests {
                    Some(d) => runner::run_kept(models, run.params, &run.scenario, &run.recording)
                        .and_then(|r| d.add(&run.recording, r)),
                    None => runner::run_with(models, run.params, &run.scenario, &run.recording)
                        .map(|_| ()),
                };
                if let Err(e) = made {
                    errors
                        .lock()
                        .expect("errors")
                        .push(format!("{} ({}): {e:#}", run.scenario.name, run.variant));
                }
                let finished = done.fetch_add(1, Ordering::SeqCst) + 1;
                let bar = "#".repeat(finished * 30 / n) + &"-".repeat(30 - finished * 30 / n);
                println!(
                    "[{bar}] {finished}/{n} runs, {:.1} s",
                    start.elapsed().as_secs_f64()
                );
            });
        }
    });
    let errors = errors.into_inner().expect("errors");
    if !errors.is_empty() {
        anyhow::bail!("{} runs failed:\n{}", errors.len(), errors.join("\n"));
    }
    Ok(start.elapsed().as_secs_f64())
}

/// What `holdfast report` needs to remake a campaign's report as the campaign made it, kept
/// in its output folder (`report-settings.toml`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSettings {
    pub title: String,
    pub transient_s: f64,
}

impl ReportSettings {
    const FILE: &'static str = "report-settings.toml";

    pub fn save(&self, out: &Path) -> anyhow::Result<()> {
        let file = out.join(Self::FILE);
        shared_types::files::write_atomically(&file, toml::to_string(self)?)
            .with_context(|| format!("writing {}", file.display()))
    }

    /// The folder's settings, None for a folder without them (made before they were kept).
    pub fn load(out: &Path) -> anyhow::Result<Option<Self>> {
        let file = out.join(Self::FILE);
        match std::fs::read_to_string(&file) {
            Ok(text) => Ok(Some(
                toml::from_str(&text).with_context(|| format!("reading {}", file.display()))?,
            )),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("reading {}", file.display())),
        }
    }
}

/// File in a variant's recording folder that holds the variant's name.
pub const VARIANT_NAME_FILE: &str = "variant.txt";

/// CRC-32 (IEEE) of a file's bytes, as 8 hex digits: two runs are identical iff these match
/// (to the odds of a collision).
pub fn checksum(file: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    Ok(format!("{:08x}", crc32fast::hash(&bytes)))
}

/// What a report takes from one recording: its checksum, settings and metrics, whether it is a
/// manoeuvre (several setpoints: the report plots it), and the recording itself where the
/// report plots its time histories towards 45°. Manoeuvre recordings are not kept (a campaign
/// of many would not fit in memory): the report reads those it plots.
pub struct RunDigest {
    pub checksum: String,
    pub settings: RunSettings,
    pub metrics: RunMetrics,
    pub manoeuvre: bool,
    pub plotted: Option<Recording>,
}

/// Run digests by recording file: those of the runs made in this process come from what the
/// run recorded while it was in memory, the others from reading their file. A report made
/// either way is the same (the recorder keeps exactly what reading the file gives back).
pub struct Digests {
    transient_s: f64,
    ratings_n: Vec<f64>,
    keep_plotted: bool,
    made: Mutex<HashMap<PathBuf, RunDigest>>,
}

impl Digests {
    /// Digests with metrics after `transient_s`; with `keep_plotted`, the recordings a campaign
    /// report plots are kept (others are dropped once digested).
    pub fn new(vessel: &VesselConfig, transient_s: f64, keep_plotted: bool) -> Self {
        Self {
            transient_s,
            ratings_n: vessel.thrusters.iter().map(|t| t.max_thrust_n).collect(),
            keep_plotted,
            made: Mutex::new(HashMap::new()),
        }
    }

    fn digest(&self, file: &Path, r: Recording) -> anyhow::Result<RunDigest> {
        let plotted =
            self.keep_plotted && direction_of(file).is_some_and(|d| (d - 45.0).abs() < 1e-9);
        Ok(RunDigest {
            checksum: checksum(file)?,
            settings: RunSettings::of(&r),
            metrics: metrics::compute(&r, self.transient_s, &self.ratings_n),
            manoeuvre: r.setpoints.len() >= 2,
            plotted: plotted.then_some(r),
        })
    }

    /// Digests a run just made from what it recorded (`file` is its finished recording).
    pub fn add(&self, file: &Path, recorded: Recording) -> anyhow::Result<()> {
        let d = self.digest(file, recorded)?;
        self.made
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(file.to_path_buf(), d);
        Ok(())
    }

    /// Digests made with their runs and not taken yet.
    pub fn len(&self) -> usize {
        self.made.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The digest of `file`: the one made with its run, else from reading the file.
    pub fn take(&self, file: &Path) -> anyhow::Result<RunDigest> {
        let made = self
            .made
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(file);
        match made {
            Some(d) => Ok(d),
            None => {
                let r = Recording::read(file)?;
                self.digest(file, r)
            }
        }
    }
}

/// One run's metrics with its direction.
#[derive(Debug, serde::Serialize)]
pub struct DirectionMetrics {
    pub direction_deg: f64,
    /// CRC-32 of the recording.
    pub checksum: String,
    #[serde(flatten)]
    pub metrics: RunMetrics,
}

/// One variant's results, as the report computed them from its recordings.
#[derive(Debug, serde::Serialize)]
pub struct VariantReport {
    pub name: String,
    /// Folder under `recordings/` (empty for a campaign without variants).
    pub folder: String,
    pub directions: Vec<DirectionMetrics>,
    pub manoeuvre: Option<metrics::ManoeuvreMetrics>,
    /// The runs' settings, as the variant's first recording states them.
    pub settings: RunSettings,
}

impl VariantReport {
    /// Worst share of samples within the allocation criterion over the directions.
    pub fn worst_within(&self) -> f64 {
        self.directions
            .iter()
            .map(|r| r.metrics.allocation_within_criterion)
            .fold(1.0, f64::min)
    }

    fn max_of(&self, f: impl Fn(&RunMetrics) -> f64) -> f64 {
        self.directions
            .iter()
            .map(|r| f(&r.metrics))
            .fold(0.0, f64::max)
    }
}

/// The variant folders of `recordings` (name, folder), in campaign order; one unnamed variant
/// when the recordings lie in `recordings` itself.
fn variant_folders(recordings: &Path, title: &str) -> anyhow::Result<Vec<(String, String)>> {
    let entries: Vec<PathBuf> = std::fs::read_dir(recordings)
        .with_context(|| format!("reading {}", recordings.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    if entries.iter().any(|p| direction_of(p).is_some()) {
        return Ok(vec![(title.to_string(), String::new())]);
    }
    let mut folders: Vec<(String, String)> = entries
        .iter()
        .filter(|p| p.is_dir())
        .filter_map(|p| {
            let folder = p.file_name()?.to_str()?.to_string();
            let name = std::fs::read_to_string(p.join(VARIANT_NAME_FILE))
                .map(|s| s.trim().to_string())
                .unwrap_or_else(|_| folder.clone());
            Some((name, folder))
        })
        .collect();
    folders.sort_by(|a, b| a.1.cmp(&b.1));
    Ok(folders)
}

/// Reads every `out/recordings/[variant/]towards_*.mcap`, computes metrics, writes `report.md`,
/// `metrics.json` and the SVG plots into `out` (a variant's into `out/<variant>/`). Returns the
/// metrics per variant.
///
/// `digests`: those of the runs just made (with this `transient_s`); without, every recording
/// is read.
pub fn report(
    out: &Path,
    vessel_file: &Path,
    transient_s: f64,
    title: &str,
    wall_time_s: Option<f64>,
    digests: Option<&Digests>,
) -> anyhow::Result<Vec<VariantReport>> {
    let vessel = VesselConfig::load(vessel_file)?;
    let read_all = Digests::new(&vessel, transient_s, true);
    let digests = digests.unwrap_or(&read_all);
    let recordings = out.join("recordings");
    let folders = variant_folders(&recordings, title)?;
    if folders.is_empty() {
        anyhow::bail!("no recordings towards_*.mcap in {}", recordings.display());
    }
    let several = folders.len() > 1 || !folders[0].1.is_empty();
    let mut sections = Vec::new();
    let mut variants = Vec::new();
    for (name, folder) in &folders {
        let plots = out.join(folder);
        std::fs::create_dir_all(&plots)?;
        let link = if folder.is_empty() {
            String::new()
        } else {
            format!("{folder}/")
        };
        let (md, v) = variant_section(
            &plots,
            &recordings.join(folder),
            &link,
            &vessel,
            transient_s,
            digests,
            (name, folder),
            several,
        )?;
        sections.push(md);
        variants.push(v);
    }
    shared_types::files::write_atomically(
        out.join("metrics.json"),
        serde_json::to_string_pretty(&variants)?,
    )?;
    let mut md = format!("# {title}\n\nGenerated by `holdfast report` from the MCAP recordings in `recordings/` alone.\n");
    let first = &variants[0].settings;
    let _ = writeln!(md, "{}", first.scenario_line(transient_s));
    if !several {
        let _ = writeln!(
            md,
            "\nEstimator `{}`, allocator `{}` (every parameter in force is attached to each recording as `parameters.toml`).",
            first.estimator, first.allocator
        );
    }
    if let Some(w) = wall_time_s {
        let runs: usize = variants.iter().map(|v| v.directions.len()).sum();
        let _ = writeln!(md, "\nCampaign wall time: {w:.1} s for {runs} runs.");
    }
    if several {
        // A box's setpoint steps 50 m at a time: the distance to it is then no offset.
        let offset = if variants.iter().any(|v| v.manoeuvre.is_some()) {
            "max distance to setpoint, its steps included (m) | p95 distance to setpoint (m) | max heading to setpoint (°)"
        } else {
            "max offset (m) | p95 offset (m) | max heading (°)"
        };
        md += &format!("\n## Variants side by side\n\nWithin criterion: share of samples meeting the allocation criterion after the transient (worst / mean direction). Thrust change: mean |Δu|/h of the busiest thruster, worst direction. Power: mean Σ|u|^1.5 (kN^1.5), mean over directions.\n\n| variant | estimator / allocator | within criterion worst / mean | {offset} | thrust change (kN/s) | power Σ\\|u\\|^1.5 | box: travelling / switches / heading |\n|---|---|---|---|---|---|---|---|---|\n");
        for v in &variants {
            let n = v.directions.len().max(1) as f64;
            let mean_within: f64 = v
                .directions
                .iter()
                .map(|r| r.metrics.allocation_within_criterion)
                .sum::<f64>()
                / n;
            let power: f64 = v
                .directions
                .iter()
                .map(|r| r.metrics.mean_power_measure)
                .sum::<f64>()
                / n;
            let change = v.max_of(RunMetrics::busiest_thrust_change_kn_per_s);
            let boxm = v
                .manoeuvre
                .as_ref()
                .map(|b| {
                    format!(
                        "{:.2} m / {:.2} m / {:.2}°",
                        b.max_error_while_travelling_m,
                        b.max_error_at_switches_m,
                        b.max_heading_error_deg
                    )
                })
                .unwrap_or_else(|| "–".into());
            let _ = writeln!(
                md,
                "| {} | {} / {} | {:.1} % / {:.1} % | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} | {} |",
                v.name,
                v.settings.estimator,
                v.settings.allocator,
                100.0 * v.worst_within(),
                100.0 * mean_within,
                v.max_of(|m| m.max_position_offset_m),
                v.max_of(|m| m.p95_position_offset_m),
                v.max_of(|m| m.max_heading_offset_deg),
                change,
                power,
                boxm
            );
        }
    }
    for s in sections {
        md += &s;
    }
    let _ = writeln!(md, "\nCriterion per sample: max(|e_X|, |e_Y|) ≤ 5 % of the demanded horizontal force, |e_N| ≤ 10 % of the demanded moment (floors 10 kN, 500 kN·m). Checksum: CRC-32 of the recording file — a rerun with the same inputs gives the same value.");
    shared_types::files::write_atomically(out.join("report.md"), md)?;
    Ok(variants)
}

/// One variant's Markdown section, plots (into `plot_dir`, linked as `link` + file) and metrics.
#[allow(clippy::too_many_arguments)]
fn variant_section(
    plot_dir: &Path,
    recordings: &Path,
    link: &str,
    vessel: &VesselConfig,
    transient_s: f64,
    digests: &Digests,
    (name, folder): (&str, &str),
    several: bool,
) -> anyhow::Result<(String, VariantReport)> {
    let ratings: Vec<f64> = vessel.thrusters.iter().map(|t| t.max_thrust_n).collect();
    let mut files: Vec<(f64, PathBuf)> = std::fs::read_dir(recordings)
        .with_context(|| format!("reading {}", recordings.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| direction_of(&p).map(|d| (d, p)))
        .collect();
    files.sort_by(|a, b| a.0.total_cmp(&b.0));
    if files.is_empty() {
        anyhow::bail!("no recordings towards_*.mcap in {}", recordings.display());
    }
    let h2 = if several { "###" } else { "##" };
    let mut rows = Vec::new();
    let mut at45: Option<Recording> = None;
    let mut manoeuvre = None;
    let mut settings = None;
    // Each recording is digested once (from memory for the runs just made): metrics, and the
    // plots of those it keeps.
    for (d, f) in &files {
        let digest = digests.take(f)?;
        settings.get_or_insert(digest.settings);
        if digest.manoeuvre {
            let read;
            let r = match &digest.plotted {
                Some(r) => r,
                None => {
                    read = Recording::read(f)?;
                    &read
                }
            };
            manoeuvre = Some(manoeuvre_section(plot_dir, link, h2, *d, r)?);
        }
        rows.push(DirectionMetrics {
            direction_deg: *d,
            checksum: digest.checksum,
            metrics: digest.metrics,
        });
        if (*d - 45.0).abs() < 1e-9 {
            at45 = digest.plotted;
        }
    }
    let dirs: Vec<f64> = rows.iter().map(|r| r.direction_deg).collect();
    let plots = [
        (
            "max_offset.svg",
            if manoeuvre.is_some() {
                "Maximum distance to the setpoint, its steps included"
            } else {
                "Maximum position offset"
            },
            "m",
            rows.iter()
                .map(|r| r.metrics.max_position_offset_m)
                .collect::<Vec<_>>(),
        ),
        (
            "max_heading.svg",
            if manoeuvre.is_some() {
                "Maximum heading to the setpoint"
            } else {
                "Maximum heading offset"
            },
            "°",
            rows.iter()
                .map(|r| r.metrics.max_heading_offset_deg)
                .collect(),
        ),
        (
            "mean_x.svg",
            "Mean thrust X",
            "kN",
            rows.iter().map(|r| r.metrics.mean_thrust_x_kn).collect(),
        ),
        (
            "mean_y.svg",
            "Mean thrust Y",
            "kN",
            rows.iter().map(|r| r.metrics.mean_thrust_y_kn).collect(),
        ),
        (
            "mean_n.svg",
            "Mean moment N",
            "kN·m",
            rows.iter().map(|r| r.metrics.mean_moment_n_knm).collect(),
        ),
    ];
    for (file, t, unit, v) in &plots {
        shared_types::files::write_atomically(
            plot_dir.join(file),
            svg::polar_plot(t, unit, &dirs, v),
        )?;
    }
    let mut md = if several {
        format!("\n## Variant: {name}\n\nRecordings in `recordings/{folder}/`.\n")
    } else {
        String::new()
    };
    // A box's setpoint steps 50 m at a time: the distance to it is then no offset (its own
    // section below gives the tracking errors).
    let offset = if manoeuvre.is_some() {
        "max distance to setpoint, its steps included (m) | p95 distance to setpoint (m) | max heading to setpoint (°)"
    } else {
        "max offset (m) | p95 offset (m) | max heading (°)"
    };
    let _ = write!(md, "\n{h2} Per direction (environment going towards)\n\n| direction | {offset} | mean X (kN) | mean Y (kN) | mean N (kN·m) | within allocation criterion | utilisation T1..Tn | thrust change T1..Tn (kN/s) | power Σ\\|u\\|^1.5 | sequence gaps | checksum |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &rows {
        let m = &r.metrics;
        let util: Vec<String> = m
            .thruster_utilisation
            .iter()
            .map(|u| format!("{:.0} %", 100.0 * u))
            .collect();
        let change: Vec<String> = m
            .thrust_change_kn_per_s
            .iter()
            .map(|u| format!("{u:.2}"))
            .collect();
        let _ = writeln!(
            md,
            "| {:.0}° | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {:.0} | {:.1} % | {} | {} | {:.0} | {} | `{}` |",
            r.direction_deg,
            m.max_position_offset_m,
            m.p95_position_offset_m,
            m.max_heading_offset_deg,
            m.mean_thrust_x_kn,
            m.mean_thrust_y_kn,
            m.mean_moment_n_knm,
            100.0 * m.allocation_within_criterion,
            util.join(" / "),
            change.join(" / "),
            m.mean_power_measure,
            m.sequence_gaps,
            r.checksum
        );
    }
    let _ = write!(md, "\n{h2} Capability plots\n\n![{}]({link}max_offset.svg) ![max heading]({link}max_heading.svg)", if manoeuvre.is_some() { "max distance to setpoint" } else { "max offset" });
    let _ = write!(
        md,
        "\n\n![mean X]({link}mean_x.svg) ![mean Y]({link}mean_y.svg) ![mean N]({link}mean_n.svg)\n"
    );
    if let Some(r) = &at45 {
        let pct = |k: usize| -> Vec<(f64, f64)> {
            r.telemetry
                .iter()
                .map(|t| {
                    let d = t.tau_demanded[k];
                    let floor = if k == 2 { 500e3 } else { 10e3 };
                    (
                        t.header.vessel_time_s,
                        100.0 * (d - t.tau_achieved[k]) / d.abs().max(floor),
                    )
                })
                .collect()
        };
        shared_types::files::write_atomically(
            plot_dir.join("allocation_error_45.svg"),
            svg::line_plot(
                "Allocation error, towards 45°",
                "vessel time (s)",
                "error (% of demand)",
                &[
                    ("X".into(), pct(0)),
                    ("Y".into(), pct(1)),
                    ("N".into(), pct(2)),
                ],
            ),
        )?;
        let thrust: Vec<(String, Vec<(f64, f64)>)> = (0..ratings.len())
            .map(|i| {
                (
                    vessel.thrusters[i].name.clone(),
                    r.commands
                        .iter()
                        .map(|c| (c.header.vessel_time_s, c.thrust_n[i] / 1e3))
                        .collect(),
                )
            })
            .collect();
        shared_types::files::write_atomically(
            plot_dir.join("thrust_45.svg"),
            svg::line_plot("Thrust, towards 45°", "vessel time (s)", "kN", &thrust),
        )?;
        let az: Vec<(String, Vec<(f64, f64)>)> = (0..ratings.len())
            .filter(|i| vessel.thrusters[*i].is_rotatable())
            .map(|i| {
                (
                    vessel.thrusters[i].name.clone(),
                    unwrapped_deg(
                        r.commands
                            .iter()
                            .map(|c| (c.header.vessel_time_s, c.azimuth_rad[i].to_degrees())),
                    ),
                )
            })
            .collect();
        shared_types::files::write_atomically(
            plot_dir.join("azimuth_45.svg"),
            svg::line_plot("Azimuth, towards 45°", "vessel time (s)", "deg", &az),
        )?;
        let within = r
            .telemetry
            .iter()
            .filter(|t| {
                t.header.vessel_time_s >= transient_s
                    && meets_allocation_criterion(t.tau_demanded, t.tau_achieved)
            })
            .count();
        let total = r
            .telemetry
            .iter()
            .filter(|t| t.header.vessel_time_s >= transient_s)
            .count()
            .max(1);
        let _ = writeln!(md, "\n{h2} Time histories towards 45°\n\n![allocation error]({link}allocation_error_45.svg)\n\n![thrust]({link}thrust_45.svg)\n\n![azimuth]({link}azimuth_45.svg)\n\nWithin the allocation criterion after the transient: {:.1} % of samples.", 100.0 * within as f64 / total as f64);
    }
    let manoeuvre_row = manoeuvre.as_ref().map(|(_, m)| m);
    if let Some((section, _)) = &manoeuvre {
        md += section;
    }
    let worst = rows
        .iter()
        .map(|r| r.metrics.allocation_within_criterion)
        .fold(1.0f64, f64::min);
    let _ = writeln!(
        md,
        "\n{h2} Beside the paper\n\n| result | Hu et al. | Holdfast |\n|---|---|---|\n| thrust allocation error | within 5 % (X, Y), 10 % (N) at 45° | {:.1} % of samples within that, worst direction |",
        100.0 * worst
    );
    // Station keeping's offsets; a box is judged by its tracking rows instead.
    if manoeuvre_row.is_none() {
        let _ = writeln!(
        md,
        "| largest position offset | lateral environment worst | {:.2} m (worst direction {:.0}°) |\n| largest heading offset | oblique environment worst | {:.2}° (worst direction {:.0}°) |",
        rows.iter().map(|r| r.metrics.max_position_offset_m).fold(0.0, f64::max),
        rows.iter().max_by(|a, b| a.metrics.max_position_offset_m.total_cmp(&b.metrics.max_position_offset_m)).map(|r| r.direction_deg).unwrap_or(0.0),
        rows.iter().map(|r| r.metrics.max_heading_offset_deg).fold(0.0, f64::max),
        rows.iter().max_by(|a, b| a.metrics.max_heading_offset_deg.total_cmp(&b.metrics.max_heading_offset_deg)).map(|r| r.direction_deg).unwrap_or(0.0)
        );
    }
    if let Some(m) = manoeuvre_row {
        let _ = writeln!(md, "| box: position error while travelling | < 1 m | {:.2} m |\n| box: position error at switches | about 5–10 m | {:.2} m |\n| box: heading error | < 5° | {:.2}° |", m.max_error_while_travelling_m, m.max_error_at_switches_m, m.max_heading_error_deg);
    }
    let manoeuvre = manoeuvre.map(|(_, m)| m);
    Ok((
        md,
        VariantReport {
            name: name.to_string(),
            folder: folder.to_string(),
            directions: rows,
            manoeuvre,
            settings: settings.expect("at least one recording (checked above)"),
        },
    ))
}

/// An angle history in degrees with its ±360° jumps taken out, so a thruster turning through
/// ±180° plots as one continuous turn instead of a vertical line across the plot.
fn unwrapped_deg(samples: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (t, a) in samples {
        let v = match out.last() {
            Some(&(_, prev)) if a.is_finite() && prev.is_finite() => {
                prev + (a - prev + 180.0).rem_euclid(360.0) - 180.0
            }
            _ => a,
        };
        out.push((t, v));
    }
    out
}

/// Plots and the Markdown section of a manoeuvre recording (one with several setpoints).
fn manoeuvre_section(
    out: &Path,
    link: &str,
    h2: &str,
    d: f64,
    r: &Recording,
) -> anyhow::Result<(String, metrics::ManoeuvreMetrics)> {
    let mut section = String::new();
    let m = metrics::manoeuvre(r, 120.0);
    let path: Vec<(f64, f64)> = r.states.iter().map(|s| (s.eta[1], s.eta[0])).collect();
    let reference: Vec<(f64, f64)> = r
        .telemetry
        .iter()
        .map(|t| (t.eta_desired[1], t.eta_desired[0]))
        .collect();
    shared_types::files::write_atomically(
        out.join(format!("trajectory_{d:05.1}.svg")),
        svg::line_plot(
            "Trajectory (north up)",
            "east (m)",
            "north (m)",
            &[("vessel".into(), path), ("reference".into(), reference)],
        ),
    )?;
    let err: Vec<(f64, f64)> = r
        .telemetry_with_states()
        .map(|(t, s)| {
            (
                t.header.vessel_time_s,
                (s.eta[0] - t.eta_desired[0]).hypot(s.eta[1] - t.eta_desired[1]),
            )
        })
        .collect();
    let herr: Vec<(f64, f64)> = r
        .telemetry_with_states()
        .map(|(t, s)| {
            (
                t.header.vessel_time_s,
                shared_types::frames::angle_difference(s.eta[5], t.eta_desired[2]).to_degrees(),
            )
        })
        .collect();
    shared_types::files::write_atomically(
        out.join(format!("manoeuvre_errors_{d:05.1}.svg")),
        svg::line_plot(
            "Error against the reference",
            "vessel time (s)",
            "m / deg",
            &[("position (m)".into(), err), ("heading (deg)".into(), herr)],
        ),
    )?;
    let _ = writeln!(
            section,
            "\n{h2} Manoeuvre (recording towards {d:.0}°)\n\n![trajectory]({link}trajectory_{d:05.1}.svg)\n\n![errors]({link}manoeuvre_errors_{d:05.1}.svg)\n\nPosition error against the reference: {:.2} m at most while travelling, {:.2} m at most in the 120 s after a switch; heading error {:.2}° at most.",
            m.max_error_while_travelling_m, m.max_error_at_switches_m, m.max_heading_error_deg
        );
    Ok((section, m))
}

#[cfg(test)]
mod tests {
    #[test]
    fn azimuths_turning_through_180_degrees_plot_as_one_turn() {
        let wrapped = [170.0, 179.0, -179.0, -170.0, 170.0, 10.0];
        let u = super::unwrapped_deg(wrapped.iter().enumerate().map(|(i, a)| (i as f64, *a)));
        let got: Vec<f64> = u.iter().map(|p| p.1).collect();
        assert_eq!(got, [170.0, 179.0, 181.0, 190.0, 170.0, 10.0]);
        // A NaN sample stays NaN and does not shift what follows.
        let u = super::unwrapped_deg([(0.0, 10.0), (1.0, f64::NAN), (2.0, -10.0)].into_iter());
        assert!(u[1].1.is_nan());
        assert_eq!(u[2].1, -10.0);
    }
}
