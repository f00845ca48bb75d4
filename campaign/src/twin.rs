//! The simulated twin of a recorded run, and two runs side by side. A twin is a scenario built
//! from a recording: the same start pose, setpoints at the same vessel times, the same
//! parameter changes at the same times, the parameters and environment it recorded. Comparing
//! is done in full-scale units (basin recordings are full scale: the gateway Froude-scales
//! before it publishes).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use plant_sim::environment::EnvironmentConfig;
use recorder::Recording;
use serde::Serialize;
use shared_types::frames::angle_difference;
use shared_types::{parameter_change_op, read_fixed_str};

use crate::metrics::meets_allocation_criterion;
use crate::scenario::{Scenario, SetpointStep, StartPose, TimedParameterChange};
use crate::svg::line_plot;

/// An attachment named by the metadata key `key`, or called `fallback`.
fn attached<'a>(r: &'a Recording, key: &str, fallback: &str) -> Option<&'a [u8]> {
    let named = r.metadata.get(key).map(String::as_str);
    r.attachments
        .iter()
        .find(|(n, _)| Some(n.as_str()) == named || n == fallback)
        .map(|(_, d)| d.as_slice())
}

/// The twin scenario of `r`, and the parameter file it recorded (written to `params_out`).
pub fn twin_scenario(r: &Recording, source: &Path, params_out: &Path) -> anyhow::Result<Scenario> {
    let (Some(first), Some(last)) = (r.states.first(), r.states.last()) else {
        bail!(
            "{}: no vessel states recorded, nothing to twin",
            source.display()
        );
    };
    let t0 = first.header.vessel_time_s;
    let environment = match attached(r, "environment", "environment.toml") {
        Some(text) => {
            let text =
                std::str::from_utf8(text).context("the attached environment is not UTF-8")?;
            let env: EnvironmentConfig = toml::from_str(text)
                .with_context(|| format!("{}: the attached environment", source.display()))?;
            env
        }
        None => EnvironmentConfig::default(),
    };
    let params = attached(r, "parameter_file", "parameters.toml").with_context(|| {
        format!(
            "{}: no parameter file attached (a twin needs the parameters in force)",
            source.display()
        )
    })?;
    shared_types::files::write_atomically(params_out, params)
        .with_context(|| format!("writing {}", params_out.display()))?;
    let setpoints = r
        .setpoints
        .iter()
        .map(|s| SetpointStep {
            at_s: (s.header.vessel_time_s - t0).max(0.0),
            x_m: s.x_m,
            y_m: s.y_m,
            psi_deg: s.psi_rad.to_degrees(),
        })
        .collect();
    let mut parameter_changes = Vec::new();
    for c in &r.parameter_changes {
        if c.op != parameter_change_op::SET {
            continue;
        }
        let text = read_fixed_str(&c.text);
        parameter_changes.push(TimedParameterChange {
            at_s: (c.header.vessel_time_s - t0).max(0.0),
            name: read_fixed_str(&c.name).to_string(),
            value: if text.is_empty() {
                toml::Value::Float(c.value)
            } else {
                toml::Value::String(text.to_string())
            },
        });
    }
    // The recorded controller's step (a basin set's h may be one QTM frame of vessel time).
    let controller_step_s = match r.metadata.get("controller_step_s") {
        Some(v) => v.parse::<f64>().with_context(|| {
            format!(
                "{}: metadata controller_step_s `{v}` is not a number",
                source.display()
            )
        })?,
        None => crate::runner::CONTROLLER_STEP_S,
    };
    let duration_s = (last.header.vessel_time_s - t0 + controller_step_s).max(1.0);
    let name = r
        .metadata
        .get("scenario")
        .or(r.metadata.get("set"))
        .cloned()
        .unwrap_or_else(|| "recorded run".into());
    let sc = Scenario {
        name: format!("simulated twin of {name}"),
        duration_s,
        environment,
        setpoints,
        controller_params: Some(params_out.to_path_buf()),
        controller: Default::default(),
        transient_s: (0.5 * duration_s).min(300.0),
        parameter_changes,
        start: Some(StartPose {
            x_m: first.eta[0],
            y_m: first.eta[1],
            psi_deg: first.eta[5].to_degrees(),
        }),
        controller_step_s,
    };
    // What a scenario file is checked for (the recorded step among it).
    sc.validate(source)?;
    Ok(sc)
}

/// The Froude scale a basin run was recorded at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RecordedScale {
    pub lambda: f64,
    pub gamma: f64,
}

/// A basin run's scale, from its attached gateway file (`[scale]`); None for a simulation,
/// which is full scale throughout. A basin recording's states, commands and feedback are
/// already full scale (the gateway scales before it publishes); the scale says how its vessel
/// time relates to the basin's clock.
pub fn recorded_scale(r: &Recording) -> anyhow::Result<Option<RecordedScale>> {
    let Some(text) = attached(r, "gateway_config", "gateway.toml") else {
        return Ok(None);
    };
    let text = std::str::from_utf8(text).context("the attached gateway file is not UTF-8")?;
    let g = hw_gateway::config::GatewayConfig::parse(Path::new("attached gateway_config"), text)?;
    Ok(Some(RecordedScale {
        lambda: g.scale.lambda,
        gamma: g.scale.gamma,
    }))
}

/// One run's statistics over the compared span.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RunStats {
    /// Vessel (full-scale) time the run spans (s).
    pub vessel_time_s: f64,
    /// Set for a basin run.
    pub froude_scale: Option<RecordedScale>,
    pub samples: usize,
    pub mean_offset_m: f64,
    pub max_offset_m: f64,
    pub mean_abs_heading_deg: f64,
    pub max_abs_heading_deg: f64,
    pub mean_thrust_kn: Vec<f64>,
    pub allocation_within_criterion: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub labels: [String; 2],
    pub a: RunStats,
    pub b: RunStats,
    /// RMS and largest difference of position (m) and heading (deg) at the same vessel time.
    pub rms_position_difference_m: f64,
    pub max_position_difference_m: f64,
    pub rms_heading_difference_deg: f64,
    pub max_heading_difference_deg: f64,
}

/// Time from the start (s), north, east (m), heading (rad), offset (m), heading error (deg).
type TrackPoint = (f64, f64, f64, f64, f64, f64);
/// Named curves of a line plot.
type Series = Vec<(String, Vec<(f64, f64)>)>;

/// One point per telemetry sample with its state.
fn track(r: &Recording) -> Vec<TrackPoint> {
    let t0 = r
        .states
        .first()
        .map(|s| s.header.vessel_time_s)
        .unwrap_or(0.0);
    r.telemetry_with_states()
        .map(|(t, s)| {
            (
                s.header.vessel_time_s - t0,
                s.eta[0],
                s.eta[1],
                s.eta[5],
                (s.eta[0] - t.setpoint[0]).hypot(s.eta[1] - t.setpoint[1]),
                angle_difference(s.eta[5], t.setpoint[2]).to_degrees(),
            )
        })
        .collect()
}

fn stats(r: &Recording, skip_s: f64, thrusters: usize) -> anyhow::Result<RunStats> {
    let tr = track(r);
    let kept: Vec<_> = tr.iter().filter(|p| p.0 >= skip_s).collect();
    let n = kept.len().max(1) as f64;
    let t0 = r
        .states
        .first()
        .map(|s| s.header.vessel_time_s)
        .unwrap_or(0.0);
    let cmds: Vec<_> = r
        .commands
        .iter()
        .filter(|c| c.header.vessel_time_s - t0 >= skip_s)
        .collect();
    let within = r
        .telemetry
        .iter()
        .filter(|t| t.header.vessel_time_s - t0 >= skip_s)
        .map(|t| meets_allocation_criterion(t.tau_demanded, t.tau_achieved) as usize as f64)
        .collect::<Vec<_>>();
    Ok(RunStats {
        vessel_time_s: match (r.states.first(), r.states.last()) {
            (Some(a), Some(b)) => b.header.vessel_time_s - a.header.vessel_time_s,
            _ => 0.0,
        },
        froude_scale: recorded_scale(r)?,
        samples: kept.len(),
        mean_offset_m: kept.iter().map(|p| p.4).sum::<f64>() / n,
        max_offset_m: kept.iter().map(|p| p.4).fold(0.0, f64::max),
        mean_abs_heading_deg: kept.iter().map(|p| p.5.abs()).sum::<f64>() / n,
        max_abs_heading_deg: kept.iter().map(|p| p.5.abs()).fold(0.0, f64::max),
        mean_thrust_kn: (0..thrusters)
            .map(|i| {
                cmds.iter().map(|c| c.thrust_n[i] / 1e3).sum::<f64>() / cmds.len().max(1) as f64
            })
            .collect(),
        allocation_within_criterion: within.iter().sum::<f64>() / within.len().max(1) as f64,
    })
}

/// How a run's numbers came to be full scale, for the report.
fn scale_line(label: &str, s: &RunStats) -> String {
    match s.froude_scale {
        Some(f) => format!(
            "- {label}: a basin run at 1:{} (γ = {}), compared at full scale as its gateway published it; its {:.0} s of vessel time are {:.1} s in the basin.\n",
            f.lambda,
            f.gamma,
            s.vessel_time_s,
            s.vessel_time_s / f.lambda.sqrt()
        ),
        None => format!(
            "- {label}: a simulation at full scale, {:.0} s of vessel time.\n",
            s.vessel_time_s
        ),
    }
}

/// Compares `a` and `b` (labels, e.g. basin and sim) from `skip_s` into each, writing
/// `comparison.md`, `comparison.json` and plots into `out`.
pub fn compare(
    a: &Recording,
    b: &Recording,
    labels: [&str; 2],
    thruster_names: &[String],
    skip_s: f64,
    out: &Path,
) -> anyhow::Result<Comparison> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let (ta, tb) = (track(a), track(b));
    if ta.is_empty() || tb.is_empty() {
        bail!("a run to compare has no telemetry with states");
    }
    // b at a's times, linearly between its samples.
    let at = |t: f64| -> Option<(f64, f64, f64)> {
        let k = tb.partition_point(|p| p.0 < t);
        if k == 0 || k >= tb.len() {
            return (k < tb.len() && (tb[k].0 - t).abs() < 1e-6)
                .then(|| (tb[k].1, tb[k].2, tb[k].3));
        }
        let (p, q) = (tb[k - 1], tb[k]);
        let w = (t - p.0) / (q.0 - p.0).max(1e-9);
        Some((
            p.1 + w * (q.1 - p.1),
            p.2 + w * (q.2 - p.2),
            p.3 + w * angle_difference(q.3, p.3),
        ))
    };
    let (mut n, mut sp, mut mp, mut sh, mut mh) = (0usize, 0.0, 0.0f64, 0.0, 0.0f64);
    for p in ta.iter().filter(|p| p.0 >= skip_s) {
        if let Some((x, y, psi)) = at(p.0) {
            let dp = (p.1 - x).hypot(p.2 - y);
            let dh = angle_difference(p.3, psi).to_degrees().abs();
            n += 1;
            sp += dp * dp;
            sh += dh * dh;
            mp = mp.max(dp);
            mh = mh.max(dh);
        }
    }
    let c = Comparison {
        labels: [labels[0].to_string(), labels[1].to_string()],
        a: stats(a, skip_s, thruster_names.len())?,
        b: stats(b, skip_s, thruster_names.len())?,
        rms_position_difference_m: (sp / n.max(1) as f64).sqrt(),
        max_position_difference_m: mp,
        rms_heading_difference_deg: (sh / n.max(1) as f64).sqrt(),
        max_heading_difference_deg: mh,
    };
    let both = |f: &dyn Fn(&TrackPoint) -> (f64, f64)| -> Series {
        vec![
            (labels[0].to_string(), ta.iter().map(f).collect::<Vec<_>>()),
            (labels[1].to_string(), tb.iter().map(f).collect()),
        ]
    };
    let plots: [(&str, &str, &str, &str, Series); 3] = [
        (
            "trajectory.svg",
            "Trajectory (north up)",
            "east (m)",
            "north (m)",
            both(&|p| (p.2, p.1)),
        ),
        (
            "offset.svg",
            "Offset from the setpoint",
            "time from the start (s)",
            "m",
            both(&|p| (p.0, p.4)),
        ),
        (
            "heading.svg",
            "Heading error",
            "time from the start (s)",
            "deg",
            both(&|p| (p.0, p.5)),
        ),
    ];
    for (file, title, x, y, series) in &plots {
        shared_types::files::write_atomically(out.join(file), line_plot(title, x, y, series))?;
    }
    let thrust: Series = [(labels[0], a), (labels[1], b)]
        .iter()
        .flat_map(|(l, r)| {
            let t0 = r
                .states
                .first()
                .map(|s| s.header.vessel_time_s)
                .unwrap_or(0.0);
            thruster_names.iter().enumerate().map(move |(i, name)| {
                (
                    format!("{l}: {name}"),
                    r.commands
                        .iter()
                        .map(|c| (c.header.vessel_time_s - t0, c.thrust_n[i] / 1e3))
                        .collect(),
                )
            })
        })
        .collect();
    shared_types::files::write_atomically(
        out.join("thrust.svg"),
        line_plot(
            "Thrust per thruster",
            "time from the start (s)",
            "kN",
            &thrust,
        ),
    )?;
    let mut md = format!("# {} beside {}\n\nComputed by `holdfast report --compare` (full-scale units; the first {skip_s:.0} s of each left out of the statistics).\n\n{}{}\n![trajectory](trajectory.svg)\n\n![offset](offset.svg) ![heading](heading.svg)\n\n![thrust](thrust.svg)\n\n| | {} | {} | difference |\n|---|---|---|---|\n", labels[0], labels[1], scale_line(labels[0], &c.a), scale_line(labels[1], &c.b), labels[0], labels[1]);
    let row = |md: &mut String, name: &str, x: f64, y: f64, unit: &str| {
        let _ = writeln!(md, "| {name} ({unit}) | {x:.3} | {y:.3} | {:.3} |", x - y);
    };
    row(
        &mut md,
        "mean offset",
        c.a.mean_offset_m,
        c.b.mean_offset_m,
        "m",
    );
    row(
        &mut md,
        "max offset",
        c.a.max_offset_m,
        c.b.max_offset_m,
        "m",
    );
    row(
        &mut md,
        "mean absolute heading error",
        c.a.mean_abs_heading_deg,
        c.b.mean_abs_heading_deg,
        "°",
    );
    row(
        &mut md,
        "max absolute heading error",
        c.a.max_abs_heading_deg,
        c.b.max_abs_heading_deg,
        "°",
    );
    for (i, name) in thruster_names.iter().enumerate() {
        row(
            &mut md,
            &format!("mean thrust {name}"),
            c.a.mean_thrust_kn[i],
            c.b.mean_thrust_kn[i],
            "kN",
        );
    }
    row(
        &mut md,
        "within the allocation criterion",
        100.0 * c.a.allocation_within_criterion,
        100.0 * c.b.allocation_within_criterion,
        "%",
    );
    let _ = writeln!(md, "\nAt the same time from the start: position differs by {:.3} m RMS ({:.3} m at most), heading by {:.3}° RMS ({:.3}° at most).", c.rms_position_difference_m, c.max_position_difference_m, c.rms_heading_difference_deg, c.max_heading_difference_deg);
    shared_types::files::write_atomically(out.join("comparison.md"), md)?;
    shared_types::files::write_atomically(
        out.join("comparison.json"),
        serde_json::to_string_pretty(&c)?,
    )?;
    Ok(c)
}

/// The twin's own files in `out`: its scenario's parameter file and its recording.
pub fn twin_files(out: &Path) -> (PathBuf, PathBuf) {
    (out.join("twin-parameters.toml"), out.join("twin.mcap"))
}
