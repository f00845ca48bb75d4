//! The second bundled vessel, the platform supply vessel (config/vessels/supply_vessel.toml,
//! config/plant/supply_vessel.toml, data/hydro/supply_vessel): the reader against the
//! generator's own values (check_values.json, written by scripts/hydro/generate_hydro_db.py
//! --vessel psv), the vessel file against the generator's metadata, and `holdfast plant check`.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use plant_sim::check::run_files;
use plant_sim::plant::PlantFiles;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn files() -> PlantFiles {
    PlantFiles::load(
        &repo("config/vessels/supply_vessel.toml"),
        &repo("config/plant/supply_vessel.toml"),
        Some(&repo("config/environments/env1_45deg.toml")),
    )
    .unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

#[test]
fn the_reader_matches_the_psv_generators_own_values() {
    let f = files();
    let db = &f.db;
    let text = std::fs::read_to_string(repo("data/hydro/supply_vessel/check_values.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let g = |k: &str| v[k].as_f64().unwrap();
    let w = g("omega");
    let i = db
        .omegas
        .iter()
        .position(|x| (x - w).abs() < 1e-6)
        .expect("checked frequency in the data");
    // Capytaine's frame x forward, y port, z up against {b} (y and z flipped): as the tanker's
    // reader test (plant-sim/tests/physics.rs).
    assert!(close(db.added_mass[i][(2, 2)], g("A33"), 1e-5));
    assert!(close(db.damping[i][(1, 1)], g("B22"), 1e-5));
    assert!(close(db.added_mass[i][(0, 4)], -g("A15"), 1e-5));
    assert!(close(db.added_mass_infinite[(1, 1)], g("A_inf_22"), 1e-5));
    assert!(close(
        db.added_mass_zero.unwrap()[(1, 1)],
        g("A_zero_22"),
        1e-5
    ));
    for (k, key) in [(2, "C33"), (3, "C44"), (4, "C55")] {
        assert!(close(db.restoring[(k, k)], g(key), 1e-5), "{key}");
    }
    let h = db
        .headings_rad
        .iter()
        .position(|b| (b + PI / 2.0).abs() < 1e-9)
        .unwrap();
    let e = db
        .excitation_omegas
        .iter()
        .position(|x| (x - w).abs() < 1e-6)
        .unwrap();
    let x2 = v["X2_re_im_capytaine"].as_array().unwrap();
    let got2 = db.excitation[e][h][1];
    assert!(
        close(got2.re, -x2[0].as_f64().unwrap(), 1e-5)
            && close(got2.im, x2[1].as_f64().unwrap(), 1e-5),
        "{got2}"
    );
    let dh = db
        .drift_headings_rad
        .iter()
        .position(|b| (b + PI / 2.0).abs() < 1e-9)
        .unwrap();
    let d = db
        .drift_omegas
        .iter()
        .position(|x| (x - w).abs() < 1e-6)
        .unwrap();
    assert!(close(db.drift[d][dh][1], -g("drift_sway_beta90"), 1e-5));
    // The vessel file's mass is the mesh's displacement.
    assert!(close(f.vessel.mass.mass_kg, g("mass_kg"), 0.001));
}

/// The vessel file's KG, radii and [hull] particulars are the generator's (metadata.toml), so
/// the file and the data describe one hull; and the data cover all 360° (24 headings), as the
/// tanker's.
#[test]
fn the_vessel_file_is_the_hull_of_its_data() {
    let f = files();
    let meta: toml::Table = std::fs::read_to_string(repo("data/hydro/supply_vessel/metadata.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let num = |t: &toml::Table, k: &str| {
        t[k].as_float()
            .or_else(|| t[k].as_integer().map(|i| i as f64))
            .unwrap()
    };
    let d = &f.vessel.main_dimensions;
    let kg = d.draught_m - f.vessel.mass.cog_m[2];
    assert!(
        (kg - num(&meta, "kg_above_keel_m")).abs() < 0.001,
        "KG {kg}"
    );
    let gm = num(&meta, "kb_m") + num(&meta, "bm_t_m") - kg;
    assert!((1.5..=2.5).contains(&gm), "GM_T {gm} m");
    let radii = meta["radii_of_gyration_m"].as_array().unwrap();
    for (k, r) in radii.iter().enumerate() {
        let r = r.as_float().unwrap();
        assert!(
            (f.vessel.mass.radii_of_gyration_m[k] - r).abs() < 0.01,
            "radius {k}"
        );
    }
    let level1 = meta["level1"].as_table().unwrap();
    let hull = f.vessel.hull.as_ref().expect("[hull]");
    for (got, key) in [
        (hull.submerged_length_m, "submerged_length_m"),
        (
            hull.lateral_underwater_area_m2,
            "lateral_underwater_area_m2",
        ),
        (
            hull.lateral_underwater_centroid_x_m,
            "lateral_underwater_centroid_x_m",
        ),
        (hull.aft_waterplane_area_m2, "aft_waterplane_area_m2"),
        (hull.bow_angle_deg, "bow_angle_deg"),
    ] {
        // The file gives them to 0.1 m² / 0.01 m / 0.01°.
        assert!((got - num(level1, key)).abs() < 0.05, "{key}: {got}");
    }
    assert_eq!(f.db.headings_rad.len(), 24);
    assert_eq!(f.db.drift_headings_rad.len(), 24);
    assert_eq!(f.vessel.thrusters.len(), 5);
}

/// Every row passes and none is skipped. What it took on a hull this small, in
/// plant-sim/src/check.rs: the regular-wave runs take the wave at the mean position and heading (at the instantaneous ones the moored PSV turned by −1.5° at
/// 1 rad/s: a second-order mean load the RAO does not contain); the RAO rows allow, beyond
/// 2 %, the RAO's local slope times the mode's free-decay period difference (1 rad/s sits
/// between this hull's coupled heave and pitch resonances, 0.945 and 1.053 rad/s: heave there
/// is +3.7 %, slope 8.4, heave decay 1.3 % off); and B_kk(ω) ≥ 0 is to round-off, 1e-6 of the
/// mode's largest (the data's yaw damping at 0.05–0.15 rad/s is −5 N·m·s, 3.5e-9 of its peak).
#[test]
fn the_supply_vessel_passes_plant_check() {
    let c = run_files(
        &repo("config/vessels/supply_vessel.toml"),
        &repo("config/plant/supply_vessel.toml"),
        Some(&repo("config/environments/env1_45deg.toml")),
    )
    .unwrap();
    println!("{}", c.table());
    assert!(c.skipped.is_empty(), "{:?}", c.skipped);
    let failed: Vec<_> = c.rows.iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "{failed:#?}");
}
