//! Reader of WAMIT numeric output (.1 added mass and damping, .3 excitation, .hst restoring,
//! .8, .9 and .7 mean drift): the lingua franca of BEM codes, so a user can drop in WAMIT, Capytaine or
//! NEMOH results.
//!
//! Conventions, made explicit (WAMIT manual, "numeric output files"):
//! - headerless text; PER is the period (s); PER = −1 is ω = 0 and PER = 0 is ω = ∞ (added
//!   mass only on those rows); zero entries may be omitted;
//! - non-dimensional values with length scale L: A = ρ L^k Ā, B = ρ L^k ω B̄ (k = 3, 4, 5 for
//!   translation-translation, mixed, rotation-rotation); X = ρ g A L^m X̄ (m = 2 forces, 3
//!   moments); C = ρ g L^k C̄ (k = 2 for (3,3), 3 for (3,4) (3,5), 4 rotation-rotation);
//!   mean drift F = ρ g A² L^k F̄ (k = 1 forces, 2 moments);
//! - complex amplitudes in e^{+iωt}: a wave ζ = Re{A e^{iωt}} at the origin gives
//!   F = Re{X A e^{iωt}};
//! - β is the wave propagation direction from the body x axis, degrees.
//!
//! Values are returned dimensional, in the file's frame; [`super::HydroDatabase`] turns them
//! into the body frame.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Complex, Matrix6};
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
#[error("{}:{line}: {reason}", file.display())]
pub struct HydroFileError {
    pub file: PathBuf,
    /// 1-based line (0 when the problem is the file as a whole).
    pub line: usize,
    pub reason: String,
}

fn err(file: &Path, line: usize, reason: impl Into<String>) -> HydroFileError {
    HydroFileError {
        file: file.to_path_buf(),
        line,
        reason: reason.into(),
    }
}

/// Scales of the non-dimensional values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    pub rho: f64,
    pub g: f64,
    pub length_m: f64,
}

/// Frequency of a row: None = ω = 0, Some(inf) = ω = ∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frequency {
    Zero,
    Infinite,
    Finite(f64),
}

fn frequency(per: f64) -> Frequency {
    if per == -1.0 {
        Frequency::Zero
    } else if per == 0.0 {
        Frequency::Infinite
    } else {
        Frequency::Finite(2.0 * std::f64::consts::PI / per)
    }
}

/// Key for maps of frequencies: ω rounded to 1e-9 rad/s, so equal periods meet.
fn key(w: f64) -> i64 {
    (w * 1e9).round() as i64
}

fn read(file: &Path) -> Result<String, HydroFileError> {
    std::fs::read_to_string(file).map_err(|e| err(file, 0, format!("cannot read: {e}")))
}

/// Parses the numeric columns of each non-empty line, checking the column count.
fn rows<'a>(
    file: &'a Path,
    text: &'a str,
    columns: &'a [usize],
) -> impl Iterator<Item = Result<(usize, Vec<f64>), HydroFileError>> + 'a {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(move |(i, l)| {
            let line = i + 1;
            let v: Result<Vec<f64>, _> = l.split_whitespace().map(|t| t.parse::<f64>()).collect();
            let v =
                v.map_err(|e| err(file, line, format!("not a number ({e}): `{}`", l.trim())))?;
            if !columns.contains(&v.len()) {
                return Err(err(
                    file,
                    line,
                    format!("expected {columns:?} columns, found {}", v.len()),
                ));
            }
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                return Err(err(file, line, format!("non-finite value {bad}")));
            }
            Ok((line, v))
        })
}

fn mode(file: &Path, line: usize, v: f64) -> Result<usize, HydroFileError> {
    if v.fract() == 0.0 && (1.0..=6.0).contains(&v) {
        Ok(v as usize - 1)
    } else {
        Err(err(
            file,
            line,
            format!("mode index must be 1..=6, got {v}"),
        ))
    }
}

fn rot(i: usize) -> i32 {
    (i >= 3) as i32
}

/// Added mass and damping of a .1 file.
#[derive(Debug, Clone, PartialEq)]
pub struct Radiation {
    pub a_zero: Option<Matrix6<f64>>,
    pub a_infinite: Option<Matrix6<f64>>,
    /// Ascending ω.
    pub omegas: Vec<f64>,
    pub added_mass: Vec<Matrix6<f64>>,
    pub damping: Vec<Matrix6<f64>>,
    /// How the file runs: its finite frequencies in the order written.
    pub written: WrittenOrder,
    /// Diagonal damping below zero beyond round-off, as read: judged by
    /// [`check_damping`] on the frequencies the plant keeps (a cut-off may drop them).
    pub negative_damping: Vec<NegativeDamping>,
}

/// A B_kk(ω) < 0 entry of a `.1`, with the mode's largest |B_kk| over the file.
#[derive(Debug, Clone, PartialEq)]
pub struct NegativeDamping {
    pub line: usize,
    pub omega: f64,
    pub mode: usize,
    pub value: f64,
    pub peak: f64,
}

/// A body radiating waves loses energy: B_kk(ω) ≥ 0. A value below −1e-6 of the mode's
/// largest is no solver round-off (that is ~1e-9) but a sign error or a broken solve, and
/// would feed energy into the simulation. Entries above `omega_max` (the plant file's cut-off,
/// which drops them) are not judged.
pub fn check_damping(
    file: &Path,
    r: &Radiation,
    omega_max: Option<f64>,
) -> Result<(), HydroFileError> {
    let kept = |w: f64| omega_max.is_none_or(|m| w <= m);
    match r
        .negative_damping
        .iter()
        .find(|n| kept(n.omega) && -n.value > 1e-6 * n.peak)
    {
        None => Ok(()),
        Some(n) => Err(err(
            file,
            n.line,
            format!(
                "negative radiation damping B{mode}{mode} = {b:.4e} at period {period:.4} s (ω = {w:.4} rad/s), {share:.2e} of the mode's largest {peak:.4e}: a radiating body loses energy (B ≥ 0); check the solve or the sign convention, or drop noisy high frequencies with hydrodynamics.omega_max_rad_s",
                mode = n.mode + 1,
                b = n.value,
                period = 2.0 * std::f64::consts::PI / n.omega,
                w = n.omega,
                share = -n.value / n.peak,
                peak = n.peak
            ),
        )),
    }
}

/// The finite frequencies of a file in the order it writes them, and its last line: WAMIT
/// writes every output of a run at the same periods in the same order, which is how a file cut
/// at a frequency boundary (where no row is incomplete) is still found out
/// ([`check_not_cut_short`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WrittenOrder {
    pub omegas: Vec<f64>,
    pub last_line: usize,
}

impl WrittenOrder {
    fn saw(&mut self, w: f64, line: usize) {
        if self.omegas.last().map(|l| key(*l)) != Some(key(w))
            && !self.omegas.iter().any(|o| key(*o) == key(w))
        {
            self.omegas.push(w);
        }
        self.last_line = self.last_line.max(line);
    }
}

/// Refuses `file` when its frequencies, in the order written, are a strict beginning of the
/// radiation file's: it was cut short — at a frequency boundary, so no row of it is incomplete.
pub fn check_not_cut_short(
    file: &Path,
    written: &WrittenOrder,
    radiation: &WrittenOrder,
) -> Result<(), HydroFileError> {
    let (n, all) = (written.omegas.len(), &radiation.omegas);
    let prefix = n < all.len()
        && written
            .omegas
            .iter()
            .zip(all)
            .all(|(a, b)| key(*a) == key(*b));
    if !prefix {
        return Ok(());
    }
    let period = |w: f64| 2.0 * std::f64::consts::PI / w;
    Err(err(
        file,
        written.last_line,
        format!(
            "ends after period {:.4} s, the {n}th of the {} periods the radiation file has, in its order: cut short (a run writes every file at the same periods; the next would be {:.4} s)",
            period(written.omegas[n - 1]),
            all.len(),
            period(all[n])
        ),
    ))
}

pub fn read_radiation(file: &Path, s: Scales) -> Result<Radiation, HydroFileError> {
    let text = read(file)?;
    let mut a0 = None;
    let mut ainf = None;
    let mut finite: BTreeMap<i64, (f64, Matrix6<f64>, Matrix6<f64>)> = BTreeMap::new();
    // Which (i, j) entries each frequency has: every frequency must have the same ones (WAMIT
    // omits zero entries, but the same ones at every frequency), else the file is incomplete.
    // Per frequency: (ω, entries present, its last line).
    let mut present: BTreeMap<i64, (f64, u64, usize)> = BTreeMap::new();
    let mut written = WrittenOrder::default();
    // Negative diagonal damping as read: (line, ω, mode, value), judged once each mode's
    // largest value is known.
    let mut negative: Vec<(usize, f64, usize, f64)> = Vec::new();
    for row in rows(file, &text, &[4, 5]) {
        let (line, v) = row?;
        let (i, j) = (mode(file, line, v[1])?, mode(file, line, v[2])?);
        let scale = s.rho * s.length_m.powi(3 + rot(i) + rot(j));
        match frequency(v[0]) {
            Frequency::Zero => a0.get_or_insert_with(Matrix6::zeros)[(i, j)] = v[3] * scale,
            Frequency::Infinite => ainf.get_or_insert_with(Matrix6::zeros)[(i, j)] = v[3] * scale,
            Frequency::Finite(w) => {
                if v.len() != 5 {
                    return Err(err(
                        file,
                        line,
                        "a finite-period row needs A and B (5 columns)",
                    ));
                }
                let e = finite
                    .entry(key(w))
                    .or_insert((w, Matrix6::zeros(), Matrix6::zeros()));
                e.1[(i, j)] = v[3] * scale;
                e.2[(i, j)] = v[4] * scale * w;
                if i == j && v[4] < 0.0 {
                    negative.push((line, w, i, v[4] * scale * w));
                }
                written.saw(w, line);
                let p = present.entry(key(w)).or_insert((w, 0, line));
                p.1 |= 1 << (6 * i + j);
                p.2 = p.2.max(line);
            }
        }
    }
    if finite.is_empty() {
        return Err(err(file, 0, "no finite-frequency rows"));
    }
    let all = present.values().fold(0u64, |a, (_, m, _)| a | m);
    for (w, m, last_line) in present.values() {
        if *m != all {
            let missing: Vec<String> = (0..36)
                .filter(|b| all & !m & (1 << b) != 0)
                .map(|b| format!("({}, {})", b / 6 + 1, b % 6 + 1))
                .collect();
            return Err(err(
                file,
                *last_line,
                format!(
                    "incomplete: period {:.4} s (ω = {w:.4} rad/s) lacks modes {} that other periods have (missing after this line: the file cut short, or a row lost)",
                    2.0 * std::f64::consts::PI / w,
                    missing.join(" ")
                ),
            ));
        }
    }
    let negative_damping = negative
        .into_iter()
        .map(|(line, omega, mode, value)| NegativeDamping {
            line,
            omega,
            mode,
            value,
            peak: finite
                .values()
                .map(|(_, _, d)| d[(mode, mode)].abs())
                .fold(0.0, f64::max),
        })
        .collect();
    let (omegas, (added_mass, damping)) = finite.into_values().map(|(w, a, b)| (w, (a, b))).unzip();
    Ok(Radiation {
        a_zero: a0,
        a_infinite: ainf,
        omegas,
        added_mass,
        damping,
        written,
        negative_damping,
    })
}

/// Rows keyed by frequency and heading, as read.
type Grid<T> = BTreeMap<i64, (f64, BTreeMap<i64, (f64, T)>)>;

/// Which modes each (ω, β) cell of a file has: at each heading, every frequency must have the
/// modes any frequency has there — a file cut short (even at a line boundary) or with a row
/// lost is refused by name. (WAMIT omits zero entries, e.g. roll in head seas on a symmetric
/// hull: which ones depends on the heading, not on the frequency.)
#[derive(Default)]
struct Presence {
    /// (ω, β) → (ω, β, slots present, the cell's last line).
    cells: BTreeMap<(i64, i64), (f64, f64, u8, usize)>,
    headings: BTreeMap<i64, f64>,
    /// The last line read.
    last_line: usize,
}

impl Presence {
    fn mark(&mut self, w: f64, beta_deg: f64, slot: usize, line: usize) {
        let cell = self
            .cells
            .entry((key(w), key(beta_deg)))
            .or_insert((w, beta_deg, 0, line));
        cell.2 |= 1 << slot;
        cell.3 = cell.3.max(line);
        self.headings.insert(key(beta_deg), beta_deg);
        self.last_line = self.last_line.max(line);
    }

    /// `names[slot]` is the mode number a slot is written as.
    fn check(&self, file: &Path, names: &[usize]) -> Result<(), HydroFileError> {
        let freqs: BTreeMap<i64, f64> = self.cells.values().map(|c| (key(c.0), c.0)).collect();
        for (kb, b) in &self.headings {
            let all = self
                .cells
                .iter()
                .filter(|((_, hb), _)| hb == kb)
                .fold(0u8, |a, (_, c)| a | c.2);
            for (kw, w) in &freqs {
                let cell = self.cells.get(&(*kw, *kb));
                let have = cell.map(|c| c.2).unwrap_or(0);
                if have != all {
                    // Where the row is missing: after the cell's last row, or (no row of it at
                    // all) at the end of the file.
                    let line = cell.map(|c| c.3).unwrap_or(self.last_line);
                    let missing: Vec<String> = (0..names.len())
                        .filter(|s| all & !have & (1 << s) != 0)
                        .map(|s| names[s].to_string())
                        .collect();
                    return Err(err(
                        file,
                        line,
                        format!(
                            "incomplete: period {:.4} s (ω = {w:.4} rad/s), heading {b}° lacks mode(s) {} that other periods have at this heading (missing after this line: the file cut short, or a row lost)",
                            2.0 * std::f64::consts::PI / w,
                            missing.join(", ")
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Frequencies, headings and values [ω][β] of a grid read from a file.
type FlatGrid<T> = (Vec<f64>, Vec<f64>, Vec<Vec<T>>);

/// (ω ascending, headings as written ascending, values [ω][β]); every frequency must have the
/// same headings.
fn flatten_grid<T>(file: &Path, map: Grid<T>, empty: &str) -> Result<FlatGrid<T>, HydroFileError> {
    let Some(first) = map.values().next() else {
        return Err(err(file, 0, empty));
    };
    let headings_deg: Vec<f64> = first.1.values().map(|(b, _)| *b).collect();
    let mut omegas = Vec::new();
    let mut values = Vec::new();
    for (w, by_beta) in map.into_values() {
        let betas: Vec<f64> = by_beta.values().map(|(b, _)| *b).collect();
        if betas != headings_deg {
            return Err(err(
                file,
                0,
                format!("ω = {w:.4} rad/s has headings {betas:?}, others have {headings_deg:?}"),
            ));
        }
        omegas.push(w);
        values.push(by_beta.into_values().map(|(_, x)| x).collect());
    }
    Ok((omegas, headings_deg, values))
}

/// Excitation of a .3 file: per ω (ascending), per β (ascending, degrees as written), 6 modes.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    pub omegas: Vec<f64>,
    pub headings_deg: Vec<f64>,
    /// [ω][β][mode]
    pub values: Vec<Vec<[Complex<f64>; 6]>>,
    pub written: WrittenOrder,
}

pub fn read_excitation(file: &Path, s: Scales) -> Result<Excitation, HydroFileError> {
    let text = read(file)?;
    let mut map: Grid<[Complex<f64>; 6]> = BTreeMap::new();
    let mut present = Presence::default();
    let mut written = WrittenOrder::default();
    for row in rows(file, &text, &[7]) {
        let (line, v) = row?;
        let w = match frequency(v[0]) {
            Frequency::Finite(w) => w,
            _ => return Err(err(file, line, "excitation rows need a finite period")),
        };
        let i = mode(file, line, v[2])?;
        let scale = s.rho * s.g * s.length_m.powi(2 + rot(i));
        let by_beta = &mut map.entry(key(w)).or_insert((w, BTreeMap::new())).1;
        let slot = by_beta
            .entry(key(v[1]))
            .or_insert((v[1], [Complex::new(0.0, 0.0); 6]));
        slot.1[i] = Complex::new(v[5] * scale, v[6] * scale);
        present.mark(w, v[1], i, line);
        written.saw(w, line);
    }
    present.check(file, &[1, 2, 3, 4, 5, 6])?;
    let (omegas, headings_deg, values) = flatten_grid(file, map, "no excitation rows")?;
    Ok(Excitation {
        omegas,
        headings_deg,
        values,
        written,
    })
}

/// Restoring of a .hst file.
pub fn read_restoring(file: &Path, s: Scales) -> Result<Matrix6<f64>, HydroFileError> {
    let text = read(file)?;
    let mut c = Matrix6::zeros();
    let mut any = false;
    for row in rows(file, &text, &[3]) {
        let (line, v) = row?;
        let (i, j) = (mode(file, line, v[0])?, mode(file, line, v[1])?);
        // k = 2 for (3,3); 3 for heave-rotation; 4 for rotation-rotation.
        let k = 2 + rot(i) + rot(j);
        c[(i, j)] = v[2] * s.rho * s.g * s.length_m.powi(k);
        any = true;
    }
    if !any {
        return Err(err(file, 0, "no restoring entries"));
    }
    Ok(c)
}

/// Unidirectional mean drift of a .8 file (surge, sway, yaw), per ω and β, N/m² and N·m/m².
#[derive(Debug, Clone, PartialEq)]
pub struct MeanDrift {
    pub omegas: Vec<f64>,
    pub headings_deg: Vec<f64>,
    /// [ω][β][surge, sway, yaw]
    pub values: Vec<Vec<[f64; 3]>>,
    pub written: WrittenOrder,
}

/// Reads a mean-drift file in the `.8` layout (also that of `.7` and `.9`). `body_moments`
/// accepts the rows with mode −4…−6 that a WAMIT `.9` carries (mean moments in body-fixed
/// axes); they are checked and skipped: the plant's yaw drift is the moment about the vertical
/// axis through the origin (mode 6), the one the momentum `.8` gives, so every source means the
/// same thing. A file with −6 rows but no mode-6 rows is refused rather than taken as yaw.
pub fn read_mean_drift(
    file: &Path,
    s: Scales,
    body_moments: bool,
) -> Result<MeanDrift, HydroFileError> {
    let text = read(file)?;
    let mut map: Grid<[f64; 3]> = BTreeMap::new();
    let mut present = Presence::default();
    let mut written = WrittenOrder::default();
    let mut body_yaw_line = None;
    let mut any_yaw = false;
    for row in rows(file, &text, &[8]) {
        let (line, v) = row?;
        let w = match frequency(v[0]) {
            Frequency::Finite(w) => w,
            _ => return Err(err(file, line, "drift rows need a finite period")),
        };
        if body_moments && v[3].fract() == 0.0 && (-6.0..=-4.0).contains(&v[3]) {
            if v[3] == -6.0 {
                body_yaw_line.get_or_insert(line);
            }
            continue;
        }
        if (v[1] - v[2]).abs() > 1e-9 {
            continue; // bidirectional terms are not used
        }
        let i = mode(file, line, v[3])?;
        any_yaw |= i == 5;
        let slot = match i {
            0 => 0,
            1 => 1,
            5 => 2,
            _ => continue, // heave/roll/pitch drift are not used
        };
        let scale = s.rho * s.g * s.length_m.powi(1 + rot(i));
        let by_beta = &mut map.entry(key(w)).or_insert((w, BTreeMap::new())).1;
        by_beta.entry(key(v[1])).or_insert((v[1], [0.0; 3])).1[slot] = v[6] * scale;
        present.mark(w, v[1], slot, line);
        written.saw(w, line);
    }
    if let (Some(line), false) = (body_yaw_line, any_yaw) {
        return Err(err(
            file,
            line,
            "only body-axes yaw moments (mode −6), no mode-6 rows: the plant's yaw drift is the moment about the vertical axis through the origin, as in a momentum .8",
        ));
    }
    present.check(file, &[1, 2, 6])?;
    let (omegas, headings_deg, values) = flatten_grid(file, map, "no unidirectional drift rows")?;
    Ok(MeanDrift {
        omegas,
        headings_deg,
        values,
        written,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hf_wamit_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    const S: Scales = Scales {
        rho: 1025.0,
        g: 9.81,
        length_m: 2.0,
    };

    #[test]
    fn radiation_rows_and_limits_are_redimensionalised() {
        let p = tmp("a.1", "-1 2 2 3.0\n0 2 2 1.0\n6.283185307179586 2 2 2.0 0.5\n6.283185307179586 4 2 0.1 0.01\n");
        let r = read_radiation(&p, S).unwrap();
        assert_eq!(r.omegas.len(), 1);
        assert!((r.omegas[0] - 1.0).abs() < 1e-12);
        assert_eq!(r.a_zero.unwrap()[(1, 1)], 3.0 * 1025.0 * 8.0);
        assert_eq!(r.a_infinite.unwrap()[(1, 1)], 1.0 * 1025.0 * 8.0);
        assert_eq!(r.added_mass[0][(1, 1)], 2.0 * 1025.0 * 8.0);
        assert!((r.damping[0][(1, 1)] - 0.5 * 1025.0 * 8.0 * 1.0).abs() < 1e-9);
        // Mixed rotation-translation: L^4.
        assert!((r.added_mass[0][(3, 1)] - 0.1 * 1025.0 * 16.0).abs() < 1e-9);
    }

    #[test]
    fn excitation_restoring_and_drift() {
        let p = tmp(
            "a.3",
            "10.0 90.0 3 2.0 0.0 1.5 -1.0\n10.0 90.0 4 2.0 0.0 0.5 0.25\n10.0 0.0 3 1 0 1 0\n",
        );
        let x = read_excitation(&p, S).unwrap();
        assert_eq!(x.headings_deg, vec![0.0, 90.0]);
        let heave = x.values[0][1][2];
        assert!(
            (heave.re - 1.5 * 1025.0 * 9.81 * 4.0).abs() < 1e-6
                && (heave.im + 1025.0 * 9.81 * 4.0).abs() < 1e-6
        );
        assert!((x.values[0][1][3].re - 0.5 * 1025.0 * 9.81 * 8.0).abs() < 1e-6);
        let p = tmp("a.hst", "3 3 1.0\n4 4 0.5\n3 5 0.1\n");
        let c = read_restoring(&p, S).unwrap();
        assert!((c[(2, 2)] - 1025.0 * 9.81 * 4.0).abs() < 1e-6);
        assert!((c[(2, 4)] - 0.1 * 1025.0 * 9.81 * 8.0).abs() < 1e-6);
        assert!((c[(3, 3)] - 0.5 * 1025.0 * 9.81 * 16.0).abs() < 1e-6);
        let p = tmp("a.8", "10.0 90.0 90.0 2 0.3 0 0.3 0\n10.0 90.0 90.0 6 0.1 180 -0.1 0\n10.0 90.0 0.0 2 9 0 9 0\n");
        let d = read_mean_drift(&p, S, false).unwrap();
        assert!((d.values[0][0][1] - 0.3 * 1025.0 * 9.81 * 2.0).abs() < 1e-6);
        assert!((d.values[0][0][2] + 0.1 * 1025.0 * 9.81 * 4.0).abs() < 1e-6);
    }

    #[test]
    fn garbled_and_missing_files_name_file_and_line() {
        let p = tmp("bad.1", "-1 1 1 1.0\n\n6.28 1 1 zwei 0.1\n");
        let e = read_radiation(&p, S).unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.to_string().contains("bad.1:3: not a number"), "{e}");
        let p = tmp("bad.3", "10 0 7 1 0 1 0\n");
        assert!(read_excitation(&p, S)
            .unwrap_err()
            .to_string()
            .contains(":1: mode index must be 1..=6"));
        let p = tmp("short.hst", "3 3\n");
        assert_eq!(read_restoring(&p, S).unwrap_err().line, 1);
        let p = tmp("nan.1", "6.28 1 1 NaN 0.1\n");
        assert!(read_radiation(&p, S)
            .unwrap_err()
            .reason
            .contains("non-finite"));
        let e = read_radiation(Path::new("/nonexistent/x.1"), S).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/x.1:0: cannot read"));
    }

    #[test]
    fn negative_radiation_damping_is_refused_by_line_but_round_off_is_not() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/hydro/shuttle_tanker");
        let text = std::fs::read_to_string(src.join("tanker.1")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        // The sway damping row of a mid-range period.
        let at = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| {
                let v: Vec<&str> = l.split_whitespace().collect();
                v.len() == 5 && v[1] == "2" && v[2] == "2"
            })
            .nth(20)
            .unwrap()
            .0;
        let with_b = |factor: f64| {
            let mut kept: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            let v: Vec<&str> = lines[at].split_whitespace().collect();
            let peak = lines
                .iter()
                .filter_map(|l| {
                    let v: Vec<&str> = l.split_whitespace().collect();
                    (v.len() == 5 && v[1] == "2" && v[2] == "2").then(|| {
                        let per: f64 = v[0].parse().unwrap();
                        v[4].parse::<f64>().unwrap().abs() * 2.0 * std::f64::consts::PI / per
                    })
                })
                .fold(0.0, f64::max);
            let per: f64 = v[0].parse().unwrap();
            let new_b = -factor * peak * per / (2.0 * std::f64::consts::PI);
            kept[at] = format!("{} {} {} {} {new_b:e}", v[0], v[1], v[2], v[3]);
            tmp(&format!("negb_{factor}.1"), &(kept.join("\n") + "\n"))
        };
        let file = with_b(0.01);
        let r = read_radiation(&file, S).unwrap();
        let e = check_damping(&file, &r, None).unwrap_err();
        assert_eq!(e.line, at + 1, "{e}");
        assert!(e.reason.contains("negative radiation damping B22"), "{e}");
        // Above a cut-off that drops it, it is not judged.
        let w = r.negative_damping[0].omega;
        assert!(check_damping(&file, &r, Some(w * 0.99)).is_ok());
        assert!(check_damping(&file, &r, Some(w * 1.01)).is_err());
        let file = with_b(1e-9);
        assert!(check_damping(&file, &read_radiation(&file, S).unwrap(), None).is_ok());
    }

    #[test]
    fn files_cut_short_at_a_line_boundary_are_refused_naming_what_is_missing() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/hydro/shuttle_tanker");
        for (ext, check) in [("3", 0), ("8", 1), ("1", 2)] {
            let text = std::fs::read_to_string(src.join(format!("tanker.{ext}"))).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            // Drop the last line (a whole entry), and separately one line from the middle.
            for cut in [lines.len() - 1, lines.len() / 2] {
                let mut kept = lines.clone();
                kept.remove(cut);
                let p = tmp(&format!("cut{cut}.{ext}"), &(kept.join("\n") + "\n"));
                let e = match check {
                    0 => read_excitation(&p, S).map(|_| ()).unwrap_err(),
                    1 => read_mean_drift(&p, S, false).map(|_| ()).unwrap_err(),
                    _ => read_radiation(&p, S).map(|_| ()).unwrap_err(),
                };
                assert!(
                    e.reason.contains("incomplete") && e.reason.contains("lacks mode"),
                    ".{ext} cut at {cut}: {e}"
                );
                // The line named is where the row is missing: the file's end when cut there,
                // and within a line or so of the row removed otherwise (the cell's last row).
                if cut == lines.len() - 1 {
                    assert_eq!(e.line, kept.len(), ".{ext} cut at its end: {e}");
                } else {
                    assert!(
                        e.line > 0 && e.line <= kept.len(),
                        ".{ext} cut at {cut}: {e}"
                    );
                }
            }
            // Intact, it reads.
            let p = tmp(&format!("whole.{ext}"), &text);
            match check {
                0 => assert!(read_excitation(&p, S).is_ok()),
                1 => assert!(read_mean_drift(&p, S, false).is_ok()),
                _ => assert!(read_radiation(&p, S).is_ok()),
            }
        }
    }
}
