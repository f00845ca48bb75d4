//! Controllers side by side (`holdfast compare`): one campaign's directions run with each of
//! several controller choices over the same wave-and-gust realisations (seeds), and a report
//! that puts them beside each other per direction, per seed, and over the seeds — so that a
//! difference between two algorithms can be told from one sea's luck.
//!
//! A controller choice is `[LABEL=]SPEC`; SPEC is a parameter file (`*.toml`, in place of the
//! campaign's, as a variant's `controller_params`), overrides `name=value,…` on top of the
//! campaign's parameters, or the name of a motion controller (`algorithm.motion_controller`).
//! Every run's parameters are: the bundled defaults, the file, the scenario's own `[controller]`
//! overrides, then the choice's overrides. Every choice is checked before any run starts.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::Context;
use controller::params::ControllerParams;
use shared_types::config::{ConfigError, VesselConfig};

use crate::campaign::{
    recording_name, run_all, Digests, DirectionMetrics, SweepRun, VARIANT_NAME_FILE,
};
use crate::metrics::RunMetrics;
use crate::runner::{Models, OverrideError};
use crate::scenario::{slug, CampaignFile, Scenario};
use crate::settings::RunSettings;
use crate::svg;

/// The report, in the output folder.
pub const REPORT_FILE: &str = "compare.md";
/// Every controller's max offset per direction, overlaid.
pub const OFFSET_PLOT: &str = "compare_max_offset.svg";
/// Every controller's max heading offset per direction, overlaid.
pub const HEADING_PLOT: &str = "compare_max_heading.svg";

/// The output folder when none is given: `results/compare-<campaign file stem>`.
pub fn default_out(campaign_file: &Path) -> PathBuf {
    let stem = campaign_file
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "campaign".into());
    Path::new("results").join(format!("compare-{stem}"))
}

/// Why a comparison cannot start.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("--controller `{arg}`: {why}")]
    Controller { arg: String, why: String },
    #[error("at least two --controller choices are needed to compare, got {0}")]
    TooFewControllers(usize),
    #[error("--controller `{first}` and --controller `{second}` are both labelled `{label}`: give one its own label (LABEL=SPEC)")]
    DuplicateLabel {
        label: String,
        first: String,
        second: String,
    },
    #[error("--seeds must be at least 1")]
    NoSeeds,
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("the campaign's parameter file: {0}")]
    CampaignParameters(String),
    #[error("scenario `{scenario}`: controller.{error}")]
    ScenarioOverride {
        scenario: String,
        error: OverrideError,
    },
}

/// What a controller choice changes.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerSpec {
    /// A parameter file in place of the campaign's.
    File(PathBuf),
    /// Overrides by name on top of the campaign's parameters: (name, value as written).
    Overrides(Vec<(String, String)>),
    /// A motion controller by name: `algorithm.motion_controller=NAME`.
    MotionController(String),
}

/// One `--controller` argument, parsed (not yet checked against the parameter table).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerChoice {
    pub label: String,
    pub spec: ControllerSpec,
    /// The argument as given.
    pub arg: String,
}

/// `group.name`: what a parameter's name looks like (lowercase, digits, `_`, at least one `.`).
fn looks_like_parameter(s: &str) -> bool {
    s.contains('.')
        && s.split('.').all(|part| {
            !part.is_empty()
                && part
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        })
}

impl FromStr for ControllerChoice {
    type Err = CompareError;

    /// `[LABEL=]SPEC`. The text before the first `=` is the label unless it looks like a
    /// parameter name (`group.name`): then the whole argument is the SPEC, and so the label.
    fn from_str(arg: &str) -> Result<Self, CompareError> {
        let bad = |why: String| CompareError::Controller {
            arg: arg.to_string(),
            why,
        };
        let text = arg.trim();
        if text.is_empty() {
            return Err(bad(
                "empty: expected [LABEL=]SPEC, SPEC a parameter file (*.toml), name=value overrides or a motion controller's name".into(),
            ));
        }
        let (label, spec) = match text.split_once('=') {
            Some((head, rest)) if !looks_like_parameter(head.trim()) => {
                (head.trim().to_string(), rest.trim())
            }
            _ => (text.to_string(), text),
        };
        if label.is_empty() {
            return Err(bad("empty label before `=`".into()));
        }
        if spec.is_empty() {
            return Err(bad(format!("no SPEC after the label `{label}=`")));
        }
        let spec = if spec.ends_with(".toml") {
            ControllerSpec::File(PathBuf::from(spec))
        } else if spec.contains('=') {
            let mut list = Vec::new();
            for item in spec.split(',') {
                match item.split_once('=') {
                    Some((n, v)) if !n.trim().is_empty() && !v.trim().is_empty() => {
                        list.push((n.trim().to_string(), v.trim().to_string()))
                    }
                    _ => {
                        return Err(bad(format!(
                            "`{}`: expected name=value (overrides are separated by commas)",
                            item.trim()
                        )))
                    }
                }
            }
            ControllerSpec::Overrides(list)
        } else if spec.contains(',') || spec.contains(char::is_whitespace) {
            return Err(bad(format!(
                "`{spec}`: expected a parameter file (*.toml), name=value overrides separated by commas, or a motion controller's name"
            )));
        } else {
            ControllerSpec::MotionController(spec.to_string())
        };
        Ok(Self {
            label,
            spec,
            arg: arg.to_string(),
        })
    }
}

/// A value as given on the command line, as a parameter file would write it: a number when it
/// reads as one, else a name.
fn value_of(text: &str) -> toml::Value {
    match text.parse::<f64>() {
        Ok(v) => toml::Value::Float(v),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// One compared controller, checked: its parameters and where its recordings go.
#[derive(Debug, Clone)]
pub struct Contender {
    pub choice: ControllerChoice,
    /// Folder under `recordings/`: `NN-<label slug>`.
    pub folder: String,
    pub params_file: PathBuf,
    /// The choice's own overrides (on top of the file and the scenario's overrides).
    pub overrides: BTreeMap<String, toml::Value>,
    /// Every parameter in force in its runs.
    pub params: ControllerParams,
}

/// A comparison: the campaign's scenario and directions, the controllers, the seeds.
#[derive(Debug, Clone)]
pub struct Compare {
    /// The campaign's name.
    pub title: String,
    pub campaign_file: PathBuf,
    /// The campaign's scenario; its `[controller]` overrides are taken out (they are in every
    /// contender's parameters, under the contender's own).
    pub scenario: Scenario,
    pub scenario_overrides: BTreeMap<String, toml::Value>,
    /// The campaign's parameter file (or its scenario's).
    pub campaign_params_file: PathBuf,
    pub directions: Vec<f64>,
    /// Realisations per (controller, direction); seed k adds k to the waves' and gusts' seeds.
    pub seeds: u32,
    pub controllers: Vec<Contender>,
}

impl Compare {
    /// Loads the campaign and checks every choice (parameter file, names, values), before
    /// anything runs. The campaign's own variants are not used.
    pub fn new(
        campaign_file: &Path,
        models: &Models,
        choices: Vec<ControllerChoice>,
        seeds: u32,
    ) -> Result<Self, CompareError> {
        if seeds == 0 {
            return Err(CompareError::NoSeeds);
        }
        if choices.len() < 2 {
            return Err(CompareError::TooFewControllers(choices.len()));
        }
        for (i, a) in choices.iter().enumerate() {
            if let Some(b) = choices[i + 1..].iter().find(|b| b.label == a.label) {
                return Err(CompareError::DuplicateLabel {
                    label: a.label.clone(),
                    first: a.arg.clone(),
                    second: b.arg.clone(),
                });
            }
        }
        let (mut campaign, mut scenario) = CampaignFile::load(campaign_file)?;
        // The campaign's default parameter file, as a campaign without variants runs it.
        campaign.variants.clear();
        let campaign_params_file = campaign
            .resolved_variants(campaign_file, &scenario)?
            .remove(0)
            .controller_params;
        let scenario_overrides = std::mem::take(&mut scenario.controller);
        let scenario_error = |error| CompareError::ScenarioOverride {
            scenario: scenario.name.clone(),
            error,
        };
        // The campaign's own file and the scenario's overrides first, so that their errors are
        // not blamed on a controller choice.
        let mut campaign_params = models
            .params_from_file(&campaign_params_file)
            .map_err(|e| CompareError::CampaignParameters(format!("{e:#}")))?;
        models
            .apply_overrides(&mut campaign_params, &scenario_overrides)
            .map_err(scenario_error)?;
        let mut controllers = Vec::new();
        for (i, choice) in choices.into_iter().enumerate() {
            let refused = |why: String| CompareError::Controller {
                arg: choice.arg.clone(),
                why,
            };
            let (params_file, overrides) = match &choice.spec {
                ControllerSpec::File(f) => (f.clone(), BTreeMap::new()),
                ControllerSpec::Overrides(list) => (
                    campaign_params_file.clone(),
                    list.iter().map(|(n, v)| (n.clone(), value_of(v))).collect(),
                ),
                ControllerSpec::MotionController(name) => (
                    campaign_params_file.clone(),
                    BTreeMap::from([(
                        "algorithm.motion_controller".to_string(),
                        toml::Value::String(name.clone()),
                    )]),
                ),
            };
            let mut params = match &choice.spec {
                ControllerSpec::File(f) => models
                    .params_from_file(f)
                    .map_err(|e| refused(format!("{e:#}")))?,
                _ => models
                    .params_from_file(&campaign_params_file)
                    .map_err(|e| CompareError::CampaignParameters(format!("{e:#}")))?,
            };
            models
                .apply_overrides(&mut params, &scenario_overrides)
                .map_err(scenario_error)?;
            models
                .apply_overrides(&mut params, &overrides)
                .map_err(|e| match &choice.spec {
                    ControllerSpec::MotionController(name) => refused(format!(
                        "`{name}` is neither a parameter file (*.toml) nor a motion controller: {}",
                        e.why
                    )),
                    _ => refused(e.to_string()),
                })?;
            let s = slug(&choice.label);
            let folder = if s.is_empty() {
                format!("{:02}", i + 1)
            } else {
                format!("{:02}-{s}", i + 1)
            };
            controllers.push(Contender {
                choice,
                folder,
                params_file,
                overrides,
                params,
            });
        }
        Ok(Self {
            title: campaign.name.clone(),
            campaign_file: campaign_file.to_path_buf(),
            directions: campaign.directions(),
            scenario,
            scenario_overrides,
            campaign_params_file,
            seeds,
            controllers,
        })
    }

    /// Digests with this comparison's transient, for [`Self::run`] and [`Self::report`].
    pub fn digests(&self, vessel: &VesselConfig) -> Digests {
        Digests::new(vessel, self.scenario.transient_s, false)
    }

    /// The scenario of seed `seed` (0: the campaign's sea as written) turned to `direction_deg`.
    pub fn scenario_for(&self, seed: u32, direction_deg: f64) -> Scenario {
        let mut s = self.scenario.clone();
        if seed > 0 {
            if let Some(w) = &mut s.environment.waves {
                w.seed = w.seed.wrapping_add(u64::from(seed));
            }
            if let Some(w) = &mut s.environment.wind {
                w.gust_seed = w.gust_seed.wrapping_add(u64::from(seed));
            }
            s.name = format!("{} (seed +{seed})", s.name);
        }
        s.towards(direction_deg)
    }

    /// Does anything in the environment change with the seed?
    pub fn seeds_matter(&self) -> bool {
        let env = &self.scenario.environment;
        env.waves.as_ref().is_some_and(|w| w.hs_m > 0.0)
            || env.wind.as_ref().is_some_and(|w| w.gust.is_some())
    }

    /// `out/recordings/<NN-label>/seed<k>/`.
    pub fn seed_folder(&self, out: &Path, controller: usize, seed: u32) -> PathBuf {
        out.join("recordings")
            .join(&self.controllers[controller].folder)
            .join(format!("seed{seed}"))
    }

    /// The recording of one run.
    pub fn recording(
        &self,
        out: &Path,
        controller: usize,
        seed: u32,
        direction_deg: f64,
    ) -> PathBuf {
        self.seed_folder(out, controller, seed)
            .join(recording_name(direction_deg))
    }

    /// Every run of the comparison, controller by controller, seed by seed, direction by
    /// direction.
    pub fn runs(&self, out: &Path) -> Vec<SweepRun<'_>> {
        let mut runs = Vec::new();
        for (c, contender) in self.controllers.iter().enumerate() {
            for seed in 0..self.seeds {
                for d in &self.directions {
                    runs.push(SweepRun {
                        variant: contender.choice.label.clone(),
                        params: &contender.params,
                        scenario: self.scenario_for(seed, *d),
                        recording: self.recording(out, c, seed, *d),
                    });
                }
            }
        }
        runs
    }

    /// Makes the runs whose recordings are not in `out` yet (complete recordings are kept, so an
    /// interrupted comparison resumes), on `threads` threads through the campaign's sweep
    /// runner. Returns the wall time and the number of runs made.
    /// With `digests` (from [`Self::digests`]), each run is digested while in memory, for
    /// [`Self::report`].
    pub fn run(
        &self,
        models: &Models,
        out: &Path,
        threads: usize,
        digests: Option<&Digests>,
    ) -> anyhow::Result<(f64, usize)> {
        for (c, contender) in self.controllers.iter().enumerate() {
            for seed in 0..self.seeds {
                let dir = self.seed_folder(out, c, seed);
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            let dir = out.join("recordings").join(&contender.folder);
            shared_types::files::write_atomically(
                dir.join(VARIANT_NAME_FILE),
                &contender.choice.label,
            )?;
        }
        let runs: Vec<SweepRun<'_>> = self
            .runs(out)
            .into_iter()
            .filter(|r| !r.recording.exists())
            .collect();
        let wall = run_all(models, &runs, threads, digests)?;
        Ok((wall, runs.len()))
    }

    /// Reads every recording in `out`, computes their metrics (the campaign's), writes
    /// `compare.md` and the two polar overlays into `out`. `made`: the wall time and number of
    /// the runs just made, for the report.
    pub fn report(
        &self,
        out: &Path,
        vessel: &VesselConfig,
        made: Option<(f64, usize)>,
        digests: Option<&Digests>,
    ) -> anyhow::Result<CompareReport> {
        let read_all = self.digests(vessel);
        let digests = digests.unwrap_or(&read_all);
        let mut controllers = Vec::new();
        for (c, contender) in self.controllers.iter().enumerate() {
            let mut seeds = Vec::new();
            let mut settings = None;
            for seed in 0..self.seeds {
                let mut rows = Vec::new();
                for d in &self.directions {
                    let file = self.recording(out, c, seed, *d);
                    let digest = digests
                        .take(&file)
                        .with_context(|| format!("reading {}", file.display()))?;
                    settings.get_or_insert(digest.settings);
                    rows.push(DirectionMetrics {
                        direction_deg: *d,
                        checksum: digest.checksum,
                        metrics: digest.metrics,
                    });
                }
                seeds.push(rows);
            }
            controllers.push(ControllerResult {
                label: contender.choice.label.clone(),
                seeds,
                settings: settings.context("a comparison has at least one direction")?,
            });
        }
        let report = CompareReport {
            directions: self.directions.clone(),
            controllers,
        };
        shared_types::files::write_atomically(out.join(REPORT_FILE), self.markdown(&report, made))?;
        let labels: Vec<String> = report.controllers.iter().map(|c| c.label.clone()).collect();
        let over = if self.seeds > 1 {
            format!(", mean over {} seeds", self.seeds)
        } else {
            String::new()
        };
        let plots: [(&str, &str, &str, Metric); 2] = [
            (OFFSET_PLOT, "Maximum position offset", "m", |m| {
                m.max_position_offset_m
            }),
            (HEADING_PLOT, "Maximum heading offset", "°", |m| {
                m.max_heading_offset_deg
            }),
        ];
        for (file, title, unit, f) in plots {
            let series: Vec<(String, Vec<f64>)> = report
                .controllers
                .iter()
                .zip(&labels)
                .map(|(c, l)| {
                    (
                        l.clone(),
                        (0..report.directions.len())
                            .map(|d| c.over_seeds(d, f).mean)
                            .collect(),
                    )
                })
                .collect();
            shared_types::files::write_atomically(
                out.join(file),
                svg::polar_series(&format!("{title}{over}"), unit, &report.directions, &series),
            )?;
        }
        Ok(report)
    }

    fn markdown(&self, report: &CompareReport, made: Option<(f64, usize)>) -> String {
        let n_seeds = self.seeds;
        let first = &report.controllers[0].settings;
        let mut md = format!(
            "# Compare: {}\n\nGenerated by `holdfast compare` from the MCAP recordings in `recordings/`: the directions of campaign `{}`, run with each controller below over the same {n_seeds} wave-and-gust realisation{}.\n",
            self.title,
            self.campaign_file.display(),
            if n_seeds == 1 { "" } else { "s" }
        );
        let _ = writeln!(md, "{}", first.scenario_line(self.scenario.transient_s));
        let env = &self.scenario.environment;
        let wave_seed = env
            .waves
            .as_ref()
            .map(|w| format!("the waves' `seed` ({})", w.seed))
            .unwrap_or_else(|| "the waves' `seed` (no waves here)".into());
        let gust_seed = match &env.wind {
            Some(w) if w.gust.is_some() => format!("the wind's `gust_seed` ({})", w.gust_seed),
            Some(w) => format!("the wind's `gust_seed` ({}; no gusts here)", w.gust_seed),
            None => "the wind's `gust_seed` (no wind here)".into(),
        };
        let _ = writeln!(
            md,
            "\nSeeds 0–{}: seed k adds k to {wave_seed} and to {gust_seed}; seed 0 is the campaign as written. Every controller runs the same seeds.{}",
            n_seeds - 1,
            if self.seeds_matter() || n_seeds == 1 {
                ""
            } else {
                " **Nothing in this environment is random: every seed is the same sea.**"
            }
        );
        if !self.scenario_overrides.is_empty() {
            let _ = writeln!(
                md,
                "\nThe scenario's own controller overrides apply to every controller, before its own: {}.",
                overrides_text(&self.scenario_overrides)
            );
        }
        if let Some((w, made)) = made {
            let all = report.controllers.len() * n_seeds as usize * report.directions.len();
            let _ = if made == all {
                writeln!(md, "\nWall time: {w:.1} s for the {all} runs.")
            } else {
                writeln!(md, "\nWall time: {w:.1} s for the {made} runs made (of {all}; the others were in the folder already).")
            };
        }
        md += "\n## Controllers\n\n| controller | `--controller` | parameter file | overrides on top of it | estimator / allocator / motion controller | recordings |\n|---|---|---|---|---|---|\n";
        for (contender, result) in self.controllers.iter().zip(&report.controllers) {
            let file = if contender.params_file == self.campaign_params_file {
                format!("`{}` (the campaign's)", contender.params_file.display())
            } else {
                format!("`{}`", contender.params_file.display())
            };
            let overrides = if contender.overrides.is_empty() {
                "–".to_string()
            } else {
                overrides_text(&contender.overrides)
            };
            let s = &result.settings;
            let _ = writeln!(
                md,
                "| {} | `{}` | {} | {} | {} / {} / {} | `recordings/{}/seed<k>/` |",
                cell(&contender.choice.label),
                cell(&contender.choice.arg),
                cell(&file),
                cell(&overrides),
                s.estimator,
                s.allocator,
                s.motion_controller,
                contender.folder
            );
        }
        md += "\nEvery parameter in force is attached to each recording as `parameters.toml`.\n";

        md += "\n## Overall\n\nWorst over the directions (and seeds) / mean over the directions (of the seeds' mean). Thrust change: mean |Δu|/h of the busiest thruster. Power: mean Σ|u|^1.5 (kN^1.5).\n\n| controller | max offset worst / mean (m) | max heading worst / mean (°) | within criterion worst / mean | thrust change worst / mean (kN/s) | power Σ\\|u\\|^1.5 worst / mean |\n|---|---|---|---|---|---|\n";
        for c in &report.controllers {
            let o = c.overall(|m| m.max_position_offset_m);
            let h = c.overall(|m| m.max_heading_offset_deg);
            let w = c.overall_low(|m| m.allocation_within_criterion);
            let t = c.overall(RunMetrics::busiest_thrust_change_kn_per_s);
            let p = c.overall(|m| m.mean_power_measure);
            let _ = writeln!(
                md,
                "| {} | {:.2} / {:.2} | {:.2} / {:.2} | {:.1} % / {:.1} % | {:.2} / {:.2} | {:.0} / {:.0} |",
                cell(&c.label),
                o.0,
                o.1,
                h.0,
                h.1,
                100.0 * w.0,
                100.0 * w.1,
                t.0,
                t.1,
                p.0,
                p.1
            );
        }
        let base = &report.controllers[0];
        for c in &report.controllers[1..] {
            let _ = writeln!(
                md,
                "\n`{}` against `{}`: {}; {}.",
                c.label,
                base.label,
                difference_text(base, c, "max offset", "m", n_seeds, |m| m
                    .max_position_offset_m),
                difference_text(base, c, "max heading", "°", n_seeds, |m| m
                    .max_heading_offset_deg),
            );
        }
        if n_seeds == 1 {
            md += "\nOne seed: no spread to judge a difference by; `--seeds 3` or more tells a difference between controllers from one sea's luck.\n";
        }

        let mean_note = if n_seeds > 1 {
            format!(" (mean over the {n_seeds} seeds)")
        } else {
            String::new()
        };
        let _ = write!(
            md,
            "\n## Per direction{mean_note}\n\nEnvironment going towards the direction. Within criterion: share of samples meeting the allocation criterion after the transient.\n\n| direction |"
        );
        let columns: [(&str, Metric, usize, f64); 6] = [
            ("max offset (m)", |m| m.max_position_offset_m, 2, 1.0),
            ("p95 offset (m)", |m| m.p95_position_offset_m, 2, 1.0),
            ("max heading (°)", |m| m.max_heading_offset_deg, 2, 1.0),
            (
                "within criterion (%)",
                |m| m.allocation_within_criterion,
                1,
                100.0,
            ),
            (
                "thrust change (kN/s)",
                RunMetrics::busiest_thrust_change_kn_per_s,
                2,
                1.0,
            ),
            ("power Σ\\|u\\|^1.5", |m| m.mean_power_measure, 0, 1.0),
        ];
        for (name, ..) in &columns {
            for c in &report.controllers {
                let _ = write!(md, " {name}: {} |", cell(&c.label));
            }
        }
        md += "\n|---|";
        md += &"---|".repeat(columns.len() * report.controllers.len());
        md += "\n";
        for (d, dir) in report.directions.iter().enumerate() {
            let _ = write!(md, "| {dir:.0}° |");
            for (_, f, decimals, scale) in &columns {
                for c in &report.controllers {
                    let _ = write!(md, " {:.*} |", *decimals, scale * c.over_seeds(d, f).mean);
                }
            }
            md += "\n";
        }
        let _ = writeln!(
            md,
            "\n![max offset, every controller]({OFFSET_PLOT}) ![max heading, every controller]({HEADING_PLOT})"
        );

        let _ = writeln!(
            md,
            "\n## Over the seeds\n\nPer direction and controller, over the {n_seeds} seed{}: mean, worst and spread (largest − smallest) of each run's max offset and max heading. A difference between two controllers within their spreads may be one sea's luck.\n\n| direction | controller | max offset mean (m) | max offset worst (m) | max offset spread (m) | max heading mean (°) | max heading worst (°) | max heading spread (°) |\n|---|---|---|---|---|---|---|---|",
            if n_seeds == 1 { "" } else { "s" }
        );
        for (d, dir) in report.directions.iter().enumerate() {
            for c in &report.controllers {
                let o = c.over_seeds(d, |m| m.max_position_offset_m);
                let h = c.over_seeds(d, |m| m.max_heading_offset_deg);
                let _ = writeln!(
                    md,
                    "| {dir:.0}° | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
                    cell(&c.label),
                    o.mean,
                    o.worst,
                    o.spread,
                    h.mean,
                    h.worst,
                    h.spread
                );
            }
        }

        md += "\n## Per seed\n\n| seed | direction | controller | max offset (m) | p95 offset (m) | max heading (°) | within criterion | thrust change (kN/s) | power Σ\\|u\\|^1.5 | sequence gaps | checksum |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
        for seed in 0..n_seeds as usize {
            for (d, dir) in report.directions.iter().enumerate() {
                for c in &report.controllers {
                    let r = &c.seeds[seed][d];
                    let m = &r.metrics;
                    let _ = writeln!(
                        md,
                        "| {seed} | {dir:.0}° | {} | {:.2} | {:.2} | {:.2} | {:.1} % | {:.2} | {:.0} | {} | `{}` |",
                        cell(&c.label),
                        m.max_position_offset_m,
                        m.p95_position_offset_m,
                        m.max_heading_offset_deg,
                        100.0 * m.allocation_within_criterion,
                        m.busiest_thrust_change_kn_per_s(),
                        m.mean_power_measure,
                        m.sequence_gaps,
                        r.checksum
                    );
                }
            }
        }
        let _ = writeln!(md, "\nCriterion per sample: max(|e_X|, |e_Y|) ≤ 5 % of the demanded horizontal force, |e_N| ≤ 10 % of the demanded moment (floors 10 kN, 500 kN·m). Checksum: CRC-32 of the recording file — a rerun with the same inputs gives the same value.");
        md
    }
}

/// One number of a run's metrics.
type Metric = fn(&RunMetrics) -> f64;

/// `name = value; …` as a parameter file writes the values.
fn overrides_text(overrides: &BTreeMap<String, toml::Value>) -> String {
    overrides
        .iter()
        .map(|(n, v)| format!("{n} = {v}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Text for a Markdown table cell.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// "max offset +0.12 m on average over the directions (−0.05 … +0.30 m), beyond both seed
/// spreads in 3 of 4 directions".
fn difference_text(
    base: &ControllerResult,
    other: &ControllerResult,
    what: &str,
    unit: &str,
    seeds: u32,
    f: Metric,
) -> String {
    let n = base.seeds.first().map_or(0, Vec::len);
    let mut diffs = Vec::with_capacity(n);
    let mut beyond = 0;
    for d in 0..n {
        let (a, b) = (base.over_seeds(d, f), other.over_seeds(d, f));
        let diff = b.mean - a.mean;
        if diff.abs() > a.spread.max(b.spread) {
            beyond += 1;
        }
        diffs.push(diff);
    }
    let mean = diffs.iter().sum::<f64>() / n.max(1) as f64;
    let lo = diffs.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = diffs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    // "0.42 m" but "0.74°".
    let unit = if unit == "°" {
        unit.to_string()
    } else {
        format!(" {unit}")
    };
    // A difference that rounds to zero is +0.00, not -0.00.
    let signed = |x: f64| format!("{:+.2}", if (x * 100.0).round() == 0.0 { 0.0 } else { x });
    let mut s = format!(
        "{what} {}{unit} on average over the directions ({} … {}{unit})",
        signed(mean),
        signed(lo),
        signed(hi)
    );
    if seeds > 1 {
        let _ = write!(
            s,
            ", larger than both controllers' seed spreads in {beyond} of {n} directions"
        );
    }
    s
}

/// Mean, worst (largest) and spread (largest − smallest) of one metric over the seeds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OverSeeds {
    pub mean: f64,
    pub worst: f64,
    pub spread: f64,
}

/// One controller's results: metrics per seed, per direction.
#[derive(Debug, serde::Serialize)]
pub struct ControllerResult {
    pub label: String,
    /// `seeds[k][d]`: seed k, the d-th direction.
    pub seeds: Vec<Vec<DirectionMetrics>>,
    /// As its first recording states them.
    pub settings: RunSettings,
}

impl ControllerResult {
    /// Metric `f` of the d-th direction over the seeds.
    pub fn over_seeds(&self, d: usize, f: impl Fn(&RunMetrics) -> f64) -> OverSeeds {
        let values: Vec<f64> = self.seeds.iter().map(|s| f(&s[d].metrics)).collect();
        let n = values.len().max(1) as f64;
        let worst = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let least = values.iter().cloned().fold(f64::INFINITY, f64::min);
        OverSeeds {
            mean: values.iter().sum::<f64>() / n,
            worst,
            spread: worst - least,
        }
    }

    fn directions(&self) -> usize {
        self.seeds.first().map_or(0, Vec::len)
    }

    /// (worst over directions and seeds, mean over directions of the seeds' mean) of a metric
    /// where more is worse.
    pub fn overall(&self, f: impl Fn(&RunMetrics) -> f64) -> (f64, f64) {
        let n = self.directions();
        let per: Vec<OverSeeds> = (0..n).map(|d| self.over_seeds(d, &f)).collect();
        (
            per.iter()
                .map(|s| s.worst)
                .fold(f64::NEG_INFINITY, f64::max),
            per.iter().map(|s| s.mean).sum::<f64>() / n.max(1) as f64,
        )
    }

    /// As [`Self::overall`] for a metric where less is worse (the worst is the smallest).
    pub fn overall_low(&self, f: impl Fn(&RunMetrics) -> f64) -> (f64, f64) {
        let (worst, mean) = self.overall(|m| -f(m));
        (-worst, -mean)
    }
}

/// What the report computed from the recordings.
#[derive(Debug, serde::Serialize)]
pub struct CompareReport {
    pub directions: Vec<f64>,
    pub controllers: Vec<ControllerResult>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> ControllerChoice {
        s.parse().unwrap()
    }

    #[test]
    fn controller_choices_parse_with_and_without_labels() {
        let c = parse("pid");
        assert_eq!(c.label, "pid");
        assert_eq!(c.spec, ControllerSpec::MotionController("pid".into()));
        let c = parse("algorithm.allocator=pseudo-inverse,pid.kp_x=5e5");
        assert_eq!(c.label, "algorithm.allocator=pseudo-inverse,pid.kp_x=5e5");
        assert_eq!(
            c.spec,
            ControllerSpec::Overrides(vec![
                ("algorithm.allocator".into(), "pseudo-inverse".into()),
                ("pid.kp_x".into(), "5e5".into())
            ])
        );
        let c = parse("pinv=algorithm.allocator=pseudo-inverse");
        assert_eq!(c.label, "pinv");
        assert_eq!(
            c.spec,
            ControllerSpec::Overrides(vec![(
                "algorithm.allocator".into(),
                "pseudo-inverse".into()
            )])
        );
        let c = parse("paper gains=config/controller/paper_pid.toml");
        assert_eq!(c.label, "paper gains");
        assert_eq!(
            c.spec,
            ControllerSpec::File("config/controller/paper_pid.toml".into())
        );
        assert_eq!(
            parse("config/controller/paper_pid.toml").label,
            "config/controller/paper_pid.toml"
        );
        // A label naming a motion controller.
        let c = parse("fast=backstepping");
        assert_eq!(
            (c.label.as_str(), c.spec),
            (
                "fast",
                ControllerSpec::MotionController("backstepping".into())
            )
        );
        for bad in [
            "",
            "=pid",
            "x=",
            "pid.kp_x=",
            "a=pid.kp_x=1,",
            "a=b,c",
            "a b",
        ] {
            let e = bad.parse::<ControllerChoice>().unwrap_err();
            assert!(
                e.to_string().starts_with(&format!("--controller `{bad}`")),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn the_default_folder_follows_the_campaign_file() {
        assert_eq!(
            default_out(Path::new("config/campaigns/position_keeping_sweep.toml")),
            Path::new("results/compare-position_keeping_sweep")
        );
    }

    #[test]
    fn over_seeds_gives_mean_worst_and_spread() {
        let row = |off: f64| DirectionMetrics {
            direction_deg: 0.0,
            checksum: String::new(),
            metrics: RunMetrics {
                samples: 1,
                max_position_offset_m: off,
                max_heading_offset_deg: 0.0,
                max_tracking_error_m: 0.0,
                mean_thrust_x_kn: 0.0,
                mean_thrust_y_kn: 0.0,
                mean_moment_n_knm: 0.0,
                allocation_within_criterion: off / 10.0,
                thruster_utilisation: vec![],
                p95_position_offset_m: 0.0,
                thrust_change_kn_per_s: vec![],
                mean_power_measure: 0.0,
                sequence_gaps: 0,
            },
        };
        let c = ControllerResult {
            label: "a".into(),
            seeds: vec![vec![row(1.0), row(4.0)], vec![row(3.0), row(2.0)]],
            settings: RunSettings::of(&recorder::Recording::default()),
        };
        let s = c.over_seeds(0, |m| m.max_position_offset_m);
        assert_eq!(
            s,
            OverSeeds {
                mean: 2.0,
                worst: 3.0,
                spread: 2.0
            }
        );
        // Worst over directions and seeds, mean of the seeds' means over the directions.
        assert_eq!(c.overall(|m| m.max_position_offset_m), (4.0, 2.5));
        assert_eq!(
            c.overall_low(|m| m.allocation_within_criterion),
            (0.1, 0.25)
        );
    }
}
