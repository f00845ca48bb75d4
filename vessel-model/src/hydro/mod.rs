//! The frequency-domain hydrodynamic database of a hull, dimensional, in the body frame
//! {b} (x forward, y starboard, z down) about the data's reference point.

pub mod irf;
pub mod wamit;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::{Complex, Matrix6};
use serde::Deserialize;

use shared_types::config::MassProperties;
use shared_types::frames::wrap_to_pi;
pub use wamit::{HydroFileError, Scales};

/// How the data files orient their axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DataFrame {
    /// x forward, y port, z up: WAMIT's and Capytaine's usual frame.
    XForwardYPortZUp,
    /// x forward, y starboard, z down: already {b}.
    XForwardYStarboardZDown,
}

/// Whether the hull is symmetric about its centreline (x–z plane), which lets a heading set
/// that covers one side only be mirrored onto the other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Symmetry {
    PortStarboard,
    /// Asymmetric, or not to be mirrored: a one-sided heading set is refused.
    None,
}

/// Which WAMIT mean-drift file the plant's wave drift comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriftSource {
    /// `.8`: far-field momentum conservation (horizontal forces and yaw only).
    Momentum,
    /// `.9`: pressure integration over the mean wetted surface.
    Pressure,
    /// `.7`: control surface around the body.
    ControlSurface,
    /// No drift: the plant has no mean or slowly varying wave drift.
    None,
}

impl DriftSource {
    /// The file extension, in the order a plant file without `drift_source` tries them: `.8`
    /// first (what the bundled tanker has, and the standard for horizontal drift), then the
    /// control surface (converges like the far field), then pressure integration (the most
    /// mesh-sensitive).
    pub const SEARCH_ORDER: [(DriftSource, &'static str); 3] = [
        (DriftSource::Momentum, ".8"),
        (DriftSource::ControlSurface, ".7"),
        (DriftSource::Pressure, ".9"),
    ];

    pub fn name(self) -> &'static str {
        match self {
            DriftSource::Momentum => "momentum",
            DriftSource::Pressure => "pressure",
            DriftSource::ControlSurface => "control-surface",
            DriftSource::None => "none",
        }
    }

    fn extension(self) -> Option<&'static str> {
        Self::SEARCH_ORDER
            .iter()
            .find(|(d, _)| *d == self)
            .map(|(_, e)| *e)
    }
}

/// Where the data is and how to read it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroSource {
    /// Path stem: `<stem>.1`, `.3`, `.hst` and a drift file `.8`, `.7` or `.9` (relative to
    /// the file that names it).
    pub wamit: PathBuf,
    pub rho_kg_m3: f64,
    pub g_m_s2: f64,
    #[serde(default = "one")]
    pub length_scale_m: f64,
    pub frame: DataFrame,
    /// Centreline symmetry; absent = found from the data (only needed for one-sided sets).
    #[serde(default)]
    pub symmetry: Option<Symmetry>,
    /// Drift file to use; absent = the first of `.8`, `.7`, `.9` that exists.
    #[serde(default)]
    pub drift_source: Option<DriftSource>,
    /// Whether `.hst` contains the body's gravity terms (−m g z_G in C44 and C55, m g x_G in
    /// C46, m g y_G in C56, WAMIT's definitions). WAMIT writes them; OpenFAST-style data
    /// leave them out and then Holdfast adds them from the vessel's mass and CoG.
    #[serde(default = "yes")]
    pub hst_includes_gravity: bool,
    /// Frequencies above this (rad/s) are dropped from radiation, excitation and drift;
    /// absent = all.
    #[serde(default)]
    pub omega_max_rad_s: Option<f64>,
    /// The drift file was computed at fewer periods than the `.1` on purpose; without it a
    /// drift file whose periods are a strict beginning of the `.1`'s is taken for one cut short.
    #[serde(default)]
    pub drift_at_fewer_periods: bool,
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

/// What the loader did to make the data a complete, usable database (for `plant check`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Coverage {
    /// The excitation headings were one side only and were mirrored.
    pub excitation_mirrored: bool,
    pub drift_mirrored: bool,
    /// How the symmetry was known, when it was needed ("declared", "found in the data").
    pub symmetry_basis: Option<&'static str>,
    /// The plant file's `omega_max_rad_s`, when set.
    pub omega_max_rad_s: Option<f64>,
    /// Frequencies it dropped from radiation, excitation and drift.
    pub dropped: [usize; 3],
    /// The highest frequency of radiation, excitation and drift before the cut (0 without one).
    pub highest_in_data: [f64; 3],
    /// The gravity terms were added to the restoring from the vessel's mass and CoG.
    pub gravity_added: bool,
}

#[derive(Debug, Clone)]
pub struct HydroDatabase {
    /// Ascending finite frequencies of the radiation data (rad/s).
    pub omegas: Vec<f64>,
    pub added_mass: Vec<Matrix6<f64>>,
    pub damping: Vec<Matrix6<f64>>,
    pub added_mass_zero: Option<Matrix6<f64>>,
    pub added_mass_infinite: Matrix6<f64>,
    pub restoring: Matrix6<f64>,
    /// Excitation per unit amplitude: frequencies, relative headings (rad, {b}, ascending in
    /// (−π, π]), values [ω][β][mode], e^{+iωt}.
    pub excitation_omegas: Vec<f64>,
    pub headings_rad: Vec<f64>,
    pub excitation: Vec<Vec<[Complex<f64>; 6]>>,
    /// Mean drift per unit amplitude squared [surge, sway, yaw]: [ω][β].
    pub drift_omegas: Vec<f64>,
    pub drift_headings_rad: Vec<f64>,
    pub drift: Vec<Vec<[f64; 3]>>,
    pub rho: f64,
    pub g: f64,
    /// Which drift file was used (or none).
    pub drift_source: DriftSource,
    /// The drift file read (None with `drift_source = "none"`).
    pub drift_file: Option<PathBuf>,
    pub coverage: Coverage,
    /// What the user should know about the data that does not stop it (printed at load).
    pub warnings: Vec<String>,
}

/// Sign flips taking the file frame to {b}: (x, y, z) → (x, −y, −z) is a rotation by π about x,
/// so forces and moments transform alike.
fn frame_signs(f: DataFrame) -> [f64; 6] {
    match f {
        DataFrame::XForwardYPortZUp => [1.0, -1.0, -1.0, 1.0, -1.0, -1.0],
        DataFrame::XForwardYStarboardZDown => [1.0; 6],
    }
}

fn transform(m: &Matrix6<f64>, s: &[f64; 6]) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| m[(i, j)] * s[i] * s[j])
}

/// Reorders per-heading data onto body-frame headings in (−π, π], ascending.
fn to_body_headings<T: Clone>(
    headings_deg: &[f64],
    per_omega: Vec<Vec<T>>,
    frame: DataFrame,
    map: impl Fn(&T) -> T,
) -> (Vec<f64>, Vec<Vec<T>>) {
    let flip = if frame == DataFrame::XForwardYPortZUp {
        -1.0
    } else {
        1.0
    };
    let mut order: Vec<(f64, usize)> = headings_deg
        .iter()
        .enumerate()
        .map(|(i, b)| (wrap_to_pi(flip * b.to_radians()), i))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let headings = order.iter().map(|(h, _)| *h).collect();
    let values = per_omega
        .into_iter()
        .map(|row| order.iter().map(|(_, i)| map(&row[*i])).collect())
        .collect();
    (headings, values)
}

/// Whether a one-sided heading set may be mirrored, and why (not).
struct Symmetric {
    ok: bool,
    basis: Option<&'static str>,
    why_not: String,
}

/// Relative size of the couplings a centreline-symmetric hull cannot have, beyond which the
/// data are taken as asymmetric (panel meshes symmetric to rounding give ~1e-6).
const ASYMMETRY_TOLERANCE: f64 = 0.01;

impl Symmetric {
    fn decide(
        key: Option<Symmetry>,
        rad: &wamit::Radiation,
        hst: &Matrix6<f64>,
        exc: &wamit::Excitation,
    ) -> Self {
        match key {
            Some(Symmetry::PortStarboard) => Self {
                ok: true,
                basis: Some("declared (hydrodynamics.symmetry = \"port-starboard\")"),
                why_not: String::new(),
            },
            Some(Symmetry::None) => Self {
                ok: false,
                basis: None,
                why_not: "the plant file says hydrodynamics.symmetry = \"none\"".into(),
            },
            None => {
                let a = asymmetry(rad, hst, exc);
                if a <= ASYMMETRY_TOLERANCE {
                    Self {
                        ok: true,
                        basis: Some("found in the data (no symmetric–antisymmetric coupling)"),
                        why_not: String::new(),
                    }
                } else {
                    Self {
                        ok: false,
                        basis: None,
                        why_not: format!(
                            "hydrodynamics.symmetry is not set and the data couple symmetric and antisymmetric modes by {:.1} %",
                            100.0 * a
                        ),
                    }
                }
            }
        }
    }
}

/// The largest coupling between the modes that are symmetric about the x–z plane (surge,
/// heave, pitch) and the antisymmetric ones (sway, roll, yaw), relative to the modes' own size:
/// in A(ω), B(ω), C, and the antisymmetric excitation in head and following waves (β = 0°,
/// 180°) against its largest value. Zero for a symmetric hull.
fn asymmetry(rad: &wamit::Radiation, hst: &Matrix6<f64>, exc: &wamit::Excitation) -> f64 {
    let mut worst: f64 = 0.0;
    for ms in [&rad.added_mass, &rad.damping] {
        let peak = |i: usize, j: usize| ms.iter().map(|m| m[(i, j)].abs()).fold(0.0, f64::max);
        for i in [0, 2, 4] {
            for j in [1, 3, 5] {
                let scale = (peak(i, i) * peak(j, j)).sqrt();
                if scale > 0.0 {
                    worst = worst.max(peak(i, j).max(peak(j, i)) / scale);
                }
            }
        }
    }
    for (i, j) in [(2, 3), (3, 4)] {
        let scale = (hst[(i, i)] * hst[(j, j)]).abs().sqrt();
        if scale > 0.0 {
            worst = worst.max(hst[(i, j)].abs().max(hst[(j, i)].abs()) / scale);
        }
    }
    // Against the mode's largest value over the whole table: in the longest waves the
    // antisymmetric excitation is numerically zero, and its rounding is no asymmetry.
    for k in [1, 3, 5] {
        let peak = excitation_peak(&exc.values, k);
        if peak == 0.0 {
            continue;
        }
        for row in &exc.values {
            for (b, x) in exc.headings_deg.iter().zip(row) {
                let r = b.rem_euclid(180.0);
                if r < 1e-6 || 180.0 - r < 1e-6 {
                    worst = worst.max(x[k].norm() / peak);
                }
            }
        }
    }
    worst
}

/// The largest gap of an ascending periodic heading grid (rad) when it is more than twice the
/// median (or mean) spacing or more than 90° — so more than one heading missing in a row on a
/// regular grid — as (start, end), end > start (end may exceed π); None when the set is
/// complete.
fn missing_range(h: &[f64]) -> Option<(f64, f64)> {
    let n = h.len();
    let gaps: Vec<(f64, f64)> = (0..n)
        .map(|i| (h[i], if i + 1 < n { h[i + 1] } else { h[0] + 2.0 * PI }))
        .collect();
    let mut sizes: Vec<f64> = gaps.iter().map(|(a, b)| b - a).collect();
    sizes.sort_by(f64::total_cmp);
    let median = sizes[n / 2];
    let worst = gaps
        .iter()
        .copied()
        .max_by(|x, y| (x.1 - x.0).total_cmp(&(y.1 - y.0)))?;
    // Twice the median or twice the mean spacing, whichever is larger: a grid finer around
    // head seas (10° there, 30° elsewhere) is complete; two missing in a row on a regular grid
    // (a gap of 3 steps) is not.
    let allowed = (2.0 * median).max(2.0 * 2.0 * PI / n as f64).min(PI / 2.0);
    (worst.1 - worst.0 > allowed + 1e-9).then_some(worst)
}

/// A body-frame heading range as the file writes headings (degrees, in [0, 360)).
fn as_written(range: (f64, f64), frame: DataFrame) -> (f64, f64) {
    let (a, b) = match frame {
        DataFrame::XForwardYPortZUp => (-range.1, -range.0),
        DataFrame::XForwardYStarboardZDown => range,
    };
    let start = a.to_degrees().rem_euclid(360.0);
    (start, start + (b - a).to_degrees())
}

/// Headings, values [ω][β], and whether they were mirrored.
type Completed<T> = (Vec<f64>, Vec<Vec<T>>, bool);

/// A heading set made complete: kept as it is when it covers the circle (the same vectors,
/// untouched); mirrored (β → −β, values by `mirror`) when it covers one side of a symmetric
/// hull; otherwise refused, naming the missing range.
fn complete_headings<T: Clone>(
    file: &Path,
    what: &str,
    (headings, values): (Vec<f64>, Vec<Vec<T>>),
    frame: DataFrame,
    symmetric: &Symmetric,
    mirror: impl Fn(&T) -> T,
) -> Result<Completed<T>, HydroFileError> {
    let refuse = |reason: String| HydroFileError {
        file: file.to_path_buf(),
        line: 0,
        reason,
    };
    if headings.len() == 1 {
        let (b, _) = as_written((headings[0], headings[0]), frame);
        return Err(refuse(format!(
            "a single {what} heading ({b:.1}°): it would be applied to every wave direction; the data need headings round the circle (or one side of a symmetric hull)"
        )));
    }
    let Some(gap) = missing_range(&headings) else {
        return Ok((headings, values, false));
    };
    let eps = 1e-9;
    let one_side =
        headings.iter().all(|h| *h >= -eps) || headings.iter().all(|h| *h <= eps || *h >= PI - eps);
    if one_side && symmetric.ok {
        let mut order: Vec<(f64, usize, bool)> = headings
            .iter()
            .enumerate()
            .map(|(i, h)| (*h, i, false))
            .collect();
        for (i, h) in headings.iter().enumerate() {
            // 0° and 180° are their own mirror images.
            if h.abs() > eps && h.abs() < PI - eps {
                order.push((-h, i, true));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mirrored: Vec<f64> = order.iter().map(|o| o.0).collect();
        if let Some(gap) = missing_range(&mirrored) {
            let (a, b) = as_written(gap, frame);
            return Err(refuse(format!(
                "{what} headings, mirrored about the centreline, still miss β between {a:.1}° and {b:.1}° (as written: propagation direction from +x)"
            )));
        }
        let values = values
            .iter()
            .map(|row| {
                order
                    .iter()
                    .map(|(_, i, m)| {
                        if *m {
                            mirror(&row[*i])
                        } else {
                            row[*i].clone()
                        }
                    })
                    .collect()
            })
            .collect();
        return Ok((mirrored, values, true));
    }
    let (a, b) = as_written(gap, frame);
    let hint = if one_side {
        format!(
            "the set covers one side only; a hull symmetric about its centreline can be mirrored with hydrodynamics.symmetry = \"port-starboard\" in the plant file, but {}",
            symmetric.why_not
        )
    } else {
        "supply those headings".into()
    };
    Err(refuse(format!(
        "{what} headings miss β between {a:.1}° and {b:.1}° (as written: propagation direction from +x): {hint}"
    )))
}

impl HydroDatabase {
    /// Reads `<stem>.1 .3 .hst` and the drift file; `base` resolves a relative stem. `mass` is
    /// the vessel's: its mass and CoG give the gravity terms when the `.hst` lacks them (the
    /// CoG relative to the data's origin — both are the reference point, the CoG projected on
    /// the waterline, docs/hydrodynamics.md). Every command loads through here, so the
    /// corrections are made once, the same way.
    pub fn load(
        source: &HydroSource,
        base: &Path,
        mass: &MassProperties,
    ) -> Result<Self, HydroFileError> {
        let stem = base.join(&source.wamit);
        let file = |ext: &str| {
            let mut p = stem.clone().into_os_string();
            p.push(ext);
            PathBuf::from(p)
        };
        let scales = Scales {
            rho: source.rho_kg_m3,
            g: source.g_m_s2,
            length_m: source.length_scale_m,
        };
        let s = frame_signs(source.frame);
        let rad = wamit::read_radiation(&file(".1"), scales)?;
        wamit::check_damping(&file(".1"), &rad, source.omega_max_rad_s)?;
        let a_inf = rad.a_infinite.ok_or_else(|| HydroFileError {
            file: file(".1"),
            line: 0,
            reason: "no ω = ∞ rows (PER = 0): A(∞) is needed and is never the highest-frequency A"
                .into(),
        })?;
        let exc = wamit::read_excitation(&file(".3"), scales)?;
        wamit::check_not_cut_short(&file(".3"), &exc.written, &rad.written)?;
        wamit::check_not_cut_short(&file(".1"), &rad.written, &exc.written)?;
        let hst = wamit::read_restoring(&file(".hst"), scales)?;
        let mut warnings = Vec::new();
        let (drift_source, drift_file) = match source.drift_source {
            Some(DriftSource::None) => (DriftSource::None, None),
            Some(d) => {
                let f = file(d.extension().unwrap_or_default());
                if !f.exists() {
                    return Err(HydroFileError {
                        file: f,
                        line: 0,
                        reason: format!(
                            "no such file, and hydrodynamics.drift_source = \"{}\" names it",
                            d.name()
                        ),
                    });
                }
                (d, Some(f))
            }
            None => match DriftSource::SEARCH_ORDER
                .iter()
                .find(|(_, e)| file(e).exists())
            {
                Some((d, e)) => (*d, Some(file(e))),
                None => {
                    let looked: Vec<String> = DriftSource::SEARCH_ORDER
                        .iter()
                        .map(|(_, e)| file(e).display().to_string())
                        .collect();
                    return Err(HydroFileError {
                        file: file(".8"),
                        line: 0,
                        reason: format!(
                            "no mean-drift file (looked for {}); to run without wave drift, say so in the plant file: hydrodynamics.drift_source = \"none\"",
                            looked.join(", ")
                        ),
                    });
                }
            },
        };
        let symmetry = Symmetric::decide(source.symmetry, &rad, &hst, &exc);
        let (headings_rad, excitation, excitation_mirrored) = complete_headings(
            &file(".3"),
            "excitation",
            to_body_headings(
                &exc.headings_deg,
                exc.values,
                source.frame,
                |x: &[Complex<f64>; 6]| {
                    let mut y = *x;
                    for k in 0..6 {
                        y[k] *= s[k];
                    }
                    y
                },
            ),
            source.frame,
            &symmetry,
            // Mirrored about the x–z plane: sway, roll and yaw change sign.
            |x: &[Complex<f64>; 6]| {
                let mut y = *x;
                for k in [1, 3, 5] {
                    y[k] = -y[k];
                }
                y
            },
        )?;
        let (drift_omegas, drift_headings_rad, drift_values, drift_mirrored) = match &drift_file {
            Some(f) => {
                let drift =
                    wamit::read_mean_drift(f, scales, drift_source != DriftSource::Momentum)?;
                if !source.drift_at_fewer_periods {
                    wamit::check_not_cut_short(f, &drift.written, &rad.written)?;
                }
                let drift_signs = [s[0], s[1], s[5]];
                let (h, v, m) = complete_headings(
                    f,
                    "drift",
                    to_body_headings(
                        &drift.headings_deg,
                        drift.values,
                        source.frame,
                        |d: &[f64; 3]| {
                            [
                                d[0] * drift_signs[0],
                                d[1] * drift_signs[1],
                                d[2] * drift_signs[2],
                            ]
                        },
                    ),
                    source.frame,
                    &symmetry,
                    // Mirrored: sway force and yaw moment change sign.
                    |d: &[f64; 3]| [d[0], -d[1], -d[2]],
                )?;
                (drift.omegas, h, v, m)
            }
            None => {
                warnings.push(format!(
                    "{}: hydrodynamics.drift_source = \"none\": the plant has no wave drift (mean or slowly varying)",
                    stem.display()
                ));
                // A zero table on the excitation's grid: the wave model needs no special case.
                let n = exc.omegas.len();
                let w = vec![exc.omegas[0], exc.omegas[n - 1]];
                let zeros = vec![vec![[0.0; 3]; headings_rad.len()]; 2];
                (w, headings_rad.clone(), zeros, false)
            }
        };
        let mut db = Self {
            omegas: rad.omegas,
            added_mass: rad.added_mass.iter().map(|m| transform(m, &s)).collect(),
            damping: rad.damping.iter().map(|m| transform(m, &s)).collect(),
            added_mass_zero: rad.a_zero.map(|m| transform(&m, &s)),
            added_mass_infinite: transform(&a_inf, &s),
            restoring: transform(&hst, &s),
            excitation_omegas: exc.omegas,
            headings_rad,
            excitation,
            drift_omegas,
            drift_headings_rad,
            drift: drift_values,
            rho: source.rho_kg_m3,
            g: source.g_m_s2,
            drift_source,
            drift_file,
            coverage: Coverage {
                excitation_mirrored,
                drift_mirrored,
                symmetry_basis: (excitation_mirrored || drift_mirrored)
                    .then_some(symmetry.basis)
                    .flatten(),
                ..Default::default()
            },
            warnings,
        };
        if let Some(w_max) = source.omega_max_rad_s {
            db.cut_frequencies(w_max);
        }
        for (f, n) in [
            (file(".1"), db.omegas.len()),
            (file(".3"), db.excitation_omegas.len()),
        ]
        .into_iter()
        .chain(db.drift_file.clone().map(|f| (f, db.drift_omegas.len())))
        {
            if n < 2 {
                return Err(HydroFileError {
                    file: f,
                    line: 0,
                    reason: format!(
                        "{n} finite frequency(ies){}: interpolation in ω needs at least 2",
                        if source.omega_max_rad_s.is_some() {
                            " below hydrodynamics.omega_max_rad_s"
                        } else {
                            ""
                        }
                    ),
                });
            }
        }
        if !source.hst_includes_gravity {
            // WAMIT's gravity terms (file frame, z up): C44, C55 −m g z_G; C46 m g x_G; C56
            // m g y_G. In {b} (y and z flipped) they read +m g z, −m g x, −m g y.
            let [x, y, z] = mass.cog_m;
            let mg = mass.mass_kg * source.g_m_s2;
            db.restoring[(3, 3)] += mg * z;
            db.restoring[(4, 4)] += mg * z;
            db.restoring[(3, 5)] -= mg * x;
            db.restoring[(4, 5)] -= mg * y;
            db.coverage.gravity_added = true;
        }
        for w in &db.warnings {
            eprintln!("warning: {w}");
        }
        Ok(db)
    }

    /// Drops frequencies above `w_max` from every table (A(0) and A(∞) stay: they are limits).
    fn cut_frequencies(&mut self, w_max: f64) {
        let keep = |ws: &[f64]| ws.partition_point(|w| *w <= w_max);
        self.coverage.omega_max_rad_s = Some(w_max);
        let highest = |ws: &[f64]| ws.last().copied().unwrap_or(0.0);
        self.coverage.highest_in_data = [
            highest(&self.omegas),
            highest(&self.excitation_omegas),
            highest(&self.drift_omegas),
        ];
        let n = keep(&self.omegas);
        self.coverage.dropped[0] = self.omegas.len() - n;
        self.omegas.truncate(n);
        self.added_mass.truncate(n);
        self.damping.truncate(n);
        let n = keep(&self.excitation_omegas);
        self.coverage.dropped[1] = self.excitation_omegas.len() - n;
        self.excitation_omegas.truncate(n);
        self.excitation.truncate(n);
        if self.drift_file.is_some() {
            let n = keep(&self.drift_omegas);
            self.coverage.dropped[2] = self.drift_omegas.len() - n;
            self.drift_omegas.truncate(n);
            self.drift.truncate(n);
        }
    }

    /// A(ω) by linear interpolation (clamped to the data range).
    pub fn added_mass_at(&self, w: f64) -> Matrix6<f64> {
        interp_matrix(&self.omegas, &self.added_mass, w)
    }

    /// B(ω) by linear interpolation (0 below the first frequency, clamped above).
    pub fn damping_at(&self, w: f64) -> Matrix6<f64> {
        if w <= self.omegas[0] {
            return self.damping[0] * (w / self.omegas[0]).max(0.0);
        }
        interp_matrix(&self.omegas, &self.damping, w)
    }

    /// Excitation per unit amplitude at ω (interpolated), for every data heading.
    pub fn excitation_at(&self, w: f64) -> Vec<[Complex<f64>; 6]> {
        let (i, t) = bracket(&self.excitation_omegas, w);
        (0..self.headings_rad.len())
            .map(|h| {
                let mut x = [Complex::new(0.0, 0.0); 6];
                for k in 0..6 {
                    x[k] = self.excitation[i][h][k] * (1.0 - t) + self.excitation[i + 1][h][k] * t;
                }
                x
            })
            .collect()
    }

    /// Mean drift coefficients at ω for every drift heading (zero outside the data range).
    pub fn drift_at(&self, w: f64) -> Vec<[f64; 3]> {
        let n = self.drift_omegas.len();
        if w < self.drift_omegas[0] || w > self.drift_omegas[n - 1] {
            return vec![[0.0; 3]; self.drift_headings_rad.len()];
        }
        let (i, t) = bracket(&self.drift_omegas, w);
        (0..self.drift_headings_rad.len())
            .map(|h| {
                let mut d = [0.0; 3];
                for k in 0..3 {
                    d[k] = self.drift[i][h][k] * (1.0 - t) + self.drift[i + 1][h][k] * t;
                }
                d
            })
            .collect()
    }
}

/// The largest |X_k| of an excitation table [ω][β][mode] over every frequency and heading:
/// what a mode's differences are judged against.
pub fn excitation_peak(table: &[Vec<[Complex<f64>; 6]>], k: usize) -> f64 {
    table
        .iter()
        .flatten()
        .map(|x| x[k].norm())
        .fold(0.0, f64::max)
}

/// Index i and weight t such that x lies between xs[i] and xs[i+1] (clamped).
pub fn bracket(xs: &[f64], x: f64) -> (usize, f64) {
    let n = xs.len();
    if n < 2 || x <= xs[0] {
        return (0, 0.0);
    }
    if x >= xs[n - 1] {
        return (n - 2, 1.0);
    }
    let i = xs.partition_point(|v| *v <= x) - 1;
    (i, (x - xs[i]) / (xs[i + 1] - xs[i]))
}

fn interp_matrix(xs: &[f64], ms: &[Matrix6<f64>], x: f64) -> Matrix6<f64> {
    if xs.len() == 1 {
        return ms[0];
    }
    let (i, t) = bracket(xs, x);
    ms[i] * (1.0 - t) + ms[i + 1] * t
}

/// Interpolation weights on a periodic heading grid (ascending in (−π, π]): indices (i, j) and
/// weight t of j, for heading `h`.
pub fn heading_weights(grid: &[f64], h: f64) -> (usize, usize, f64) {
    let n = grid.len();
    let h = wrap_to_pi(h);
    if n == 1 {
        return (0, 0, 0.0);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        let a = grid[i];
        let mut b = grid[j];
        if j == 0 {
            b += 2.0 * PI;
        }
        let mut x = h;
        if x < a {
            x += 2.0 * PI;
        }
        if x >= a && x <= b {
            return (i, j, (x - a) / (b - a));
        }
    }
    (0, 0, 0.0)
}
