//! `holdfast replay REC.mcap`: the controller (same code, the recording's vessel, plant and
//! parameters, the recorded parameter changes at the cycles they were applied) run again on
//! the recorded inputs of every cycle — state, setpoint, thruster feedback and wind by
//! sequence number, and the host time each step judged their age by — and its commands
//! compared bit for bit with the recorded ones. This is how a basin run is debugged offline.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use controller::allocation::ThrusterGeometry;
use controller::dp::{CycleInputs, DpController, WindMeasurement};
use controller::params::{ControllerParams, ParamInput, ParamTable};
use recorder::Recording;
use shared_types::config::VesselConfig;
use shared_types::{parameter_change_op, read_fixed_str, ThrustCommand};

/// How a replay ended.
#[derive(Debug, PartialEq)]
pub enum ReplayOutcome {
    /// Every replayed command equals the recorded one.
    Identical { cycles: u64 },
    /// The first cycle whose command differs.
    Diverged {
        cycle: u64,
        vessel_time_s: f64,
        what: String,
    },
}

fn meta<'a>(r: &'a Recording, key: &str) -> anyhow::Result<&'a str> {
    r.metadata
        .get(key)
        .map(String::as_str)
        .with_context(|| format!("the recording's metadata has no `{key}`"))
}

fn attachment<'a>(r: &'a Recording, name: &str) -> Option<&'a [u8]> {
    r.attachments
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, d)| d.as_slice())
}

/// The controller as the recording's run built it, with `overrides` applied on top (a
/// deliberately changed gain, to see where it matters).
fn controller_of(r: &Recording, overrides: &[(String, String)]) -> anyhow::Result<DpController> {
    let vessel_path = PathBuf::from(meta(r, "vessel")?);
    let vessel = match attachment(r, &vessel_path.display().to_string()) {
        Some(text) => VesselConfig::parse(&vessel_path, &String::from_utf8_lossy(text))?,
        None => VesselConfig::load(&vessel_path)?,
    };
    let plant_path = PathBuf::from(meta(r, "plant_config")?);
    let plant = plant_sim::config::PlantConfig::load(&plant_path)?;
    let model = controller::process::observer_model(&vessel, &plant_path)?;
    let g = ThrusterGeometry::from_vessel(&vessel)?;
    let table = ParamTable::new(&g, model.inertia);
    let mut params = ControllerParams::defaults(&g);
    // A campaign attaches every parameter in force; a set attaches its parameter file. A set
    // run without one ran on the defaults, which is what a replay then uses too.
    let text =
        match (
            attachment(r, "parameters.toml"),
            r.metadata.get("parameter_file"),
        ) {
            (Some(text), _) => Some(text),
            (None, Some(p)) => Some(attachment(r, p).with_context(|| {
                let names: Vec<&str> = r.attachments.iter().map(|(n, _)| n.as_str()).collect();
                format!(
                "the run's parameter file `{p}` is not attached to the recording (attached: {}); \
                 a replay on other parameters would diverge because of them, not the code",
                if names.is_empty() { "nothing".to_string() } else { names.join(", ") }
            )
            })?),
            (None, None) => None,
        };
    if let Some(text) = text {
        let file =
            std::env::temp_dir().join(format!("holdfast_replay_{}.toml", std::process::id()));
        shared_types::files::write_atomically(&file, text)
            .with_context(|| format!("writing {}", file.display()))?;
        let loaded = table.load_file(&mut params, &file);
        let _ = std::fs::remove_file(&file);
        loaded?;
    }
    for (name, value) in overrides {
        let input = match value.parse::<f64>() {
            Ok(v) => ParamInput::Number(v),
            Err(_) => ParamInput::Text(value),
        };
        table
            .set(&mut params, name, input)
            .map_err(|why| anyhow::anyhow!("--set {name}={value}: {why}"))?;
    }
    let step_s: f64 = meta(r, "controller_step_s")?
        .parse()
        .context("controller_step_s")?;
    let hold = meta(r, "controller_hold_on_start").unwrap_or("true") == "true";
    let mut dp = DpController::new(g, params, step_s, hold, model)?;
    dp.set_wind_model(plant.wind);
    Ok(dp)
}

fn by_seq<T: shared_types::ipc::Stamped>(v: &[T]) -> HashMap<u64, &T> {
    v.iter().map(|m| (m.header().seq, m)).collect()
}

fn find<'a, T>(
    map: &HashMap<u64, &'a T>,
    seq: u64,
    what: &str,
    cycle: u64,
) -> anyhow::Result<Option<&'a T>> {
    if seq == 0 {
        return Ok(None);
    }
    match map.get(&seq) {
        Some(m) => Ok(Some(*m)),
        None => bail!(
            "cycle {cycle} used {what} #{seq}, which the recording does not hold (it started late or lost messages)"
        ),
    }
}

/// The first difference between a replayed and a recorded command, if any: thrusters numbered
/// from 1 as everywhere else, values written exactly (two that differ in the last bit would
/// look equal rounded).
fn difference(replayed: &ThrustCommand, recorded: &ThrustCommand) -> Option<String> {
    if replayed.flags != recorded.flags {
        return Some(format!(
            "flags {:#x}, recorded {:#x}",
            replayed.flags, recorded.flags
        ));
    }
    let n = recorded.thruster_count as usize;
    for i in 0..n.min(shared_types::MAX_THRUSTERS) {
        if replayed.thrust_n[i].to_bits() != recorded.thrust_n[i].to_bits() {
            return Some(format!(
                "thruster {}: thrust {:?} N, recorded {:?} N",
                i + 1,
                replayed.thrust_n[i],
                recorded.thrust_n[i]
            ));
        }
        if replayed.azimuth_rad[i].to_bits() != recorded.azimuth_rad[i].to_bits() {
            return Some(format!(
                "thruster {}: azimuth {:?} rad, recorded {:?} rad",
                i + 1,
                replayed.azimuth_rad[i],
                recorded.azimuth_rad[i]
            ));
        }
    }
    None
}

/// Replays `file` — with the other files of its rotated run, if it is one of those, in order
/// (the run's files are given back in `files`); `overrides` (name, value) change parameters
/// from the start.
pub fn replay(
    file: &Path,
    overrides: &[(String, String)],
) -> anyhow::Result<(ReplayOutcome, Vec<PathBuf>)> {
    let (r, files) = Recording::read_run(file)?;
    Ok((replay_recording(&r, file, overrides)?, files))
}

fn replay_recording(
    r: &Recording,
    file: &Path,
    overrides: &[(String, String)],
) -> anyhow::Result<ReplayOutcome> {
    if r.cycle_inputs.is_empty() {
        bail!(
            "{}: no controller_cycle_inputs channel: recorded before replay existed, or without a controller",
            file.display()
        );
    }
    let first = r.cycle_inputs[0].cycle;
    if first != 1 {
        bail!(
            "{}: the recording starts at controller cycle {first}; a replay needs the run from its first cycle",
            file.display()
        );
    }
    let mut dp = controller_of(r, overrides).with_context(|| format!("{}", file.display()))?;
    // An external stage's replies are not recorded: its cycles cannot be repeated.
    let external_later = r.parameter_changes.iter().any(|c| {
        c.op == parameter_change_op::SET && read_fixed_str(&c.text) == controller::stage::EXTERNAL
    });
    let p = dp.params();
    if external_later
        || p.motion_controller == controller::stage::Choice::External
        || p.allocator == controller::stage::Choice::External
    {
        bail!(
            "{}: recorded with an external stage (another process answered its cycles); its replies are not in the recording, so a replay cannot repeat them",
            file.display()
        );
    }
    let states = by_seq(&r.states);
    let setpoints = by_seq(&r.setpoints);
    let feedback = by_seq(&r.feedback);
    let environment = by_seq(&r.environment);
    let commands: HashMap<u64, &ThrustCommand> =
        r.commands.iter().map(|c| (c.controller_cycle, c)).collect();
    let mut changes = r.parameter_changes.iter().peekable();
    let mut cycles = 0;
    for inp in &r.cycle_inputs {
        if inp.cycle != dp.cycle() + 1 {
            bail!(
                "controller cycle {} follows {} in the recording: cycles are missing",
                inp.cycle,
                dp.cycle()
            );
        }
        let mut applied = 0;
        while let Some(c) = changes.next_if(|c| c.cycle <= inp.cycle) {
            match c.op {
                parameter_change_op::SET => {
                    let name = read_fixed_str(&c.name);
                    let text = read_fixed_str(&c.text);
                    let input = if text.is_empty() {
                        ParamInput::Number(c.value)
                    } else {
                        ParamInput::Text(text)
                    };
                    dp.set_param(name, input).map_err(|why| {
                        anyhow::anyhow!(
                            "cycle {}: recorded change of {name} refused now: {why}",
                            c.cycle
                        )
                    })?;
                }
                parameter_change_op::RESET_ALARMS => dp.reset_alarms(),
                other => bail!("cycle {}: unknown parameter change op {other}", c.cycle),
            }
            applied += 1;
        }
        if applied != inp.parameter_changes {
            bail!(
                "cycle {}: {} parameter changes recorded for it, {applied} found",
                inp.cycle,
                inp.parameter_changes
            );
        }
        let out = dp.run_cycle(&CycleInputs {
            state: find(&states, inp.state_seq, "state", inp.cycle)?,
            setpoint: find(&setpoints, inp.setpoint_seq, "setpoint", inp.cycle)?,
            feedback: find(&feedback, inp.feedback_seq, "thruster feedback", inp.cycle)?,
            wind: find(&environment, inp.wind_seq, "environment", inp.cycle)?
                .map(WindMeasurement::from_truth),
            now_ns: inp.now_ns,
        });
        let Some(recorded) = commands.get(&inp.cycle) else {
            bail!("cycle {}: no recorded command", inp.cycle);
        };
        if let Some(what) = difference(&out.command, recorded) {
            return Ok(ReplayOutcome::Diverged {
                cycle: inp.cycle,
                vessel_time_s: recorded.header.vessel_time_s,
                what,
            });
        }
        cycles += 1;
    }
    Ok(ReplayOutcome::Identical { cycles })
}

#[cfg(test)]
mod tests {
    use super::{controller_of, difference};
    use recorder::Recording;
    use shared_types::ThrustCommand;

    #[test]
    fn a_recording_without_its_parameter_file_attached_names_it_instead_of_diverging() {
        let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut r = Recording::default();
        for (k, v) in [
            ("vessel", "config/vessels/shuttle_tanker.toml"),
            ("plant_config", "config/plant/shuttle_tanker.toml"),
            ("parameter_file", "config/controller/shuttle_tanker.toml"),
        ] {
            r.metadata
                .insert(k.into(), repo.join(v).display().to_string());
        }
        r.metadata.insert("controller_step_s".into(), "0.1".into());
        r.attachments.push(("environment.toml".into(), Vec::new()));
        let e = format!("{:#}", controller_of(&r, &[]).err().unwrap());
        assert!(
            e.contains("shuttle_tanker.toml` is not attached to the recording (attached: environment.toml)"),
            "{e}"
        );
        // Attached, it builds; a set run without a parameter file runs on the defaults.
        let text = std::fs::read(repo.join("config/controller/shuttle_tanker.toml")).unwrap();
        let name = r.metadata["parameter_file"].clone();
        r.attachments.push((name, text));
        assert!(controller_of(&r, &[]).is_ok());
        r.attachments.clear();
        r.metadata.remove("parameter_file");
        assert!(controller_of(&r, &[]).is_ok());
    }

    #[test]
    fn a_difference_names_the_thruster_from_1_with_exact_values() {
        let mut recorded = ThrustCommand {
            thruster_count: 4,
            ..Default::default()
        };
        recorded.thrust_n[2] = 1000.0;
        assert_eq!(difference(&recorded, &recorded), None);
        let mut replayed = recorded;
        replayed.thrust_n[2] = f64::from_bits(1000f64.to_bits() + 1);
        assert_eq!(
            difference(&replayed, &recorded).unwrap(),
            "thruster 3: thrust 1000.0000000000001 N, recorded 1000.0 N"
        );
    }
}
