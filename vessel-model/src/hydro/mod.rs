//! The frequency-domain hydrodynamic database of a hull, dimensional, in the body frame
//! {b} (x forward, y starboard, z down) about the data's reference point.

pub mod irf;
pub mod wamit;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::{Complex, Matrix6};
use serde::Deserialize;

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

/// Where the data is and how to read it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroSource {
    /// Path stem: `<stem>.1`, `.3`, `.hst`, `.8` (relative to the file that names it).
    pub wamit: PathBuf,
    pub rho_kg_m3: f64,
    pub g_m_s2: f64,
    #[serde(default = "one")]
    pub length_scale_m: f64,
    pub frame: DataFrame,
}

fn one() -> f64 {
    1.0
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

impl HydroDatabase {
    /// Reads `<stem>.1 .3 .hst .8`. `base` resolves a relative stem.
    pub fn load(source: &HydroSource, base: &Path) -> Result<Self, HydroFileError> {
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
        let a_inf = rad.a_infinite.ok_or_else(|| HydroFileError {
            file: file(".1"),
            line: 0,
            reason: "no ω = ∞ rows (PER = 0): A(∞) is needed and is never the highest-frequency A"
                .into(),
        })?;
        let exc = wamit::read_excitation(&file(".3"), scales)?;
        let hst = wamit::read_restoring(&file(".hst"), scales)?;
        let drift = wamit::read_mean_drift(&file(".8"), scales)?;
        let (headings_rad, excitation) = to_body_headings(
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
        );
        let drift_signs = [s[0], s[1], s[5]];
        let (drift_headings_rad, drift_values) = to_body_headings(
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
        );
        Ok(Self {
            omegas: rad.omegas,
            added_mass: rad.added_mass.iter().map(|m| transform(m, &s)).collect(),
            damping: rad.damping.iter().map(|m| transform(m, &s)).collect(),
            added_mass_zero: rad.a_zero.map(|m| transform(&m, &s)),
            added_mass_infinite: transform(&a_inf, &s),
            restoring: transform(&hst, &s),
            excitation_omegas: exc.omegas,
            headings_rad,
            excitation,
            drift_omegas: drift.omegas,
            drift_headings_rad,
            drift: drift_values,
            rho: source.rho_kg_m3,
            g: source.g_m_s2,
        })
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
