//! `holdfast run SCENARIO`: a scenario in real time through the sim process set — the same
//! processes `holdfast sim` starts — with this process recording every message from shared
//! memory and giving the setpoints on schedule. The recording and report are those of a
//! campaign run (`holdfast campaign` runs the same scenario in-process, faster than real time).

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use campaign::scenario::Scenario;
use recorder::Recorder;
use shared_types::ipc::{
    self, CONTROLLER_TELEMETRY, ENVIRONMENT_TRUTH, SETPOINT, STATE_ESTIMATE, THRUSTER_FEEDBACK,
    THRUST_COMMAND, VESSEL_STATE,
};

use crate::supervisor::default_set_file;

/// Writes a copy of the sim set whose paths are absolute, whose vessel is `vessel`, whose
/// environment is the scenario's, and whose controller parameters are the scenario's file (or
/// the set's) with the scenario's `[controller]` overrides applied. Returns the set file.
fn scenario_set(
    scenario: &Scenario,
    vessel: &Path,
    out: &Path,
) -> anyhow::Result<std::path::PathBuf> {
    let sim = default_set_file("sim");
    let base = sim.parent().unwrap_or(Path::new(".")).canonicalize()?;
    let mut table: toml::Table = std::fs::read_to_string(&sim)?
        .parse()
        .with_context(|| format!("{}", sim.display()))?;
    for key in ["vessel", "controller_params", "plant_config"] {
        if let Some(toml::Value::String(p)) = table.get(key).cloned() {
            table.insert(
                key.into(),
                toml::Value::String(base.join(p).display().to_string()),
            );
        }
    }
    table.insert(
        "vessel".into(),
        toml::Value::String(
            vessel
                .canonicalize()
                .with_context(|| format!("vessel file {}", vessel.display()))?
                .display()
                .to_string(),
        ),
    );
    if let Some(p) = &scenario.controller_params {
        table.insert(
            "controller_params".into(),
            toml::Value::String(p.canonicalize()?.display().to_string()),
        );
    }
    if !scenario.controller.is_empty() {
        let base = match table.get("controller_params") {
            Some(toml::Value::String(p)) => Some(std::path::PathBuf::from(p)),
            _ => None,
        };
        let file = out.join("controller_params.toml");
        let plant = match table.get("plant_config") {
            Some(toml::Value::String(p)) => std::path::PathBuf::from(p),
            _ => anyhow::bail!("{}: the sim set names no plant_config", sim.display()),
        };
        write_overridden_params(vessel, &plant, base.as_deref(), scenario, &file)?;
        table.insert(
            "controller_params".into(),
            toml::Value::String(file.canonicalize()?.display().to_string()),
        );
    }
    let env = out.join("environment.toml");
    shared_types::files::write_atomically(&env, toml::to_string(&scenario.environment)?)?;
    table.insert(
        "environment".into(),
        toml::Value::String(env.canonicalize()?.display().to_string()),
    );
    let set = out.join("set.toml");
    shared_types::files::write_atomically(&set, toml::to_string(&table)?)?;
    Ok(set)
}

/// The parameter file `base` (or the defaults) with the scenario's overrides, written to `file`.
fn write_overridden_params(
    vessel: &Path,
    plant: &Path,
    base: Option<&Path>,
    scenario: &Scenario,
    file: &Path,
) -> anyhow::Result<()> {
    use controller::params::{ControllerParams, ParamTable};
    let v = shared_types::config::VesselConfig::load(vessel)?;
    let g = controller::allocation::ThrusterGeometry::from_vessel(&v)?;
    let model = controller::process::observer_model(&v, plant)?;
    let table = ParamTable::new(&g, model.inertia);
    let mut p = ControllerParams::defaults(&g);
    if let Some(b) = base {
        table.load_file(&mut p, b)?;
    }
    for (name, value) in &scenario.controller {
        let input = campaign::runner::param_input(value)
            .map_err(|e| anyhow::anyhow!("scenario `{}`: controller.{name}: {e}", scenario.name))?;
        table.set(&mut p, name, input).map_err(|why| {
            anyhow::anyhow!("scenario `{}`: controller.{name}: {why}", scenario.name)
        })?;
    }
    shared_types::files::write_atomically(file, table.file_text(&p))
        .with_context(|| format!("writing {}", file.display()))
}

pub fn run(scenario_file: &Path, vessel: &Path, out: &Path, prefix: &str) -> anyhow::Result<()> {
    let scenario = Scenario::load(scenario_file)?;
    // The set runs in real time: a long scenario takes as long on the wall clock.
    println!(
        "[holdfast run] `{}`: {:.0} s of vessel time on the real-time sim set, so about {:.0} min of wall time (a campaign runs it faster than real time); progress every 10 s, Ctrl-C stops it and keeps what was recorded",
        scenario.name,
        scenario.duration_s,
        scenario.duration_s / 60.0
    );
    std::fs::create_dir_all(out.join("recordings"))?;
    let set = scenario_set(&scenario, vessel, out)?;
    fixed_rate::signals::install_stop_handlers();
    let mut child = Command::new(std::env::current_exe()?)
        .arg("sim")
        .arg("--set")
        .arg(&set)
        .arg("--ipc-prefix")
        .arg(prefix)
        .spawn()?;
    let config = ipc::config_for_prefix(prefix)?;
    // The set refuses a prefix with live nodes, so this process attaches only once the set's
    // first process is up (the set's check is then behind it).
    let attach_by = Instant::now() + Duration::from_secs(20);
    while ipc::remove_dead_nodes(&config)?.set_nodes.is_empty() {
        if let Some(status) = child.try_wait()? {
            bail!("the sim set did not start: {status}");
        }
        if Instant::now() > attach_by {
            let _ = child.kill();
            bail!("the sim set did not start within 20 s");
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let node = ipc::create_node(&format!("holdfast-run-{}", std::process::id()), &config)?;
    let mut states = VESSEL_STATE.subscriber(&node)?;
    let mut commands = THRUST_COMMAND.subscriber(&node)?;
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node)?;
    let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&node)?;
    let mut estimates = STATE_ESTIMATE.subscriber(&node)?;
    let mut truth = ENVIRONMENT_TRUTH.subscriber(&node)?;
    let mut setpoints = SETPOINT.publisher(&node)?;
    let direction = scenario
        .environment
        .waves
        .as_ref()
        .map(|w| w.direction_deg)
        .unwrap_or(0.0);
    let file = out
        .join("recordings")
        .join(campaign::campaign::recording_name(direction));
    let meta = recorder::set_meta(&shared_types::config::ProcessSetConfig::load(&set)?, &set)?
        .with("scenario", scenario.name.clone())
        .with_file("scenario_file", scenario_file);
    let mut rec = Recorder::create(&file, &meta)?;
    let mut next_setpoint = 0;
    let mut vessel_time = 0.0;
    let mut last_progress = Instant::now();
    let mut last_flush = Instant::now();
    let started = Instant::now();
    let result = loop {
        if fixed_rate::signals::stop_requested() {
            break Err(anyhow::anyhow!(
                "interrupted at vessel time {vessel_time:.1} s of {} s",
                scenario.duration_s
            ));
        }
        if let Some(status) = child.try_wait()? {
            break Err(anyhow::anyhow!("the sim set stopped early: {status}"));
        }
        // Every message is recorded; the first failure (a full disk, say) ends the run.
        let mut err: Option<anyhow::Error> = None;
        let mut keep = |r: Result<(), recorder::RecordingError>| {
            if let (Err(e), None) = (r, &err) {
                err = Some(e.into());
            }
        };
        let mut t = vessel_time;
        states.drain(|s| {
            t = s.header.vessel_time_s;
            keep(rec.record(s));
        })?;
        vessel_time = t;
        commands.drain(|m| keep(rec.record(m)))?;
        feedback.drain(|m| keep(rec.record(m)))?;
        telemetry.drain(|m| keep(rec.record(m)))?;
        estimates.drain(|m| keep(rec.record(m)))?;
        truth.drain(|m| keep(rec.record(m)))?;
        if last_flush.elapsed() >= Duration::from_secs(1) {
            // A full disk stops the run within a second, not at the end of a chunk.
            last_flush = Instant::now();
            keep(rec.flush());
        }
        if let Some(e) = err {
            break Err(e.context(format!("recording {}", file.display())));
        }
        while next_setpoint < scenario.setpoints.len()
            && scenario.setpoints[next_setpoint].at_s <= vessel_time
        {
            let s = &scenario.setpoints[next_setpoint];
            let mut sp = s.to_setpoint();
            sp.header.vessel_time_s = vessel_time;
            let sent = setpoints.publish(sp)?;
            sp.header = sent;
            rec.record(&sp)?;
            next_setpoint += 1;
        }
        if vessel_time >= scenario.duration_s {
            break Ok(());
        }
        if last_progress.elapsed() > Duration::from_secs(10) {
            last_progress = Instant::now();
            println!(
                "[holdfast run] vessel time {vessel_time:.0} / {} s, about {:.0} s left",
                scenario.duration_s,
                (scenario.duration_s - vessel_time).max(0.0)
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    // SAFETY: stopping our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let status = child.wait()?;
    let result = match result {
        Ok(()) => rec.finish().map(|_| ()).map_err(anyhow::Error::from),
        Err(e) => {
            let kept = rec.finish_partial()?;
            Err(e.context(format!(
                "the run is partial: its recording is kept as {}",
                kept.display()
            )))
        }
    };
    // The set's launcher left the run's node counter to us, the last node of the prefix.
    drop((
        states, commands, feedback, telemetry, estimates, truth, setpoints, node,
    ));
    ipc::remove_run_leftovers(&config)?;
    result?;
    if !status.success() {
        bail!("the sim set did not stop cleanly: {status}");
    }
    println!(
        "[holdfast run] {} s of vessel time in {:.0} s; recording {}",
        scenario.duration_s,
        started.elapsed().as_secs_f64(),
        file.display()
    );
    Ok(())
}
