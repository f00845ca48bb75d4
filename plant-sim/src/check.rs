//! `holdfast plant check`: the plant beside numbers that do not come from its own code path —
//! hand calculations, physical limits, the frequency domain of the same data, spectral
//! integrals — so that a user who brings their own WAMIT files sees at once whether the data
//! and the time-domain model can be trusted. Each check is a row: the model's number, the
//! reference, the tolerance, pass or fail. A load table per direction completes it.
//!
//! The hydrostatic hand calculation needs the waterplane coefficient and KB, BM_T of the hull;
//! they are read from `metadata.toml` beside the WAMIT files (the bundled generator writes it:
//! `waterplane_coefficient`, `kb_m`, `bm_t_m`). Without it those rows say so and are skipped.

use std::f64::consts::PI;
use std::path::Path;

use nalgebra::{Complex, Matrix6, Vector6};
use serde::Serialize;
use shared_types::config::VesselConfig;
use shared_types::frames::{ned_to_body_planar, wrap_to_pi};
use vessel_model::hydro::{heading_weights, DriftSource, Symmetry};
use vessel_model::{rigid_body_mass, HydroDatabase};

use crate::config::PlantConfig;
use crate::cummins::{natural_frequency, CumminsModel};
use crate::environment::waves::WaveField;
use crate::environment::{EnvironmentConfig, WaveConditions};
use crate::plant::Plant;

/// One check: the model's value against an independent reference.
#[derive(Debug, Clone, Serialize)]
pub struct CheckRow {
    pub group: &'static str,
    pub item: String,
    pub model: f64,
    pub reference: f64,
    pub unit: &'static str,
    /// Allowed relative difference (or, for sign checks, 0 and `pass` says it).
    pub tolerance: f64,
    pub pass: bool,
    /// Where the reference comes from.
    pub reference_source: &'static str,
}

/// Mean loads on the vessel at heading 0 with the environment going towards `direction_deg`.
#[derive(Debug, Clone, Serialize)]
pub struct LoadRow {
    pub direction_deg: f64,
    /// [X (kN), Y (kN), N (kN·m)] in {b}.
    pub wind_kn: [f64; 3],
    pub current_kn: [f64; 3],
    pub wave_drift_kn: [f64; 3],
}

#[derive(Debug, Clone, Serialize)]
pub struct PlantCheck {
    pub rows: Vec<CheckRow>,
    pub loads: Vec<LoadRow>,
    /// Notes on rows that could not be computed.
    pub skipped: Vec<String>,
    /// What the data cover and what the loader did with them: headings (mirrored or not),
    /// frequency ranges and cut-off, drift source, gravity terms, asymmetry.
    pub notes: Vec<String>,
}

impl PlantCheck {
    pub fn failures(&self) -> usize {
        self.rows.iter().filter(|r| !r.pass).count()
    }

    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<14} {:<46} {:>14} {:>14} {:>8} {:>6}  reference\n",
            "group", "item", "model", "reference", "diff", ""
        );
        for r in &self.rows {
            let diff = if r.reference != 0.0 {
                format!(
                    "{:+.1} %",
                    100.0 * (r.model - r.reference) / r.reference.abs()
                )
            } else {
                "-".into()
            };
            s += &format!(
                "{:<14} {:<46} {:>14} {:>14} {:>8} {:>6}  {}\n",
                r.group,
                format!("{} ({})", r.item, r.unit),
                fmt(r.model),
                fmt(r.reference),
                diff,
                if r.pass { "ok" } else { "FAIL" },
                r.reference_source
            );
        }
        for n in &self.skipped {
            s += &format!("skipped: {n}\n");
        }
        for n in &self.notes {
            s += &format!("data: {n}\n");
        }
        s += "\nmean loads at heading 0, environment going towards (kN, kN·m)\n";
        s += &format!(
            "{:>6} {:>28} {:>28} {:>28}\n",
            "dir", "wind X / Y / N", "current X / Y / N", "wave drift X / Y / N"
        );
        for l in &self.loads {
            let f = |v: &[f64; 3]| format!("{:.1} / {:.1} / {:.0}", v[0], v[1], v[2]);
            s += &format!(
                "{:>5.0}° {:>28} {:>28} {:>28}\n",
                l.direction_deg,
                f(&l.wind_kn),
                f(&l.current_kn),
                f(&l.wave_drift_kn)
            );
        }
        s += &format!("\n{} checks, {} failed\n", self.rows.len(), self.failures());
        s
    }
}

fn fmt(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-2) {
        format!("{v:.4e}")
    } else {
        format!("{v:.4}")
    }
}

fn row(
    group: &'static str,
    item: impl Into<String>,
    model: f64,
    reference: f64,
    unit: &'static str,
    tolerance: f64,
    reference_source: &'static str,
) -> CheckRow {
    let pass = model.is_finite()
        && (model - reference).abs() <= tolerance * reference.abs().max(f64::MIN_POSITIVE);
    CheckRow {
        group,
        item: item.into(),
        model,
        reference,
        unit,
        tolerance,
        pass,
        reference_source,
    }
}

/// What the hull's generator says about it (optional `metadata.toml` beside the WAMIT files).
#[derive(Debug, Clone, Copy, Default)]
pub struct HullMetadata {
    pub waterplane_coefficient: Option<f64>,
    pub kb_m: Option<f64>,
    pub bm_t_m: Option<f64>,
}

impl HullMetadata {
    /// Reads `metadata.toml` in the folder of the WAMIT files; missing file or keys are None.
    pub fn beside(wamit_stem: &Path) -> Self {
        let file = wamit_stem
            .parent()
            .unwrap_or(Path::new("."))
            .join("metadata.toml");
        let Ok(text) = std::fs::read_to_string(file) else {
            return Self::default();
        };
        let Ok(t) = text.parse::<toml::Table>() else {
            return Self::default();
        };
        let f = |k: &str| t.get(k).and_then(|v| v.as_float());
        Self {
            waterplane_coefficient: f("waterplane_coefficient"),
            kb_m: f("kb_m"),
            bm_t_m: f("bm_t_m"),
        }
    }
}

/// Everything the checks need.
pub struct CheckInputs<'a> {
    pub vessel: &'a VesselConfig,
    pub config: &'a PlantConfig,
    pub db: &'a HydroDatabase,
    /// The sea state, wind and current of the drift and load rows (waves needed for drift).
    pub environment: &'a EnvironmentConfig,
    pub hull: HullMetadata,
}

/// The time step the checks run the time-domain model at.
pub const DT_S: f64 = 0.05;

/// Why the check could not run to the end.
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error(transparent)]
    Model(#[from] crate::cummins::ModelError),
    #[error(transparent)]
    Plant(#[from] crate::plant::PlantError),
    #[error("{0}: the free decay did not oscillate")]
    NoOscillation(&'static str),
    #[error("{0}: no coupled natural mode (M_RB + A(ω) not positive definite, or no restoring)")]
    NoMode(&'static str),
    #[error("singular RAO system at {0} rad/s")]
    SingularRao(f64),
    #[error(
        "regular wave {omega_rad_s} rad/s: the moored hull's heading wandered to {heading_deg:.2}°"
    )]
    HeadingWandered { omega_rad_s: f64, heading_deg: f64 },
}

pub fn run(inp: &CheckInputs<'_>) -> Result<PlantCheck, CheckError> {
    let mut out = PlantCheck {
        rows: Vec::new(),
        loads: Vec::new(),
        skipped: Vec::new(),
        notes: Vec::new(),
    };
    let model = CumminsModel::new(
        inp.vessel,
        inp.db,
        &inp.config.radiation,
        &inp.config.damping,
        DT_S,
    )?;
    coverage(inp, &mut out);
    hydrostatics(inp, &mut out);
    let decay_error = natural_periods(inp, &model, &mut out)?;
    symmetry(inp, &mut out);
    radiation(inp, &model, &mut out);
    raos(inp, &model, decay_error, &mut out)?;
    drift(inp, &mut out)?;
    current(inp, &mut out)?;
    loads(inp, &mut out);
    Ok(out)
}

/// Headings (rad, {b}) as a short text: first … last every step when regular.
fn heading_list(hs: &[f64]) -> String {
    let d: Vec<f64> = hs.iter().map(|h| h.to_degrees()).collect();
    let n = d.len();
    let step = if n > 1 { d[1] - d[0] } else { 0.0 };
    if n > 2 && d.windows(2).all(|p| ((p[1] - p[0]) - step).abs() < 1e-6) {
        format!(
            "{n} headings {:.0}° … {:.0}° every {step:.1}°",
            d[0],
            d[n - 1]
        )
    } else {
        let list: Vec<String> = d.iter().map(|x| format!("{x:.1}")).collect();
        format!("{n} headings {}°", list.join(", "))
    }
}

fn coverage(inp: &CheckInputs<'_>, out: &mut PlantCheck) {
    let db = inp.db;
    let cov = &db.coverage;
    let how = |mirrored: bool| {
        if mirrored {
            format!(
                "mirrored from one side, symmetry {}",
                cov.symmetry_basis.unwrap_or("declared")
            )
        } else {
            "as given".to_string()
        }
    };
    out.notes.push(format!(
        "excitation: {} (relative, {{b}}: towards, 0° along +x, 90° towards starboard), {}",
        heading_list(&db.headings_rad),
        how(cov.excitation_mirrored)
    ));
    match (db.drift_source, &db.drift_file) {
        (DriftSource::None, _) | (_, None) => out.notes.push(
            "drift: none (hydrodynamics.drift_source = \"none\"): no wave drift in the plant"
                .into(),
        ),
        (source, Some(f)) => out.notes.push(format!(
            "drift: {} ({}), {}, {}",
            source.name(),
            f.display(),
            heading_list(&db.drift_headings_rad),
            how(cov.drift_mirrored)
        )),
    }
    let range = |ws: &[f64]| format!("{:.3}–{:.3} rad/s ({})", ws[0], ws[ws.len() - 1], ws.len());
    let mut f = format!(
        "frequencies: radiation {}, excitation {}",
        range(&db.omegas),
        range(&db.excitation_omegas)
    );
    if db.drift_file.is_some() {
        f += &format!(", drift {}", range(&db.drift_omegas));
    }
    match cov.omega_max_rad_s {
        Some(w) => {
            f += &format!(
                "; cut at hydrodynamics.omega_max_rad_s = {w} rad/s: dropped {} radiation, {} excitation, {} drift frequencies (data went to {:.3}, {:.3}, {:.3} rad/s)",
                cov.dropped[0],
                cov.dropped[1],
                cov.dropped[2],
                cov.highest_in_data[0],
                cov.highest_in_data[1],
                cov.highest_in_data[2]
            )
        }
        None => f += "; no cut-off (hydrodynamics.omega_max_rad_s not set)",
    }
    out.notes.push(f);
    let m = &inp.vessel.mass;
    out.notes.push(if cov.gravity_added {
        format!(
            "restoring: gravity terms added from the vessel file (hydrodynamics.hst_includes_gravity = false): C44, C55 += m g z_G = {:.4e} N·m/rad",
            m.mass_kg * db.g * m.cog_m[2]
        )
    } else {
        "restoring: the .hst includes the gravity terms (hydrodynamics.hst_includes_gravity, default true)".into()
    });
    out.notes.extend(db.warnings.iter().cloned());
}

/// Largest port/starboard difference of the data as given: X_k(−β) against σ_k X_k(β)
/// (σ = −1 for sway, roll, yaw) and likewise the drift (sway and yaw change sign), relative to
/// each mode's largest value in the table, over every pair ±β the grids hold. Returns it with
/// where it is, or None without pairs.
pub fn port_starboard_difference(db: &HydroDatabase) -> Option<(f64, String)> {
    fn pairs(hs: &[f64]) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for (i, a) in hs.iter().enumerate() {
            for (j, b) in hs.iter().enumerate() {
                if *a > 1e-9 && *a < PI - 1e-9 && wrap_to_pi(a + b).abs() < 1e-6 {
                    p.push((i, j));
                }
            }
        }
        p
    }
    let mut worst: Option<(f64, String)> = None;
    let mut note = |d: f64, what: String| {
        if worst.as_ref().is_none_or(|w| d > w.0) {
            worst = Some((d, what));
        }
    };
    let names = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
    let ex = pairs(&db.headings_rad);
    for k in 0..6 {
        let sign = if k % 2 == 1 { -1.0 } else { 1.0 };
        let peak = vessel_model::hydro::excitation_peak(&db.excitation, k);
        if peak == 0.0 {
            continue;
        }
        for (w, rowv) in db.excitation_omegas.iter().zip(&db.excitation) {
            for (i, j) in &ex {
                let d = (rowv[*j][k] - rowv[*i][k] * sign).norm() / peak;
                note(
                    d,
                    format!(
                        "{} excitation, ω {w:.2} rad/s, β ±{:.0}°",
                        names[k],
                        db.headings_rad[*i].to_degrees()
                    ),
                );
            }
        }
    }
    let dr = pairs(&db.drift_headings_rad);
    for (k, sign, name) in [(0, 1.0, "surge"), (1, -1.0, "sway"), (2, -1.0, "yaw")] {
        let peak = db
            .drift
            .iter()
            .flatten()
            .map(|d| d[k].abs())
            .fold(0.0, f64::max);
        if peak == 0.0 {
            continue;
        }
        for (w, rowv) in db.drift_omegas.iter().zip(&db.drift) {
            for (i, j) in &dr {
                let d = (rowv[*j][k] - rowv[*i][k] * sign).abs() / peak;
                note(
                    d,
                    format!(
                        "{name} drift, ω {w:.2} rad/s, β ±{:.0}°",
                        db.drift_headings_rad[*i].to_degrees()
                    ),
                );
            }
        }
    }
    worst
}

/// Relative port/starboard difference below which the data are symmetric (2 % of a mode's
/// largest value: panel noise on a symmetric mesh stays well below).
const SYMMETRY_TOLERANCE: f64 = 0.02;

fn symmetry(inp: &CheckInputs<'_>, out: &mut PlantCheck) {
    let cov = &inp.db.coverage;
    if cov.excitation_mirrored && cov.drift_mirrored {
        out.notes.push(
            "port/starboard: symmetric by construction (both tables mirrored from one side)".into(),
        );
        return;
    }
    let Some((d, at)) = port_starboard_difference(inp.db) else {
        out.notes
            .push("port/starboard: the headings hold no ±β pairs to compare".into());
        return;
    };
    let declared = inp.config.hydrodynamics.symmetry;
    if d <= SYMMETRY_TOLERANCE || declared == Some(Symmetry::PortStarboard) {
        out.rows.push(CheckRow {
            group: "symmetry",
            item: format!("port/starboard: largest ±β difference ({at})"),
            model: d,
            reference: 0.0,
            unit: "of the mode's largest",
            tolerance: SYMMETRY_TOLERANCE,
            pass: d <= SYMMETRY_TOLERANCE,
            reference_source: "mirror image: sway, roll, yaw (and their drift) change sign",
        });
    } else {
        out.notes.push(format!(
            "port/starboard: the data are asymmetric: ±β differ by up to {:.1} % of the mode's largest value ({at})",
            100.0 * d
        ));
    }
}

fn hydrostatics(inp: &CheckInputs<'_>, out: &mut PlantCheck) {
    let (rho, g) = (inp.db.rho, inp.db.g);
    let d = &inp.vessel.main_dimensions;
    let volume = inp.vessel.mass.mass_kg / rho;
    match inp.hull.waterplane_coefficient {
        Some(cwp) => out.rows.push(row(
            "hydrostatics",
            "C33 heave stiffness",
            inp.db.restoring[(2, 2)],
            rho * g * cwp * d.lpp_m * d.beam_m,
            "N/m",
            0.02,
            "ρ g A_wp, A_wp = Cwp L B (hull metadata)",
        )),
        None => out
            .skipped
            .push("C33: no waterplane_coefficient in metadata.toml beside the data".into()),
    }
    match (inp.hull.kb_m, inp.hull.bm_t_m) {
        (Some(kb), Some(bm)) => {
            let kg = d.draught_m - inp.vessel.mass.cog_m[2];
            out.rows.push(row(
                "hydrostatics",
                format!("C44 roll stiffness (GM_T {:.2} m)", kb + bm - kg),
                inp.db.restoring[(3, 3)],
                rho * g * volume * (kb + bm - kg),
                "N·m/rad",
                0.03,
                "ρ g ∇ (KB + BM_T − KG), KG from the vessel file",
            ));
            // The same comparison in metres: the data's GM_T (C44 / m g, the gravity terms
            // included as the plant uses them) against the vessel file's.
            out.rows.push(row(
                "hydrostatics",
                "GM_T implied by the data, C44 / (m g)",
                inp.db.restoring[(3, 3)] / (inp.vessel.mass.mass_kg * g),
                kb + bm - kg,
                "m",
                0.03,
                "KB + BM_T (hull metadata) − KG (vessel file)",
            ));
        }
        _ => out
            .skipped
            .push("C44: no kb_m / bm_t_m in metadata.toml beside the data".into()),
    }
}

/// Period from the zero crossings of a decaying oscillation (mean of the first few).
pub fn crossing_period(x: &[f64], dt: f64) -> Option<f64> {
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] > 0.0 && x[i] <= 0.0 || x[i - 1] < 0.0 && x[i] >= 0.0 {
            crossings.push((i - 1) as f64 * dt + dt * x[i - 1] / (x[i - 1] - x[i]));
        }
    }
    if crossings.len() < 4 {
        return None;
    }
    let n = crossings.len().min(7);
    Some(2.0 * (crossings[n - 1] - crossings[0]) / (n - 1) as f64)
}

/// Free decay of DOF k from `initial`: the period of the time-domain model.
pub fn free_decay_period(model: &CumminsModel, k: usize, initial: f64) -> Option<f64> {
    let mut m = model.clone();
    m.eta[k] = initial;
    let mut x = Vec::new();
    for _ in 0..(150.0 / m.dt_s()) as usize {
        m.step([0.0; 6]);
        x.push(m.eta[k]);
    }
    crossing_period(&x, m.dt_s())
}

/// The natural frequency of the mode dominated by DOF `k`, coupled through the whole 6×6:
/// ω with det(C − ω²(M_RB + A(ω))) = 0. Fixed-point iteration on ω from the single-DOF
/// value: at each ω the generalised symmetric eigenproblem C x = λ (M_RB + A(ω)) x (by the
/// Cholesky factor of the inertia), taking the eigenvalue whose mode has the largest share of
/// its kinetic energy in DOF k. `c` is the plant's restoring (heave, roll, pitch). Returns ω
/// and that share; None when the iteration does not converge.
pub fn coupled_natural_frequency(
    db: &HydroDatabase,
    mrb: &Matrix6<f64>,
    c: &Matrix6<f64>,
    k: usize,
) -> Option<(f64, f64)> {
    let c = (c + c.transpose()) * 0.5;
    let mut w = natural_frequency(db, mrb, k);
    let mut share = 0.0;
    // Not converged in 100 steps (two close modes trading places): no answer, rather than
    // whichever of them the last step picked.
    let mut converged = false;
    for _ in 0..100 {
        let m = mrb + db.added_mass_at(w);
        let m = (m + m.transpose()) * 0.5;
        let l = m.cholesky()?.l();
        let li = l.try_inverse()?;
        let s = li * c * li.transpose();
        let e = ((s + s.transpose()) * 0.5).symmetric_eigen();
        let mut best = None;
        for n in 0..6 {
            if e.eigenvalues[n] <= 0.0 {
                continue;
            }
            let x = li.transpose() * e.eigenvectors.column(n);
            let energy: f64 = (0..6).map(|i| x[i] * x[i] * m[(i, i)]).sum();
            let f = x[k] * x[k] * m[(k, k)] / energy;
            if best.is_none_or(|(_, b)| f > b) {
                best = Some((e.eigenvalues[n].sqrt(), f));
            }
        }
        let (next, f) = best?;
        share = f;
        converged = (next - w).abs() <= 1e-12 * w;
        w = next;
        if converged {
            break;
        }
    }
    converged.then_some((w, share))
}

/// Returns, per DOF (heave, roll, pitch; 0 elsewhere), the relative difference of the
/// free-decay period from the coupled one: how far the time-domain model puts that resonance.
fn natural_periods(
    inp: &CheckInputs<'_>,
    model: &CumminsModel,
    out: &mut PlantCheck,
) -> Result<[f64; 6], CheckError> {
    let mut decay_error = [0.0; 6];
    let mrb = rigid_body_mass(inp.vessel);
    let gm = match (inp.hull.kb_m, inp.hull.bm_t_m) {
        (Some(kb), Some(bm)) => {
            Some(kb + bm - (inp.vessel.main_dimensions.draught_m - inp.vessel.mass.cog_m[2]))
        }
        _ => None,
    };
    for (k, initial, what) in [
        (2usize, 0.5, "heave"),
        (3, 5f64.to_radians(), "roll"),
        (4, 0.5f64.to_radians(), "pitch"),
    ] {
        let (w, share) = coupled_natural_frequency(inp.db, &mrb, model.restoring(), k)
            .ok_or(CheckError::NoMode(what))?;
        let coupled = 2.0 * PI / w;
        let decay = free_decay_period(model, k, initial).ok_or(CheckError::NoOscillation(what))?;
        decay_error[k] = (decay - coupled).abs() / coupled;
        out.rows.push(row(
            "natural period",
            format!("{what}, free decay of the time-domain model"),
            decay,
            coupled,
            "s",
            0.02,
            "coupled 6×6 eigenproblem of the same data",
        ));
        // The coupled period beside the single-DOF estimate, which knows nothing of the
        // coupling: for roll with the hydrostatic GM_T (hull metadata, vessel KG) when known.
        // Coupling moves the period by a few per cent (on the bundled tanker sway–roll
        // inertia coupling shortens roll by 1.7 %, 11.16 s against 11.35 s), hence 5 %.
        let w1 = natural_frequency(inp.db, &mrb, k);
        let inertia = mrb[(k, k)] + inp.db.added_mass_at(w1)[(k, k)];
        let (stiffness, source) = match (k, gm) {
            (3, Some(gm)) => (
                inp.vessel.mass.mass_kg * inp.db.g * gm,
                "2π √((M44 + A44(ω)) / (m g GM_T)), single DOF, GM_T from hull metadata and KG",
            ),
            _ => (
                inp.db.restoring[(k, k)],
                "2π √((M_kk + A_kk(ω)) / C_kk), single DOF",
            ),
        };
        let single = 2.0 * PI * (inertia / stiffness).sqrt();
        out.rows.push(row(
            "natural period",
            format!("{what} period, coupled 6×6 ({:.0} % {what})", 100.0 * share),
            coupled,
            single,
            "s",
            0.05,
            source,
        ));
    }
    Ok(decay_error)
}

fn radiation(inp: &CheckInputs<'_>, model: &CumminsModel, out: &mut PlantCheck) {
    let a0 = model
        .kernel()
        .zero_frequency_added_mass(&inp.db.added_mass_infinite);
    if let Some(bem) = inp.db.added_mass_zero {
        for (k, name) in [(0, "surge"), (1, "sway"), (2, "heave"), (5, "yaw")] {
            out.rows.push(row(
                "radiation",
                format!("A(0) {name} recovered from the kernel"),
                a0[(k, k)],
                bem[(k, k)],
                if k == 5 { "kg·m²" } else { "kg" },
                0.05,
                "the database's ω = 0 added mass",
            ));
        }
    } else {
        out.skipped
            .push("A(0): the database has no ω = 0 rows (PER = −1)".into());
    }
    out.rows.extend(passivity(inp.db));
}

/// Relative size, against the largest |B_kk(ω)| of the same mode, below which a negative
/// diagonal damping is the BEM solver's round-off, not a source of energy. The bundled PSV's
/// yaw damping at 0.05–0.15 rad/s is −5 N·m·s beside a 1.5e9 N·m·s peak (3.5e-9); a damping
/// that pumps energy in at a per cent of the mode's peak is far above it.
pub const PASSIVITY_ROUND_OFF: f64 = 1e-6;

/// The passivity rows: every diagonal B_kk(ω) ≥ 0 (relative to the mode's largest |B_kk|,
/// within [`PASSIVITY_ROUND_OFF`]) and the symmetric part of B(ω) positive semi-definite.
pub fn passivity(db: &HydroDatabase) -> [CheckRow; 2] {
    let names = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
    let peak: [f64; 6] = std::array::from_fn(|k| {
        db.damping
            .iter()
            .map(|b| b[(k, k)].abs())
            .fold(0.0, f64::max)
    });
    let mut worst_diag = f64::INFINITY;
    let mut worst_eig: f64 = f64::INFINITY;
    let (mut at, mut mode, mut value) = (0.0, 0, 0.0);
    for (w, b) in db.omegas.iter().zip(&db.damping) {
        for k in 0..6 {
            let r = b[(k, k)] / peak[k].max(f64::MIN_POSITIVE);
            if r < worst_diag {
                (worst_diag, at, mode, value) = (r, *w, k, b[(k, k)]);
            }
        }
        let sym = (b + b.transpose()) * 0.5;
        let norm = sym.abs().max();
        let e = sym.symmetric_eigenvalues().min() / norm.max(f64::MIN_POSITIVE);
        worst_eig = worst_eig.min(e);
    }
    [
        CheckRow {
            group: "radiation",
            item: format!(
                "smallest diagonal B(ω) / the mode's largest |B| ({} {value:.3e} at {at:.2} rad/s)",
                names[mode]
            ),
            model: worst_diag,
            reference: 0.0,
            unit: "-",
            tolerance: PASSIVITY_ROUND_OFF,
            pass: worst_diag >= -PASSIVITY_ROUND_OFF,
            reference_source: "passivity: B_kk(ω) ≥ 0, to round-off (1e-6 of the mode's largest)",
        },
        CheckRow {
            group: "radiation",
            item: "smallest eigenvalue of sym B(ω) / its largest entry".into(),
            model: worst_eig,
            reference: 0.0,
            unit: "-",
            tolerance: 1e-3,
            pass: worst_eig >= -1e-3,
            reference_source: "passivity: B(ω) positive semi-definite",
        },
    ]
}

/// Soft horizontal springs (natural periods of a minute) that keep a free hull from wandering
/// in regular-wave runs; the same springs are in both domains.
pub fn mooring(vessel: &VesselConfig, db: &HydroDatabase) -> [f64; 3] {
    let mrb = rigid_body_mass(vessel);
    let a0 = db.added_mass_zero.unwrap_or(db.added_mass_infinite);
    let w = 2.0 * PI / 60.0;
    [
        w * w * (mrb[(0, 0)] + a0[(0, 0)]),
        w * w * (mrb[(1, 1)] + a0[(1, 1)]),
        w * w * (mrb[(5, 5)] + a0[(5, 5)]),
    ]
}

/// Frequency-domain response per unit wave amplitude at ω and relative heading β (rad),
/// with `springs` in surge, sway and yaw.
pub fn rao(
    vessel: &VesselConfig,
    db: &HydroDatabase,
    model: &CumminsModel,
    w: f64,
    beta: f64,
    springs: [f64; 3],
) -> Option<[Complex<f64>; 6]> {
    let mrb = rigid_body_mass(vessel);
    let a = db.added_mass_at(w);
    let b = db.damping_at(w) + model.added_damping();
    let mut c = *model.restoring();
    c[(0, 0)] += springs[0];
    c[(1, 1)] += springs[1];
    c[(5, 5)] += springs[2];
    let h: Matrix6<Complex<f64>> = Matrix6::from_fn(|i, j| {
        Complex::new(c[(i, j)] - w * w * (mrb[(i, j)] + a[(i, j)]), w * b[(i, j)])
    });
    let (i0, j0, t) = heading_weights(&db.headings_rad, beta);
    let xs = db.excitation_at(w);
    let x = Vector6::from_fn(|m, _| xs[i0][m] * (1.0 - t) + xs[j0][m] * t);
    let r = h.try_inverse()? * x;
    Some(std::array::from_fn(|m| r[m]))
}

/// Amplitude of the ω component of x(t) (least squares on sin and cos).
pub fn amplitude(x: &[f64], t0: f64, dt: f64, w: f64) -> f64 {
    let (mut sc, mut ss, mut cc, mut xc, mut xs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let (s, c) = (w * (t0 + i as f64 * dt)).sin_cos();
        sc += s * c;
        ss += s * s;
        cc += c * c;
        xc += v * c;
        xs += v * s;
    }
    let det = cc * ss - sc * sc;
    ((xc * ss - xs * sc) / det).hypot((xs * cc - xc * sc) / det)
}

/// Time-domain amplitudes of all six DOFs in a regular wave of unit amplitude (moored softly),
/// and the mean heading over the fitting window (rad).
///
/// The wave load is taken at the mean position and heading the springs hold (the origin,
/// heading 0), as the frequency-domain RAO is linearised about them. At the instantaneous
/// position and heading the first-order load times the hull's own first-order motion has a
/// mean — a second-order load, not part of the RAO — which on a small hull (the bundled PSV)
/// turns the softly moored hull by −1.5° at 1 rad/s (0.002° at the mean position). The
/// plant's own choice (phase at a low-passed position, plant-sim/src/plant.rs) is checked by
/// the drift rows' run of the plant itself.
pub fn regular_wave_response(
    inp: &CheckInputs<'_>,
    model: &CumminsModel,
    w: f64,
    beta: f64,
) -> ([f64; 6], f64) {
    let mut m = model.clone();
    let dt = m.dt_s();
    let waves = WaveField::regular(1.0, w, beta.to_degrees(), inp.db);
    let (total, start) = (700.0, 400.0);
    let spring = mooring(inp.vessel, inp.db);
    let mut all: [Vec<f64>; 6] = Default::default();
    for k in 0..(total / dt) as usize {
        let t = k as f64 * dt;
        let l = waves.loads(t + 0.5 * dt, 0.0, 0.0, 0.0);
        // The wave builds up over 100 s so the start leaves no large transient.
        let ramp = (t / 100.0).min(1.0);
        let mut tau = l.first_order.map(|f| f * ramp);
        tau[0] -= spring[0] * m.eta[0];
        tau[1] -= spring[1] * m.eta[1];
        tau[5] -= spring[2] * m.eta[5];
        m.step(tau);
        if t + dt >= start {
            for d in 0..6 {
                all[d].push(m.eta[d]);
            }
        }
    }
    let t0 = (start / dt).ceil() * dt;
    let heading = all[5].iter().sum::<f64>() / all[5].len().max(1) as f64;
    (
        std::array::from_fn(|d| amplitude(&all[d], t0, dt, w)),
        heading,
    )
}

/// Local slope d ln|R| / d ln ω of the frequency-domain RAO of each DOF (central difference
/// over ±1 %).
fn rao_slope(
    inp: &CheckInputs<'_>,
    model: &CumminsModel,
    w: f64,
    beta: f64,
    springs: [f64; 3],
) -> Result<[f64; 6], CheckError> {
    let h = 0.01;
    let at =
        |w: f64| rao(inp.vessel, inp.db, model, w, beta, springs).ok_or(CheckError::SingularRao(w));
    let (lo, hi) = (at(w * (1.0 - h))?, at(w * (1.0 + h))?);
    Ok(std::array::from_fn(|d| {
        (hi[d].norm() / lo[d].norm()).ln() / ((1.0 + h) / (1.0 - h)).ln()
    }))
}

/// The RAO rows' tolerance beyond the 2 % floor is |d ln R_k/d ln ω| × `decay_error[k]`: the
/// time-domain model (Cummins with its fitted kernel) puts mode k's resonance a fraction
/// `decay_error[k]` (measured by the free-decay rows, 2 % allowed) from where the frequency
/// domain's A(ω), B(ω) put it, so where the RAO is steep — on a resonance's flank — the same
/// data give responses differing by about the slope times that shift. Where the RAO is flat
/// the tolerance stays 2 %. (On the bundled PSV 1 rad/s lies between the coupled heave and
/// pitch resonances, 0.945 and 1.053 rad/s: heave slope −8.4, heave decay period 1.3 % off.)
fn raos(
    inp: &CheckInputs<'_>,
    model: &CumminsModel,
    decay_error: [f64; 6],
    out: &mut PlantCheck,
) -> Result<(), CheckError> {
    let g = inp.db.g;
    let springs = mooring(inp.vessel, inp.db);
    // Long waves: the hull follows the surface — heave → 1, roll (beam) and pitch (head) →
    // the wave slope k = ω²/g. At 0.15 rad/s the wave is 2.7 km long.
    let w = 0.15;
    let k = w * w / g;
    let none = [0.0; 3];
    let r90 =
        rao(inp.vessel, inp.db, model, w, -PI / 2.0, none).ok_or(CheckError::SingularRao(w))?;
    let r180 = rao(inp.vessel, inp.db, model, w, PI, none).ok_or(CheckError::SingularRao(w))?;
    out.rows.push(row(
        "long waves",
        "heave RAO at 0.15 rad/s, beam",
        r90[2].norm(),
        1.0,
        "m/m",
        0.05,
        "long-wave limit: 1",
    ));
    out.rows.push(row(
        "long waves",
        "roll RAO at 0.15 rad/s, beam",
        r90[3].norm(),
        k,
        "rad/m",
        0.10,
        "long-wave limit: wave slope ω²/g",
    ));
    out.rows.push(row(
        "long waves",
        "pitch RAO at 0.15 rad/s, head",
        r180[4].norm(),
        k,
        "rad/m",
        0.10,
        "long-wave limit: wave slope ω²/g",
    ));
    let beta = 135f64.to_radians();
    for w in [0.4, 0.7, 1.0] {
        let (got, heading) = regular_wave_response(inp, model, w, beta);
        if heading.abs() > 1f64.to_radians() {
            return Err(CheckError::HeadingWandered {
                omega_rad_s: w,
                heading_deg: heading.to_degrees(),
            });
        }
        let want =
            rao(inp.vessel, inp.db, model, w, beta, springs).ok_or(CheckError::SingularRao(w))?;
        let slope = rao_slope(inp, model, w, beta, springs)?;
        for (dof, name, unit) in [
            (2usize, "heave", "m/m"),
            (3, "roll", "rad/m"),
            (4, "pitch", "rad/m"),
        ] {
            out.rows.push(row(
                "RAO 135°",
                format!(
                    "{name} at {w} rad/s, regular-wave run (tol. 2 % + slope {:.1} × decay {:.1} %)",
                    slope[dof].abs(),
                    100.0 * decay_error[dof]
                ),
                got[dof],
                want[dof].norm(),
                unit,
                0.02 + slope[dof].abs() * decay_error[dof],
                "frequency-domain RAO of the same data at the mean position; tolerance 2 % + |d ln R/d ln ω| × the mode's free-decay period difference",
            ));
        }
    }
    Ok(())
}

/// The sea state of the drift rows: the environment's waves, else the seed paper's Env.1.
fn sea_state(env: &EnvironmentConfig) -> WaveConditions {
    env.waves.clone().unwrap_or(WaveConditions {
        hs_m: 1.5,
        tp_s: 8.0,
        gamma: 3.3,
        direction_deg: 90.0,
        seed: 1,
        components: 200,
        drift: true,
        first_order: true,
    })
}

fn drift(inp: &CheckInputs<'_>, out: &mut PlantCheck) -> Result<(), CheckError> {
    if inp.db.drift_source == DriftSource::None {
        out.skipped.push(
            "drift: the plant file says hydrodynamics.drift_source = \"none\" (no wave drift)"
                .into(),
        );
        return Ok(());
    }
    let (rho, g) = (inp.db.rho, inp.db.g);
    // Short beam waves are fully reflected by a wall-sided hull: D → ½ ρ g L per unit A².
    // Taken where the wave no longer reaches under the keel (k T = 3: e^{−2kT} = 0.25 % of
    // the energy passes) but not at the highest frequency, where panel results are least
    // converged: the data frequency nearest k T = 3 below the highest.
    let ws = &inp.db.drift_omegas;
    let target = (3.0 * g / inp.vessel.main_dimensions.draught_m).sqrt();
    let w_ref = ws[..ws.len() - 1]
        .iter()
        .copied()
        .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
        .unwrap_or(ws[0]);
    let kt = w_ref * w_ref / g * inp.vessel.main_dimensions.draught_m;
    let drift = inp.db.drift_at(w_ref);
    let (i, j, t) = heading_weights(&inp.db.drift_headings_rad, -PI / 2.0);
    let d_beam = (drift[i][1] * (1.0 - t) + drift[j][1] * t).abs();
    out.rows.push(row(
        "drift",
        format!(
            "beam drift coefficient at {w_ref:.2} rad/s (k T {kt:.1}; data to {:.2})",
            ws[ws.len() - 1]
        ),
        d_beam,
        0.5 * rho * g * inp.vessel.main_dimensions.lpp_m,
        "N/m²",
        0.15,
        "full reflection: ½ ρ g L",
    ));
    // In a sea state, towards beam, with all wave loads on the moving (softly moored) hull:
    // the mean sway force is the spectral drift — first-order loads add no mean.
    let mut c = sea_state(inp.environment);
    c.direction_deg = 90.0;
    c.drift = true;
    c.first_order = true;
    let env = EnvironmentConfig {
        waves: Some(c.clone()),
        ..Default::default()
    };
    let mut p = Plant::new(inp.vessel, inp.config, inp.db, &env, DT_S)?;
    let springs = mooring(inp.vessel, inp.db);
    let n = (3600.0 / DT_S) as usize;
    let mut mean_sway = 0.0;
    for _ in 0..n {
        let m = p.model();
        let (e, psi) = (m.eta, m.eta[5]);
        // Springs in {n}, turned into {b}.
        let (fx, fy) = ned_to_body_planar(psi, -springs[0] * e[0], -springs[1] * e[1]);
        p.step_with([fx, fy, 0.0, 0.0, 0.0, -springs[2] * psi]);
        let l = p.truth();
        mean_sway += (l.tau_wave_first_order[1] + l.tau_wave_drift[1]) / n as f64;
    }
    let field = WaveField::new(&c, inp.db);
    let spectral = field.spectral_mean_drift(inp.db, 0.0);
    out.rows.push(row(
        "drift",
        format!(
            "mean beam wave force, Hs {} m Tp {} s (ω_p {:.2} rad/s), 1 h on the moving hull",
            c.hs_m,
            c.tp_s,
            2.0 * PI / c.tp_s
        ),
        mean_sway,
        spectral[1],
        "N",
        0.05,
        "2 ∫ S(ω) D(ω) dω",
    ));
    // The components carry the sea state's energy: m₀ = Hs²/16.
    out.rows.push(row(
        "drift",
        "wave components' m₀".to_string(),
        field.component_m0(),
        c.hs_m * c.hs_m / 16.0,
        "m²",
        0.03,
        "Hs² / 16",
    ));
    Ok(())
}

fn current(inp: &CheckInputs<'_>, out: &mut PlantCheck) -> Result<(), CheckError> {
    let env = EnvironmentConfig::default();
    let p = Plant::new(inp.vessel, inp.config, inp.db, &env, DT_S)?;
    let a0 = inp
        .db
        .added_mass_zero
        .unwrap_or_else(|| inp.db.added_mass_at(inp.db.omegas[0]));
    // 0.5 m/s towards 45° on a hull at heading 0: the hull moves through the water at
    // (−0.354, −0.354) m/s. Uniform flow: the strip drag gives no moment, so the yaw load is
    // the Munk moment, −(A22(0) − A11(0)) u_r v_r.
    let (ur, vr) = (-0.5 * (PI / 4.0).cos(), -0.5 * (PI / 4.0).sin());
    let n = p.current_model().load(inp.db.rho, ur, vr, 0.0)[2];
    let munk = -(a0[(1, 1)] - a0[(0, 0)]) * ur * vr;
    out.rows.push(row(
        "current",
        "yaw moment, 0.5 m/s towards 45°",
        n,
        munk,
        "N·m",
        0.01,
        "Munk moment −(A22(0) − A11(0)) u_r v_r",
    ));
    let mirrored = p.current_model().load(inp.db.rho, ur, -vr, 0.0)[2];
    out.rows.push(CheckRow {
        group: "current",
        item: "yaw moment changes sign with the angle (towards −45°)".into(),
        model: mirrored,
        reference: -n,
        unit: "N·m",
        tolerance: 1e-9,
        pass: (mirrored + n).abs() <= 1e-9 * n.abs() && n != 0.0,
        reference_source: "symmetry",
    });
    Ok(())
}

fn loads(inp: &CheckInputs<'_>, out: &mut PlantCheck) {
    let model = crate::mean_loads::MeanLoadModel::new(inp.vessel, inp.config, inp.db);
    let env = inp.environment;
    let waves = env.waves.clone().unwrap_or_else(|| sea_state(env));
    for step in 0..24 {
        let d = step as f64 * 15.0;
        let mut e = EnvironmentConfig {
            waves: Some(WaveConditions {
                direction_deg: d,
                ..waves.clone()
            }),
            ..env.clone()
        };
        if let Some(w) = &mut e.wind {
            w.direction_deg = d;
        }
        if let Some(c) = &mut e.current {
            c.direction_deg = d;
        }
        let l = model.loads(&e, 0.0);
        out.loads.push(LoadRow {
            direction_deg: d,
            wind_kn: l.wind.map(|v| v / 1e3),
            current_kn: l.current.map(|v| v / 1e3),
            wave_drift_kn: l.wave_drift.map(|v| v / 1e3),
        });
    }
}

/// Loads everything from files and runs the checks.
pub fn run_files(
    vessel: &Path,
    plant: &Path,
    environment: Option<&Path>,
) -> anyhow::Result<PlantCheck> {
    let f = crate::plant::PlantFiles::load(vessel, plant, environment)?;
    let hull = HullMetadata::beside(&f.config.base().join(&f.config.hydrodynamics.wamit));
    run(&CheckInputs {
        vessel: &f.vessel,
        config: &f.config,
        db: &f.db,
        environment: &f.environment,
        hull,
    })
    .map_err(anyhow::Error::from)
}
