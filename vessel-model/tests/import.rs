//! Third-party data sets built from the bundled tanker's files in temporary folders: a
//! one-sided heading set mirrored against the full set, refused incomplete sets, drift from
//! `.9` against `.8`, the drift-source choice, a `.hst` without gravity, the frequency cut-off.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use shared_types::config::{parse_toml, VesselConfig};
use vessel_model::hydro::{heading_weights, DriftSource};
use vessel_model::{HydroDatabase, HydroSource};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn vessel() -> VesselConfig {
    VesselConfig::load(&repo("config/vessels/shuttle_tanker.toml")).unwrap()
}

fn tanker(ext: &str) -> String {
    std::fs::read_to_string(repo(&format!("data/hydro/shuttle_tanker/tanker.{ext}"))).unwrap()
}

/// A fresh folder holding `files` (extension → text) as `t.<ext>`; the stem.
fn data_set(name: &str, files: &[(&str, String)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hf_import_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (ext, text) in files {
        std::fs::write(dir.join(format!("t.{ext}")), text).unwrap();
    }
    dir.join("t")
}

/// `[hydrodynamics]` of a plant file naming `stem`, with `extra` keys (parsed as the plant
/// file is, so the keys' spelling is tested too).
fn source(stem: &Path, extra: &str) -> HydroSource {
    #[derive(serde::Deserialize)]
    struct Plant {
        hydrodynamics: HydroSource,
    }
    let text = format!(
        "[hydrodynamics]\nwamit = {:?}\nrho_kg_m3 = 1025.0\ng_m_s2 = 9.81\nframe = \"x-forward-y-port-z-up\"\n{extra}\n",
        stem.display().to_string()
    );
    parse_toml::<Plant>(Path::new("plant.toml"), &text)
        .unwrap()
        .hydrodynamics
}

fn load(stem: &Path, extra: &str) -> Result<HydroDatabase, vessel_model::HydroFileError> {
    HydroDatabase::load(&source(stem, extra), Path::new("/"), &vessel().mass)
}

/// The error of a load that must fail (the database itself is too large to print).
fn refused(r: Result<HydroDatabase, vessel_model::HydroFileError>) -> vessel_model::HydroFileError {
    match r {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

fn full() -> HydroDatabase {
    load(&repo("data/hydro/shuttle_tanker/tanker"), "").unwrap()
}

/// Rows of a `.3` / `.8` text whose heading (column 2) satisfies `keep`.
fn rows_with(text: &str, keep: impl Fn(f64) -> bool) -> String {
    text.lines()
        .filter(|l| {
            let b: f64 = l.split_whitespace().nth(1).unwrap().parse().unwrap();
            keep(b)
        })
        .map(|l| format!("{l}\n"))
        .collect()
}

fn half_circle(name: &str) -> PathBuf {
    let side = |b: f64| b <= 180.0 + 1e-6;
    data_set(
        name,
        &[
            ("1", tanker("1")),
            ("3", rows_with(&tanker("3"), side)),
            ("hst", tanker("hst")),
            ("8", rows_with(&tanker("8"), side)),
        ],
    )
}

/// Index of `h` in an ascending heading grid (within 1e-9 rad, either side of ±π).
fn index_of(grid: &[f64], h: f64) -> usize {
    let (i, j, t) = heading_weights(grid, h);
    let k = if t < 0.5 { i } else { j };
    let d = shared_types::frames::wrap_to_pi(grid[k] - h).abs();
    assert!(d < 1e-9, "heading {h} not in the grid ({d})");
    k
}

#[test]
fn a_half_circle_set_of_a_symmetric_hull_is_mirrored_and_matches_the_full_set() {
    let full = full();
    let stem = half_circle("half");
    let half = load(&stem, "symmetry = \"port-starboard\"").unwrap();
    assert!(half.coverage.excitation_mirrored && half.coverage.drift_mirrored);
    assert_eq!(half.headings_rad.len(), 24);
    assert_eq!(half.drift_headings_rad.len(), 24);
    // The headings the half set lacks: 195°..345° as written, i.e. body headings in (0, π)
    // (the file's y is to port).
    let missing: Vec<f64> = (13..24)
        .map(|s| shared_types::frames::wrap_to_pi(-(s as f64 * 15.0).to_radians()))
        .collect();
    // "Within 1 % in magnitude with the right signs": | |mirrored| − |full| | within 1 % of the
    // mode's largest value (excitation: over the headings at that ω; drift: over the table, the
    // drift of the longest waves being numerically zero), and no sign flip (phase within 90°,
    // or the same sign) wherever the value is at least 5 % of that. The full set's own
    // port/starboard differences are what remains: up to 15° of phase in roll and yaw at
    // 0.05 rad/s, where the roll moment is nearly all hydrostatic.
    let (mut worst_x, mut worst_phase, mut worst_d) = (0.0f64, 0.0f64, 0.0f64);
    for (wi, w) in full.excitation_omegas.iter().enumerate() {
        let (xf, xh) = (full.excitation_at(*w), half.excitation_at(*w));
        assert_eq!(half.excitation_omegas[wi].to_bits(), w.to_bits());
        for k in 0..6 {
            let peak = xf.iter().map(|x| x[k].norm()).fold(0.0, f64::max);
            for h in &missing {
                let (f, m) = (
                    xf[index_of(&full.headings_rad, *h)][k],
                    xh[index_of(&half.headings_rad, *h)][k],
                );
                let rel = (m.norm() - f.norm()).abs() / peak;
                worst_x = worst_x.max(rel);
                assert!(rel <= 0.01, "ω {w} mode {k} β {h}: mirrored {m} full {f}");
                if f.norm() >= 0.05 * peak {
                    let phase = (m * f.conj()).arg().abs().to_degrees();
                    worst_phase = worst_phase.max(phase);
                    assert!(phase < 90.0, "ω {w} mode {k} β {h}: mirrored {m} full {f}");
                }
            }
        }
    }
    for k in 0..3 {
        let peak = full
            .drift
            .iter()
            .flatten()
            .map(|d| d[k].abs())
            .fold(0.0, f64::max);
        for w in &full.drift_omegas {
            let (df, dh) = (full.drift_at(*w), half.drift_at(*w));
            for h in &missing {
                let (f, m) = (
                    df[index_of(&full.drift_headings_rad, *h)][k],
                    dh[index_of(&half.drift_headings_rad, *h)][k],
                );
                let rel = (m.abs() - f.abs()).abs() / peak;
                worst_d = worst_d.max(rel);
                assert!(rel <= 0.01, "ω {w} drift {k} β {h}: mirrored {m} full {f}");
                if f.abs() >= 0.05 * peak {
                    assert_eq!(m.signum(), f.signum(), "ω {w} drift {k} β {h}");
                }
            }
        }
    }
    println!(
        "mirrored vs full: excitation magnitude {worst_x:.3e} of the peak, phase {worst_phase:.2}° at most; drift {worst_d:.3e} of the peak"
    );
    // The starboard-going beam sea of the mirrored set (β 270° as written = body +90°) has
    // real sway, roll and yaw: what interpolating across the missing side would make zero.
    let beam = half.excitation_at(0.8)[index_of(&half.headings_rad, PI / 2.0)];
    assert!(beam[1].norm() > 1e5 && beam[3].norm() > 1e5, "{beam:?}");
    // Without the key, the data are found symmetric (no coupling between the symmetric and
    // antisymmetric modes) and mirrored alike.
    let found = load(&stem, "").unwrap_or_else(|e| panic!("{e}"));
    assert!(found.coverage.excitation_mirrored);
    assert!(found
        .coverage
        .symmetry_basis
        .unwrap()
        .contains("found in the data"));
    assert_eq!(found.excitation[3][5], half.excitation[3][5]);
}

#[test]
fn incomplete_or_asymmetric_sets_are_refused_naming_the_missing_range() {
    // One side, but the plant file says the hull is not symmetric.
    let stem = half_circle("declared_asym");
    let e = refused(load(&stem, "symmetry = \"none\""));
    assert!(e.file.ends_with("t.3"), "{e}");
    assert!(
        e.reason.contains("between 180.0° and 360.0°") && e.reason.contains("symmetry"),
        "{e}"
    );
    // One side of data whose head-sea sway excitation is not zero: asymmetric, refused when
    // nothing is declared.
    let asym: String = rows_with(&tanker("3"), |b| b <= 180.0 + 1e-6)
        .lines()
        .map(|l| {
            let c: Vec<&str> = l.split_whitespace().collect();
            if c[1].parse::<f64>().unwrap() == 0.0 && c[2] == "2" {
                format!("{} {} 2 100.0 0.0 100.0 0.0\n", c[0], c[1])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let stem = data_set(
        "asym",
        &[
            ("1", tanker("1")),
            ("3", asym),
            ("hst", tanker("hst")),
            ("8", rows_with(&tanker("8"), |b| b <= 180.0 + 1e-6)),
        ],
    );
    let e = refused(load(&stem, ""));
    assert!(
        e.reason.contains("between 180.0° and 360.0°") && e.reason.contains("couple"),
        "{e}"
    );
    // Both sides, but 285°..345° missing: not a mirror image of anything, refused.
    let stem = data_set(
        "gap",
        &[
            ("1", tanker("1")),
            ("3", rows_with(&tanker("3"), |b| b <= 270.0 + 1e-6)),
            ("hst", tanker("hst")),
            ("8", tanker("8")),
        ],
    );
    let e = refused(load(&stem, "symmetry = \"port-starboard\""));
    assert!(
        e.file.ends_with("t.3") && e.reason.contains("between 270.0° and 360.0°"),
        "{e}"
    );
    // A single-heading drift table is refused, not applied to every direction.
    let stem = data_set(
        "single",
        &[
            ("1", tanker("1")),
            ("3", tanker("3")),
            ("hst", tanker("hst")),
            ("8", rows_with(&tanker("8"), |b| b == 90.0)),
        ],
    );
    let e = refused(load(&stem, ""));
    assert!(
        e.file.ends_with("t.8") && e.reason.contains("a single drift heading (90.0°)"),
        "{e}"
    );
}

/// The `.8` rows in a WAMIT `.9`'s layout: the same columns, every mode 1..6 and the body-axes
/// moments −4..−6 (made different from the global ones so that using them would show).
fn as_dot9(dot8: &str) -> String {
    let mut out = String::new();
    for l in dot8.lines() {
        let c: Vec<&str> = l.split_whitespace().collect();
        out += &format!("{l}\n");
        if c[3] == "2" {
            for i in ["3", "4", "5", "-4", "-5", "-6"] {
                out += &format!("{} {} {} {i} 9.5 0.0 9.5 0.0\n", c[0], c[1], c[2]);
            }
        }
    }
    out
}

#[test]
fn drift_from_a_dot9_equals_the_dot8_and_the_key_picks_the_source() {
    let full = full();
    assert_eq!(full.drift_source, DriftSource::Momentum);
    let base = [
        ("1", tanker("1")),
        ("3", tanker("3")),
        ("hst", tanker("hst")),
    ];
    let nine = as_dot9(&tanker("8"));
    assert!(nine.contains(" -6 "));
    let stem = data_set(
        "dot9",
        &[
            base[0].clone(),
            base[1].clone(),
            base[2].clone(),
            ("9", nine.clone()),
        ],
    );
    let db = load(&stem, "").unwrap();
    assert_eq!(db.drift_source, DriftSource::Pressure);
    assert!(db.drift_file.as_ref().unwrap().ends_with("t.9"));
    let bits = |d: &HydroDatabase| {
        (
            d.drift_omegas
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>(),
            d.drift_headings_rad
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>(),
            d.drift
                .iter()
                .flatten()
                .flat_map(|x| x.map(f64::to_bits))
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(bits(&db), bits(&full));
    // Both present (the .9 doubled): without the key the .8; the key picks either.
    let doubled: String = nine
        .lines()
        .map(|l| {
            let mut c: Vec<String> = l.split_whitespace().map(String::from).collect();
            let re: f64 = c[6].parse().unwrap();
            c[6] = format!("{:e}", 2.0 * re);
            c.join(" ") + "\n"
        })
        .collect();
    let stem = data_set(
        "both",
        &[
            base[0].clone(),
            base[1].clone(),
            base[2].clone(),
            ("8", tanker("8")),
            ("9", doubled),
        ],
    );
    let m = load(&stem, "").unwrap();
    assert_eq!(m.drift_source, DriftSource::Momentum);
    assert_eq!(bits(&m), bits(&full));
    let p = load(&stem, "drift_source = \"pressure\"").unwrap();
    assert_eq!(p.drift_source, DriftSource::Pressure);
    assert_eq!(p.drift[10][7][1], 2.0 * full.drift[10][7][1]);
    let e = refused(load(&stem, "drift_source = \"control-surface\""));
    assert!(
        e.file.ends_with("t.7") && e.reason.contains("drift_source"),
        "{e}"
    );
    // A .7 alone is found and read like the .8 it was written from.
    let stem = data_set(
        "dot7",
        &[
            base[0].clone(),
            base[1].clone(),
            base[2].clone(),
            ("7", tanker("8")),
        ],
    );
    let c = load(&stem, "").unwrap();
    assert_eq!(c.drift_source, DriftSource::ControlSurface);
    assert_eq!(bits(&c), bits(&full));
    // Body-axes rows are refused in a .8 (WAMIT writes them only in .9).
    let stem = data_set(
        "neg8",
        &[
            base[0].clone(),
            base[1].clone(),
            base[2].clone(),
            ("8", nine.clone()),
        ],
    );
    let e = refused(load(&stem, ""));
    assert!(
        e.reason.contains("mode index must be 1..=6, got -4") && e.line > 0,
        "{e}"
    );
    // A .9 with body-axes yaw only is refused rather than taken as yaw.
    let no6: String = nine
        .lines()
        .filter(|l| l.split_whitespace().nth(3) != Some("6"))
        .map(|l| format!("{l}\n"))
        .collect();
    let stem = data_set(
        "no6",
        &[
            base[0].clone(),
            base[1].clone(),
            base[2].clone(),
            ("9", no6),
        ],
    );
    let e = refused(load(&stem, ""));
    assert!(e.reason.contains("mode −6") && e.line > 0, "{e}");
}

#[test]
fn no_drift_file_is_an_error_naming_the_files_unless_the_plant_file_says_none() {
    let stem = data_set(
        "nodrift",
        &[
            ("1", tanker("1")),
            ("3", tanker("3")),
            ("hst", tanker("hst")),
        ],
    );
    let e = refused(load(&stem, ""));
    for ext in ["t.8", "t.7", "t.9"] {
        assert!(e.reason.contains(ext), "{e}");
    }
    assert!(e.reason.contains("drift_source = \"none\""), "{e}");
    let db = load(&stem, "drift_source = \"none\"").unwrap();
    assert_eq!(db.drift_source, DriftSource::None);
    assert!(db.warnings.iter().any(|w| w.contains("no wave drift")));
    for w in [0.3, 0.8, 2.0] {
        assert!(db.drift_at(w).iter().flatten().all(|d| *d == 0.0));
    }
    assert_eq!(db.drift_headings_rad.len(), db.headings_rad.len());
}

#[test]
fn a_hst_without_gravity_plus_the_key_gives_the_same_restoring() {
    let full = full();
    let v = vessel();
    // Take the vessel's −m g z_G (file frame, z up: z_G = −cog_m[2]) out of C44 and C55.
    let gravity = v.mass.mass_kg * 9.81 * v.mass.cog_m[2] / (1025.0 * 9.81);
    let hst: String = tanker("hst")
        .lines()
        .map(|l| {
            let c: Vec<&str> = l.split_whitespace().collect();
            let x: f64 = c[2].parse().unwrap();
            if (c[0] == "4" && c[1] == "4") || (c[0] == "5" && c[1] == "5") {
                format!("{} {} {:e}\n", c[0], c[1], x - gravity)
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let stem = data_set(
        "nograv",
        &[
            ("1", tanker("1")),
            ("3", tanker("3")),
            ("hst", hst),
            ("8", tanker("8")),
        ],
    );
    let db = load(&stem, "hst_includes_gravity = false").unwrap();
    assert!(db.coverage.gravity_added && !full.coverage.gravity_added);
    for k in [3, 4] {
        let (a, b) = (db.restoring[(k, k)], full.restoring[(k, k)]);
        assert!(
            (a - b).abs() <= 1e-9 * b.abs(),
            "C{0}{0}: {a} vs {b}",
            k + 1
        );
    }
    assert_eq!(db.restoring[(2, 2)], full.restoring[(2, 2)]);
    // Read as if it had gravity, the same file is 3.1e8 N·m/rad short in roll.
    let wrong = load(&stem, "").unwrap();
    let short = full.restoring[(3, 3)] - wrong.restoring[(3, 3)];
    assert!((short - v.mass.mass_kg * 9.81 * v.mass.cog_m[2]).abs() < 1e-6 * short);
}

#[test]
fn the_frequency_cut_off_drops_the_same_band_from_every_table() {
    let full = full();
    let stem = repo("data/hydro/shuttle_tanker/tanker");
    let db = load(&stem, "omega_max_rad_s = 1.5").unwrap();
    assert!(*db.omegas.last().unwrap() <= 1.5);
    assert!(*db.excitation_omegas.last().unwrap() <= 1.5);
    assert!(*db.drift_omegas.last().unwrap() <= 1.5);
    let dropped = full.omegas.iter().filter(|w| **w > 1.5).count();
    assert!(dropped > 5);
    assert_eq!(db.coverage.dropped, [dropped; 3]);
    assert_eq!(db.coverage.omega_max_rad_s, Some(1.5));
    assert_eq!(db.omegas.len() + dropped, full.omegas.len());
    // What is kept is kept as it was.
    assert_eq!(db.damping[3], full.damping[3]);
    assert_eq!(db.excitation[3], full.excitation[3]);
    // Above the cut-off there is no drift, as above the data's range.
    assert!(db.drift_at(2.0).iter().flatten().all(|d| *d == 0.0));
    assert!(full.drift_at(2.0).iter().flatten().any(|d| *d != 0.0));
    // A cut-off that leaves fewer than two frequencies is refused by name.
    let e = refused(load(&stem, "omega_max_rad_s = 0.06"));
    assert!(e.reason.contains("omega_max_rad_s"), "{e}");
}

/// Every value of the bundled tanker's database, in order, as f64 bits.
fn all_bits(db: &HydroDatabase) -> Vec<u64> {
    let mut v = Vec::new();
    v.extend(&db.omegas);
    for m in db
        .added_mass
        .iter()
        .chain(&db.damping)
        .chain(db.added_mass_zero.iter())
        .chain([&db.added_mass_infinite, &db.restoring])
    {
        v.extend(m.iter());
    }
    v.extend(&db.excitation_omegas);
    v.extend(&db.headings_rad);
    for x in db.excitation.iter().flatten().flatten() {
        v.extend([x.re, x.im]);
    }
    v.extend(&db.drift_omegas);
    v.extend(&db.drift_headings_rad);
    v.extend(db.drift.iter().flatten().flatten());
    v.extend([db.rho, db.g]);
    v.into_iter().map(f64::to_bits).collect()
}

#[test]
fn the_bundled_tankers_database_is_bit_for_bit_what_the_loader_gave_before_these_keys() {
    // FNV-1a over the values' bits, taken from the loader before one-sided sets, drift
    // sources, gravity and the cut-off existed: with default keys a full-circle `.8` set goes
    // through none of them (the plant's checksummed runs depend on it). If the data files are
    // regenerated on purpose, this constant changes with them.
    let bits = all_bits(&full());
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bits.iter().flat_map(|v| v.to_le_bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    assert_eq!(bits.len(), 21_908);
    assert_eq!(h, 0xb89c_5a9f_ac6f_eb74, "{h:#x}");
}

#[test]
fn drift_at_fewer_periods_is_refused_as_cut_short_unless_the_plant_file_says_so() {
    // The .8 without its last two periods in the order written: what a copy cut at a period
    // boundary leaves, and what a drift run at fewer periods gives.
    let text = tanker("8");
    let periods: Vec<&str> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .fold(Vec::new(), |mut v, p| {
            if v.last() != Some(&p) {
                v.push(p);
            }
            v
        });
    let kept = &periods[..periods.len() - 2];
    let fewer: String = text
        .lines()
        .filter(|l| kept.contains(&l.split_whitespace().next().unwrap()))
        .map(|l| format!("{l}\n"))
        .collect();
    let stem = data_set(
        "fewer",
        &[
            ("1", tanker("1")),
            ("3", tanker("3")),
            ("hst", tanker("hst")),
            ("8", fewer.clone()),
        ],
    );
    let e = refused(load(&stem, ""));
    assert!(
        e.file.ends_with("t.8")
            && e.line == fewer.lines().count()
            && e.reason.contains("cut short"),
        "{e}"
    );
    let db = load(&stem, "drift_at_fewer_periods = true").unwrap();
    assert_eq!(db.drift_omegas.len(), full().drift_omegas.len() - 2);
}
