//! Plant check on third-party-style data sets built from the bundled tanker in temporary
//! folders, and its coupled natural periods against an eigen-analysis written here.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::{Complex, Matrix6};
use plant_sim::check::{mooring, rao, run_files, PlantCheck};
use plant_sim::cummins::CumminsModel;
use plant_sim::plant::PlantFiles;
use vessel_model::rigid_body_mass;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

const VESSEL: &str = "config/vessels/shuttle_tanker.toml";
const PLANT: &str = "config/plant/shuttle_tanker.toml";

fn tanker(ext: &str) -> String {
    std::fs::read_to_string(repo(&format!("data/hydro/shuttle_tanker/tanker.{ext}"))).unwrap()
}

/// A folder with the data files `t.<ext>` (and the tanker's metadata.toml, for the
/// hydrostatic rows) and a plant file naming them, the bundled one with `extra` keys in
/// `[hydrodynamics]`; returns the plant file.
fn plant_with(name: &str, files: &[(&str, String)], extra: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hf_byo_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (ext, text) in files {
        std::fs::write(dir.join(format!("t.{ext}")), text).unwrap();
    }
    std::fs::copy(
        repo("data/hydro/shuttle_tanker/metadata.toml"),
        dir.join("metadata.toml"),
    )
    .unwrap();
    let text = std::fs::read_to_string(repo(PLANT)).unwrap();
    let old = "wamit = \"../../data/hydro/shuttle_tanker/tanker\"";
    assert!(text.contains(old));
    let text = text.replace(
        old,
        &format!("wamit = {:?}\n{extra}", dir.join("t").display().to_string()),
    );
    let f = dir.join("plant.toml");
    std::fs::write(&f, text).unwrap();
    f
}

fn check(plant: &Path) -> PlantCheck {
    run_files(&repo(VESSEL), plant, None).unwrap()
}

fn all_pass(c: &PlantCheck) {
    let failed: Vec<_> = c.rows.iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "{}\n{failed:#?}", c.table());
}

/// Rows of a `.3` / `.8` text whose heading (column 2) is at most 180°.
fn one_side(text: &str) -> String {
    text.lines()
        .filter(|l| l.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() <= 180.0 + 1e-6)
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The roots ω of det(C − ω²(M_RB + A(ω))) for ω in [lo, hi], by a scan for sign changes and
/// bisection, each with the share of the kinetic energy its null vector has per DOF. C is the
/// plant's restoring: the data's heave, roll and pitch rows and columns (the Cummins model has
/// no restoring in surge, sway and yaw), so the three free DOFs' rows are divided by −ω².
fn coupled_roots(files: &PlantFiles, lo: f64, hi: f64) -> Vec<(f64, [f64; 6])> {
    let mrb = rigid_body_mass(&files.vessel);
    let db = &files.db;
    let mut c = Matrix6::zeros();
    for i in 2..5 {
        for j in 2..5 {
            c[(i, j)] = db.restoring[(i, j)];
        }
    }
    let system = |w: f64| {
        let m = mrb + db.added_mass_at(w);
        Matrix6::from_fn(|i, j| {
            if (2..5).contains(&i) {
                c[(i, j)] - w * w * m[(i, j)]
            } else {
                m[(i, j)]
            }
        })
    };
    let f = |w: f64| system(w).determinant();
    let mut roots = Vec::new();
    let n = 4000;
    for s in 0..n {
        let (mut a, mut b) = (
            lo + (hi - lo) * s as f64 / n as f64,
            lo + (hi - lo) * (s + 1) as f64 / n as f64,
        );
        if f(a).signum() == f(b).signum() {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if f(mid).signum() == f(a).signum() {
                a = mid;
            } else {
                b = mid;
            }
        }
        let w = 0.5 * (a + b);
        let svd = system(w).svd(true, true);
        let v_t = svd.v_t.unwrap();
        let k = svd.singular_values.imin();
        let m = mrb + db.added_mass_at(w);
        let x: Vec<f64> = (0..6).map(|i| v_t[(k, i)]).collect();
        let total: f64 = (0..6).map(|i| x[i] * x[i] * m[(i, i)]).sum();
        roots.push((w, std::array::from_fn(|i| x[i] * x[i] * m[(i, i)] / total)));
    }
    roots
}

#[test]
fn coupled_periods_match_an_independent_eigen_analysis() {
    let files = PlantFiles::load(&repo(VESSEL), &repo(PLANT), None).unwrap();
    let c = check(&repo(PLANT));
    all_pass(&c);
    // Periods 3..40 s.
    let roots = coupled_roots(&files, 2.0 * PI / 40.0, 2.0 * PI / 3.0);
    assert_eq!(roots.len(), 3, "{roots:?}");
    for (k, what) in [(2, "heave"), (3, "roll"), (4, "pitch")] {
        let (w, share) = roots
            .iter()
            .max_by(|a, b| a.1[k].total_cmp(&b.1[k]))
            .unwrap();
        let row = c
            .rows
            .iter()
            .find(|r| r.item.starts_with(&format!("{what} period, coupled")))
            .unwrap();
        let want = 2.0 * PI / w;
        println!(
            "{what}: plant check {:.4} s, independent {want:.4} s ({:.0} % {what}); single DOF {:.4} s",
            row.model,
            100.0 * share[k],
            row.reference
        );
        assert!(
            (row.model - want).abs() <= 0.01 * want,
            "{what}: {row:?} vs {want}"
        );
        // The decay row's reference is the same coupled period.
        let decay = c
            .rows
            .iter()
            .find(|r| r.item.starts_with(&format!("{what}, free decay")))
            .unwrap();
        assert!((decay.reference - want).abs() <= 0.01 * want, "{decay:?}");
    }
    // Roll couples with sway on this hull: the coupled period is not the single-DOF one.
    let roll = c
        .rows
        .iter()
        .find(|r| r.item.starts_with("roll period, coupled"))
        .unwrap();
    assert!(roll.model < 0.99 * roll.reference, "{roll:?}");
}

#[test]
fn a_mirrored_half_circle_set_passes_plant_check_with_the_full_sets_raos() {
    let plant = plant_with(
        "half",
        &[
            ("1", tanker("1")),
            ("3", one_side(&tanker("3"))),
            ("hst", tanker("hst")),
            ("8", one_side(&tanker("8"))),
        ],
        "symmetry = \"port-starboard\"",
    );
    let c = check(&plant);
    all_pass(&c);
    assert!(
        c.notes
            .iter()
            .any(|n| n.starts_with("excitation: 24 headings") && n.contains("mirrored")),
        "{:?}",
        c.notes
    );
    assert!(c
        .notes
        .iter()
        .any(|n| n.contains("symmetric by construction")));
    // RAOs of the other side (waves towards starboard, body β in (0°, 180°)) against the full
    // set's: magnitude within 1 % of the mode's largest at that ω, and the same sign.
    let full = PlantFiles::load(&repo(VESSEL), &repo(PLANT), None).unwrap();
    let half = PlantFiles::load(&repo(VESSEL), &plant, None).unwrap();
    let model = |f: &PlantFiles| {
        CumminsModel::new(
            &f.vessel,
            &f.db,
            &f.config.radiation,
            &f.config.damping,
            0.05,
        )
        .unwrap()
    };
    let (mf, mh) = (model(&full), model(&half));
    let springs = mooring(&full.vessel, &full.db);
    let mut worst: f64 = 0.0;
    for w in [0.3, 0.5, 0.7, 0.9, 1.2, 1.6] {
        let raos = |f: &PlantFiles, m: &CumminsModel| -> Vec<[Complex<f64>; 6]> {
            (1..12)
                .map(|s| {
                    rao(
                        &f.vessel,
                        &f.db,
                        m,
                        w,
                        (s as f64 * 15.0).to_radians(),
                        springs,
                    )
                    .unwrap()
                })
                .collect()
        };
        let (rf, rh) = (raos(&full, &mf), raos(&half, &mh));
        for k in 0..6 {
            let peak = rf.iter().map(|r| r[k].norm()).fold(0.0, f64::max);
            for (a, b) in rf.iter().zip(&rh) {
                let d = (a[k].norm() - b[k].norm()).abs() / peak;
                worst = worst.max(d);
                assert!(d <= 0.01, "ω {w} DOF {k}: {} vs {}", b[k], a[k]);
                if a[k].norm() >= 0.05 * peak {
                    assert!((b[k] * a[k].conj()).re > 0.0, "ω {w} DOF {k}: sign");
                }
            }
        }
    }
    println!("mirrored vs full RAOs: worst magnitude difference {worst:.2e} of the peak");
}

/// The `.8` rows in a WAMIT `.9`'s layout: the same rows plus heave/roll/pitch and the
/// body-axes moments −4..−6 that a `.9` carries.
fn as_dot9(dot8: &str) -> String {
    let mut out = String::new();
    for l in dot8.lines() {
        let c: Vec<&str> = l.split_whitespace().collect();
        out += &format!("{l}\n");
        if c[3] == "6" {
            for i in ["3", "4", "5", "-4", "-5", "-6"] {
                out += &format!("{} {} {} {i} 3.5 0.0 3.5 0.0\n", c[0], c[1], c[2]);
            }
        }
    }
    out
}

#[test]
fn plant_check_says_which_drift_source_gravity_and_cut_off_it_used() {
    let files = [
        ("1", tanker("1")),
        ("3", tanker("3")),
        ("hst", tanker("hst")),
        ("8", tanker("8")),
        ("9", as_dot9(&tanker("8"))),
    ];
    // Both drift files; the key picks the pressure one, cut above 2 rad/s.
    let plant = plant_with(
        "dot9",
        &files,
        "drift_source = \"pressure\"\nomega_max_rad_s = 2.0",
    );
    let c = check(&plant);
    all_pass(&c);
    assert!(
        c.notes
            .iter()
            .any(|n| n.starts_with("drift: pressure (") && n.contains("t.9")),
        "{:?}",
        c.notes
    );
    let cut = c
        .notes
        .iter()
        .find(|n| n.starts_with("frequencies:"))
        .unwrap();
    assert!(
        cut.contains("omega_max_rad_s = 2 rad/s: dropped 10 radiation, 10 excitation, 10 drift"),
        "{cut}"
    );
    let beam = c
        .rows
        .iter()
        .find(|r| r.item.starts_with("beam drift coefficient"))
        .unwrap();
    assert!(beam.item.contains("at 1.85 rad/s") && beam.item.contains("data to 2.00"));
    // Without the key the momentum .8 is used.
    let plant = plant_with("dot8", &files, "");
    let c = run_files(&repo(VESSEL), &plant, None).unwrap();
    assert!(c.notes.iter().any(|n| n.starts_with("drift: momentum (")));
}

#[test]
fn a_hst_without_gravity_checks_out_with_the_key_and_fails_without() {
    let v = shared_types::config::VesselConfig::load(&repo(VESSEL)).unwrap();
    let gravity = v.mass.mass_kg * v.mass.cog_m[2] / 1025.0;
    let hst: String = tanker("hst")
        .lines()
        .map(|l| {
            let c: Vec<&str> = l.split_whitespace().collect();
            let x: f64 = c[2].parse().unwrap();
            if c[0] == c[1] && (c[0] == "4" || c[0] == "5") {
                format!("{} {} {:e}\n", c[0], c[1], x - gravity)
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let files = [
        ("1", tanker("1")),
        ("3", tanker("3")),
        ("hst", hst),
        ("8", tanker("8")),
    ];
    let c = check(&plant_with(
        "nograv",
        &files,
        "hst_includes_gravity = false",
    ));
    all_pass(&c);
    assert!(c.notes.iter().any(|n| n.contains("gravity terms added")));
    let gm = |c: &PlantCheck| {
        c.rows
            .iter()
            .find(|r| r.item.starts_with("GM_T implied by the data"))
            .unwrap()
            .clone()
    };
    assert!((gm(&c).model - 2.4956).abs() < 1e-3, "{:?}", gm(&c));
    // Read as if gravity were in it, the data's GM_T is 1.49 m short and the row fails.
    let c = check(&plant_with("nograv_nokey", &files, ""));
    assert!(!gm(&c).pass && (gm(&c).model - (2.4956 - 1.4915)).abs() < 1e-3);
}
