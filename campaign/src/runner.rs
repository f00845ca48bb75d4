//! One scenario in-process, faster than real time, with the very same library code as the
//! processes: `plant_sim::plant::Plant` and `controller::dp::DpController` in lock-step (one
//! controller period per command), every message stamped and recorded as the processes would
//! publish it.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use anyhow::Context;
use controller::allocation::{AllocationSettings, ThrustCapacity, ThrusterGeometry};
use controller::dp::{CycleInputs, DpController, WindMeasurement};
use controller::observer::ObserverModel;
use controller::params::{ControllerParams, ParamInput, ParamTable};
use controller::stage::external::{self, Waiting};
use plant_sim::config::PlantConfig;
use plant_sim::cummins::CumminsModel;
use plant_sim::plant::Plant;
use shared_types::config::VesselConfig;
use vessel_model::HydroDatabase;

use crate::scenario::{Scenario, Variant};
use recorder::{Recordable, Recorder, Recording, RecordingMeta, TimeBase};

/// Everything a run needs that does not change between runs (loaded once per campaign).
pub struct Models {
    /// The files they were loaded from (named and attached in every recording).
    pub vessel_file: std::path::PathBuf,
    pub plant_file: std::path::PathBuf,
    pub vessel: VesselConfig,
    pub plant: PlantConfig,
    pub hydro: HydroDatabase,
    pub params: ControllerParams,
    pub observer: ObserverModel,
    /// Thrust capacities found so far, by allocation settings (each is ≈ 4 000 solves: found
    /// once per variant, not once per run).
    capacities: Mutex<Vec<(AllocationSettings, ThrustCapacity)>>,
    /// Cummins models at rest by plant step (the radiation kernel: made once, not per run).
    vessel_models: Mutex<Vec<(f64, CumminsModel)>>,
}

impl Models {
    pub fn load(
        vessel_file: &Path,
        plant_file: &Path,
        controller_params: Option<&Path>,
    ) -> anyhow::Result<Self> {
        let vessel = VesselConfig::load(vessel_file)?;
        let plant = PlantConfig::load(plant_file)?;
        let hydro = HydroDatabase::load(&plant.hydrodynamics, plant.base(), &vessel.mass)?;
        let g = ThrusterGeometry::from_vessel(&vessel)?;
        let observer = ObserverModel::from_database(&vessel, &hydro)?;
        let mut params = ControllerParams::defaults(&g);
        if let Some(f) = controller_params {
            ParamTable::new(&g, observer.inertia).load_file(&mut params, f)?;
        }
        Ok(Self {
            vessel_file: vessel_file.to_path_buf(),
            plant_file: plant_file.to_path_buf(),
            vessel,
            plant,
            hydro,
            params,
            observer,
            capacities: Mutex::new(Vec::new()),
            vessel_models: Mutex::new(Vec::new()),
        })
    }

    /// A plant of these models in `environment`, stepping `step_s`; its Cummins model is made
    /// once per step and cloned.
    pub fn plant(
        &self,
        environment: &plant_sim::environment::EnvironmentConfig,
        step_s: f64,
    ) -> anyhow::Result<Plant> {
        let cached = self
            .vessel_models
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
            .find(|(s, _)| *s == step_s)
            .map(|(_, m)| m.clone());
        let model = match cached {
            Some(m) => m,
            None => {
                let (r, d) = (&self.plant.radiation, &self.plant.damping);
                let m = CumminsModel::new(&self.vessel, &self.hydro, r, d, step_s)
                    .map_err(plant_sim::plant::PlantError::from)?;
                let mut cache = self.vessel_models.lock().unwrap_or_else(|e| e.into_inner());
                if !cache.iter().any(|(s, _)| *s == step_s) {
                    cache.push((step_s, m.clone()));
                }
                m
            }
        };
        Ok(Plant::with_model(
            &self.vessel,
            &self.plant,
            &self.hydro,
            environment,
            model,
        )?)
    }

    /// The thrust capacity of this vessel with `settings`, found once per settings.
    pub fn capacity(&self, settings: &AllocationSettings) -> anyhow::Result<ThrustCapacity> {
        let found = |c: &Vec<(AllocationSettings, ThrustCapacity)>| {
            c.iter().find(|(s, _)| s == settings).map(|(_, c)| *c)
        };
        if let Some(c) = found(&self.capacities.lock().unwrap_or_else(|e| e.into_inner())) {
            return Ok(c);
        }
        // Found outside the lock: another variant's runs need not wait for this one.
        let c = ThrustCapacity::of(&ThrusterGeometry::from_vessel(&self.vessel)?, settings)?;
        let mut cache = self.capacities.lock().unwrap_or_else(|e| e.into_inner());
        if found(&cache).is_none() {
            cache.push((settings.clone(), c));
        }
        Ok(c)
    }
}

/// Controller step h and plant step (vessel s).
pub const CONTROLLER_STEP_S: f64 = shared_types::config::DEFAULT_CONTROLLER_STEP_S;
/// The plant's largest step; it steps an integer number of times per controller step.
pub const PLANT_STEP_S: f64 = 0.05;

/// Plant steps per controller step h, and the plant step: the largest step ≤ [`PLANT_STEP_S`]
/// that divides h (0.05 s for the default h = 0.1 s).
pub fn plant_steps(h: f64) -> (usize, f64) {
    let n = (h / PLANT_STEP_S - 1e-9).ceil().max(1.0);
    (n as usize, h / n)
}

/// Stamps like a publisher: sequence per topic and a host time (here: vessel time, so a
/// recording is reproducible).
struct Stamp {
    seq: [u64; 9],
}

impl Stamp {
    fn apply<T: Recordable>(&mut self, slot: usize, m: &mut T, vessel_time_s: f64) {
        self.seq[slot] += 1;
        let h = m.header_mut();
        h.seq = self.seq[slot];
        h.vessel_time_s = vessel_time_s;
        h.host_time_ns = (vessel_time_s * 1e9) as u64 + 1;
    }
}

impl Models {
    /// The parameters of `variant`: the bundled defaults, its file, then its overrides.
    pub fn params_for(&self, variant: &Variant) -> anyhow::Result<ControllerParams> {
        let mut params = self.params_from_file(&variant.controller_params)?;
        self.apply_overrides(&mut params, &variant.controller)
            .map_err(|e| anyhow::anyhow!("variant `{}`: controller.{e}", variant.name))?;
        Ok(params)
    }

    /// The bundled defaults with the parameter file `file` applied.
    pub fn params_from_file(&self, file: &Path) -> anyhow::Result<ControllerParams> {
        let g = ThrusterGeometry::from_vessel(&self.vessel)?;
        let mut params = ControllerParams::defaults(&g);
        ParamTable::new(&g, self.observer.inertia).load_file(&mut params, file)?;
        Ok(params)
    }

    /// Applies parameter overrides by name (values as a TOML file writes them) to `params`, in
    /// the map's order. The error names the first that does not apply.
    pub fn apply_overrides(
        &self,
        params: &mut ControllerParams,
        overrides: &BTreeMap<String, toml::Value>,
    ) -> Result<(), OverrideError> {
        let g = ThrusterGeometry::from_vessel(&self.vessel).map_err(|e| OverrideError {
            name: String::new(),
            why: e.to_string(),
        })?;
        let table = ParamTable::new(&g, self.observer.inertia);
        for (name, value) in overrides {
            let refused = |why: String| OverrideError {
                name: name.clone(),
                why,
            };
            let input = param_input(value).map_err(refused)?;
            table
                .set(params, name, input)
                .map_err(|why| refused(why.as_str().to_string()))?;
        }
        Ok(())
    }
}

/// A parameter override that does not apply: its name and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name}: {why}")]
pub struct OverrideError {
    pub name: String,
    pub why: String,
}

/// How long (wall) a lock-step run waits for an external stage's reply before it stops.
pub const EXTERNAL_LOCK_STEP_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(10);

/// Runs with an external stage, one at a time.
static EXTERNAL_RUNS: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Whether a run selects an external stage: by its parameters, its overrides or a change.
fn uses_external(params: &ControllerParams, scenario: &Scenario) -> bool {
    use controller::stage::{Choice, EXTERNAL};
    let named = |v: &toml::Value| v.as_str() == Some(EXTERNAL);
    params.motion_controller == Choice::External
        || params.allocator == Choice::External
        || scenario.controller.values().any(named)
        || scenario.parameter_changes.iter().any(|c| named(&c.value))
}

/// A parameter value as a TOML file writes it (number or name).
pub fn param_input(value: &toml::Value) -> Result<ParamInput<'_>, String> {
    match value {
        toml::Value::Float(f) => Ok(ParamInput::Number(*f)),
        toml::Value::Integer(i) => Ok(ParamInput::Number(*i as f64)),
        toml::Value::String(s) => Ok(ParamInput::Text(s)),
        other => Err(format!("expected a number or a name, got {other}")),
    }
}

/// Runs `scenario` with the models' parameters, recording into `recording`. Returns the number
/// of controller cycles.
pub fn run(models: &Models, scenario: &Scenario, recording: &Path) -> anyhow::Result<u64> {
    run_with(models, &models.params, scenario, recording)
}

/// Runs `scenario` with `params`, recording into `recording`. Returns the number of controller
/// cycles. Bit-identical recordings for the same inputs, whatever the machine load: nothing in
/// the loop reads a clock.
pub fn run_with(
    models: &Models,
    params: &ControllerParams,
    scenario: &Scenario,
    recording: &Path,
) -> anyhow::Result<u64> {
    let (cycles, _) = run_recorded(models, params, scenario, Keeping::File(recording))?;
    Ok(cycles)
}

/// [`run_with`], also giving back what it recorded as reading the file would (its report is
/// then made without reading the file again).
pub fn run_kept(
    models: &Models,
    params: &ControllerParams,
    scenario: &Scenario,
    recording: &Path,
) -> anyhow::Result<Recording> {
    let (_, kept) = run_recorded(models, params, scenario, Keeping::FileAndMemory(recording))?;
    Ok(kept.unwrap_or_default())
}

/// [`run_with`] without a file: what it would have recorded, in memory (with the metadata and
/// the attached texts, not the attached files), for analyses that keep only a verdict.
pub fn run_unrecorded(
    models: &Models,
    params: &ControllerParams,
    scenario: &Scenario,
) -> anyhow::Result<Recording> {
    let (_, kept) = run_recorded(models, params, scenario, Keeping::Memory)?;
    Ok(kept.unwrap_or_default())
}

/// Where a run's messages go.
enum Keeping<'a> {
    File(&'a Path),
    FileAndMemory(&'a Path),
    Memory,
}

enum Sink {
    File(Box<Recorder>),
    Memory(Box<Recording>),
}

impl Sink {
    fn record<T: Recordable>(&mut self, m: &T) -> Result<(), recorder::RecordingError> {
        match self {
            Sink::File(r) => r.record(m),
            Sink::Memory(r) => {
                r.keep(m);
                Ok(())
            }
        }
    }
}

/// Every parameter of `params` as a parameter file (what a recording attaches).
pub fn parameter_text(models: &Models, params: &ControllerParams) -> anyhow::Result<String> {
    let g = ThrusterGeometry::from_vessel(&models.vessel)?;
    Ok(ParamTable::new(&g, models.observer.inertia).file_text(params))
}

fn run_recorded(
    models: &Models,
    params: &ControllerParams,
    scenario: &Scenario,
    keeping: Keeping<'_>,
) -> anyhow::Result<(u64, Option<Recording>)> {
    let g = ThrusterGeometry::from_vessel(&models.vessel)?;
    let parameters = parameter_text(models, params)?;
    let h = scenario.controller_step_s;
    let (substeps, plant_step_s) = plant_steps(h);
    let capacity = models.capacity(&params.allocation)?;
    let mut dp = DpController::with_capacity(
        g,
        params.clone(),
        h,
        true,
        models.observer,
        controller::stage::registry(),
        capacity,
    )?;
    dp.set_wind_model(models.plant.wind.clone());
    // A stage served by another process: this run waits for it in vessel time (lock-step).
    // One such run at a time (a stage process serves one controller), and the node lives as
    // long as the run.
    let external = uses_external(params, scenario);
    let _one_at_a_time = external.then(|| EXTERNAL_RUNS.lock().unwrap_or_else(|e| e.into_inner()));
    let _node = if external {
        let prefix = shared_types::ipc::prefix_from_env();
        let config = shared_types::ipc::config_for_prefix(&prefix)?;
        let node = shared_types::ipc::create_node("campaign-run", &config)?;
        external::connect(
            &mut dp,
            &node,
            Waiting::LockStep(EXTERNAL_LOCK_STEP_TIMEOUT),
        )
        .with_context(|| {
            format!("external stage on iceoryx2 prefix `{prefix}` (HOLDFAST_IPC_PREFIX)")
        })?;
        Some(node)
    } else {
        None
    };
    for (name, value) in &scenario.controller {
        let input = param_input(value)
            .map_err(|e| anyhow::anyhow!("scenario `{}`: controller.{name}: {e}", scenario.name))?;
        dp.set_param(name, input).map_err(|why| {
            anyhow::anyhow!("scenario `{}`: controller.{name}: {why}", scenario.name)
        })?;
    }
    let mut plant = models.plant(&scenario.environment, plant_step_s)?;
    if let Some(p) = &scenario.start {
        plant.place([p.x_m, p.y_m, 0.0, 0.0, 0.0, p.psi_deg.to_radians()]);
    }
    let meta = RecordingMeta::new(TimeBase::Vessel)
        .with("scenario", scenario.name.clone())
        .with("duration_s", scenario.duration_s.to_string())
        .with("environment", "environment.toml (attached)")
        .with("controller_step_s", h.to_string())
        .with("controller_hold_on_start", "true")
        .with("plant_step_s", plant_step_s.to_string())
        .with(
            "parameter_file",
            "parameters.toml (attached: every parameter in force)",
        )
        .with_file("vessel", &models.vessel_file)
        .with_scene(&models.vessel)
        .with_file("plant_config", &models.plant_file)
        .with_text("parameters.toml", parameters)
        .with_text("environment.toml", toml::to_string(&scenario.environment)?);
    // The recorder writes under `.partial` and renames when finished: a recording under its
    // own name is always whole (an interrupted campaign resumes by skipping those).
    let mut rec = match keeping {
        Keeping::File(f) => Sink::File(Box::new(Recorder::create(f, &meta)?)),
        Keeping::FileAndMemory(f) => Sink::File(Box::new(Recorder::create_kept(f, &meta)?)),
        Keeping::Memory => Sink::Memory(Box::new(Recording {
            metadata: meta.entries.clone(),
            attachments: meta
                .texts
                .iter()
                .map(|(name, text)| (name.clone(), text.as_bytes().to_vec()))
                .collect(),
            ..Default::default()
        })),
    };
    let mut stamp = Stamp { seq: [0; 9] };
    // What the next cycle consumes, recorded as the controller process records it (for replay):
    // feedback and wind applied after a step count as inputs of the next.
    let mut inputs = shared_types::ControllerCycleInputs::default();
    let cycles = (scenario.duration_s / h).round() as u64;
    let mut current_setpoint: Option<usize> = None;
    // Feedback and wind that arrive after a cycle are inputs of the next one.
    let mut feedback = None;
    let mut wind = None;
    let mut pending_changes = scenario.parameter_changes.iter().peekable();
    for _ in 0..cycles {
        let t = plant.vessel_time_s();
        // Half a plant step of tolerance: `at_s` on a cycle's time applies at that cycle.
        while let Some(c) = pending_changes.next_if(|c| c.at_s <= t + 0.5 * plant_step_s) {
            let input = param_input(&c.value).map_err(|e| {
                anyhow::anyhow!(
                    "scenario `{}`: parameter_change {}: {e}",
                    scenario.name,
                    c.name
                )
            })?;
            let mut change = dp.change_param(&c.name, input).map_err(|why| {
                anyhow::anyhow!(
                    "scenario `{}`: parameter_change {} at {} s: {why}",
                    scenario.name,
                    c.name,
                    c.at_s
                )
            })?;
            stamp.apply(8, &mut change, t);
            rec.record(&change)?;
            inputs.parameter_changes += 1;
        }
        let idx = scenario.setpoints.iter().rposition(|s| s.at_s <= t);
        let mut setpoint = None;
        if idx != current_setpoint {
            if let Some(i) = idx {
                let s = &scenario.setpoints[i];
                let mut sp = s.to_setpoint();
                stamp.apply(3, &mut sp, t);
                rec.record(&sp)?;
                inputs.setpoint_seq = sp.header.seq;
                setpoint = Some(sp);
            }
            current_setpoint = idx;
        }
        let mut state = plant.state();
        stamp.apply(0, &mut state, t);
        rec.record(&state)?;
        inputs.cycle = dp.cycle() + 1;
        inputs.state_seq = state.header.seq;
        inputs.now_ns = state.header.host_time_ns;
        let mut out = dp.run_cycle(&CycleInputs {
            state: Some(&state),
            setpoint: setpoint.as_ref(),
            feedback: feedback.take().as_ref(),
            wind: wind.take(),
            now_ns: state.header.host_time_ns,
        });
        if dp.external_fatal() {
            let kept = match rec {
                Sink::File(r) => {
                    format!("; the run so far is in {}", r.finish_partial()?.display())
                }
                Sink::Memory(_) => String::new(),
            };
            anyhow::bail!(
                "scenario `{}`: the external stage did not reply to controller cycle {} (vessel time {t:.1} s) within {} s: it died or hangs{kept}",
                scenario.name,
                out.command.controller_cycle,
                EXTERNAL_LOCK_STEP_TIMEOUT.as_secs(),
            );
        }
        stamp.apply(7, &mut inputs, t);
        rec.record(&inputs)?;
        inputs = Default::default();
        stamp.apply(1, &mut out.command, t);
        stamp.apply(4, &mut out.telemetry, t);
        stamp.apply(6, &mut out.estimate, t);
        rec.record(&out.command)?;
        rec.record(&out.telemetry)?;
        rec.record(&out.estimate)?;
        plant.command(&out.command);
        for _ in 0..substeps {
            plant.step();
        }
        let mut fb = plant.feedback();
        stamp.apply(2, &mut fb, plant.vessel_time_s());
        rec.record(&fb)?;
        inputs.feedback_seq = fb.header.seq;
        feedback = Some(fb);
        let mut env = plant.truth();
        stamp.apply(5, &mut env, plant.vessel_time_s());
        rec.record(&env)?;
        inputs.wind_seq = env.header.seq;
        wind = Some(WindMeasurement::from_truth(&env));
    }
    match rec {
        Sink::File(r) => {
            let path = r.path().to_path_buf();
            let finishing = || format!("finishing {}", path.display());
            if matches!(keeping, Keeping::FileAndMemory(_)) {
                let (_, kept) = r.finish_kept().with_context(finishing)?;
                Ok((cycles, Some(kept)))
            } else {
                r.finish().with_context(finishing)?;
                Ok((cycles, None))
            }
        }
        Sink::Memory(mut r) => {
            r.count_gaps();
            Ok((cycles, Some(*r)))
        }
    }
}
