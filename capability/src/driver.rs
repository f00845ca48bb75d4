//! `holdfast capability` for Levels 1 and 2: load the files, run, write the report.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use plant_sim::environment::EnvironmentConfig;
use plant_sim::mean_loads::MeanLoadModel;
use plant_sim::plant::PlantFiles;
use shared_types::config::VesselConfig;

use crate::level1_loads::Level1Hull;
use crate::quasi_static::{
    consequences, run, Level, LoadModel, QuasiStaticInputs, QuasiStaticResult,
};
use crate::report::{write_quasi_static, RunInfo};
use crate::thrust::{interaction_sectors, BETA_MISC};

/// Inputs of a quasi-static capability run.
pub struct QuasiStaticRun {
    pub vessel: PathBuf,
    pub plant: PathBuf,
    /// Level 2 also runs Level 1 beside it (the standard asks for the comparison).
    pub level: Level,
    pub step_deg: f64,
    pub threads: usize,
    /// The consequence analysis' environment file (None: no consequence analysis).
    pub consequence_environment: Option<PathBuf>,
    pub consequence_factor: f64,
    pub drift_off_s: f64,
    pub out: PathBuf,
}

fn method_notes(vessel: &VesselConfig) -> anyhow::Result<String> {
    let mut md = String::from("\n### Method\n\n- Loads, nominal thrust and losses as DNV-ST-0111 (2016 formulas; the load formulas are unchanged in 2021): 1.25 × (wind + current + wave drift) balanced in surge, sway and yaw at once; thrust η1 η2 (D P_B η_M)^(2/3) × β_misc ");
    let _ = writeln!(md, "{BETA_MISC} × β_vent (2016 ventilation formula, Φ of the shaft submergence). Level 2: the vessel file's ratings with the same losses.");
    md += "- Allocation: the controller's own QP allocator (the one in the DP loop), stepped to its static fixed point from several starts; a direction holds a row when every row of the balance is met within 1 % (floors 1 kN, 50 kN·m).\n";
    md += "- Limiting wind speed: bisection between the rows of the number and the next, Hs, Tp and current linear in the wind speed between them (the standard leaves this open).\n";
    md += "- Moments about the vessel's reference point (the Level 1 lever arms taken from it as from Lpp/2).\n";
    md += "- Not modelled: rudders (the vessel file has none), the power plant (no 10 % hotel reserve, no battery), thruster-hull (skeg) interaction.\n";
    let sectors = interaction_sectors(vessel, &vec![false; vessel.thrusters.len()])?;
    let listed: Vec<String> = vessel
        .thrusters
        .iter()
        .zip(&sectors)
        .filter(|(_, s)| !s.is_empty())
        .map(|(t, s)| {
            format!(
                "{} {:.1}° to {:.1}°",
                t.name,
                s[0][0].to_degrees(),
                s[0][1].to_degrees()
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "- Forbidden zones, intact (azimuth of the thrust, from the bow towards starboard): {}. Thruster-thruster interaction per [3.1.11]: a jet onto a working non-tunnel thruster closer than 15 D is forbidden within atan(0.1 + D/s); onto a dead one, the narrower reduced-thrust sector is forbidden (conservative).",
        if listed.is_empty() { "none".into() } else { listed.join("; ") }
    );
    Ok(md)
}

pub fn run_quasi_static_report(args: &QuasiStaticRun) -> anyhow::Result<Vec<QuasiStaticResult>> {
    let start = Instant::now();
    let f = PlantFiles::load(&args.vessel, &args.plant, None)?;
    let inputs = |level| QuasiStaticInputs {
        vessel: &f.vessel,
        plant: &f.config,
        db: &f.db,
        level,
        step_deg: args.step_deg,
        threads: args.threads,
    };
    let mut results = vec![run(&inputs(Level::One))?];
    if args.level == Level::Two {
        results.push(run(&inputs(Level::Two))?);
    }
    let hull = Level1Hull::from_vessel(&f.vessel, &f.config.wind)?;
    let l2 = LoadModel::Project(MeanLoadModel::new(&f.vessel, &f.config, &f.db));
    let consequence = match &args.consequence_environment {
        Some(file) => Some(consequences(
            &inputs(Level::Two),
            &EnvironmentConfig::load(file)?,
            &display_name(file),
            args.consequence_factor,
            args.drift_off_s,
        )?),
        None => None,
    };
    let info = RunInfo {
        vessel_file: display_name(&args.vessel),
        plant_file: display_name(&args.plant),
        version: env!("CARGO_PKG_VERSION").into(),
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    write_quasi_static(
        &args.out,
        &info,
        &results,
        (args.level == Level::Two).then_some((&hull, &l2)),
        consequence.as_ref(),
        &method_notes(&f.vessel)?,
    )?;
    Ok(results)
}

/// A path as the user gave it (relative paths stay relative, so reports are portable).
pub fn display_name(p: &Path) -> String {
    p.display().to_string()
}
