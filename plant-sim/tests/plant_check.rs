//! The bundled database and plant against independent physical numbers, through the same
//! checks `holdfast plant check` prints: hydrostatics beside ρ g A_wp and ρ g ∇ GM_T; decay
//! periods beside 2π√((M+A)/C); long-wave RAO limits (heave → 1, roll and pitch → wave slope);
//! regular-wave response within 2 % of the RAO (more where the RAO is steep); A(0) from the
//! kernel; B(ω) ≥ 0 (to round-off); the
//! full-reflection drift limit within 15 %; the mean beam wave force in Env.1 on the moving hull
//! within 5 % of 2∫S·D dω (no spurious first-order mean); the Munk moment at 45°.

use std::path::{Path, PathBuf};

use plant_sim::check::{passivity, run_files, PlantCheck, PASSIVITY_ROUND_OFF};
use plant_sim::plant::PlantFiles;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn check() -> PlantCheck {
    run_files(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        Some(&repo("config/environments/env1_45deg.toml")),
    )
    .unwrap()
}

#[test]
fn every_check_passes_on_the_bundled_vessel() {
    let c = check();
    println!("{}", c.table());
    assert!(c.skipped.is_empty(), "{:?}", c.skipped);
    let failed: Vec<_> = c.rows.iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "{failed:#?}");
    // The rows the issue names are all there, each with its own tolerance.
    let find = |needle: &str| {
        c.rows
            .iter()
            .find(|r| r.item.contains(needle))
            .unwrap_or_else(|| panic!("no check `{needle}`"))
    };
    for (needle, tol) in [
        ("C33", 0.02),
        ("heave, free decay", 0.02),
        ("roll, free decay", 0.02),
        ("heave RAO at 0.15", 0.05),
        ("roll RAO at 0.15", 0.10),
        ("pitch RAO at 0.15", 0.10),
        ("beam drift coefficient", 0.15),
        ("mean beam wave force", 0.05),
        ("yaw moment, 0.5 m/s towards 45°", 0.01),
        ("A(0) yaw", 0.05),
    ] {
        assert_eq!(find(needle).tolerance, tol, "{needle}");
    }
    assert!(find("smallest diagonal B").model >= 0.0);
    // Every RAO row allows 2 % plus the slope term, and on the tanker's flat-ish heave RAO at
    // 0.7 rad/s (slope −2.0, heave decay 1.2 % off) that stays under 5 %.
    for r in c.rows.iter().filter(|r| r.group == "RAO 135°") {
        assert!(r.tolerance >= 0.02, "{r:?}");
    }
    let heave = find("heave at 0.7 rad/s");
    assert!(heave.tolerance < 0.05, "{heave:?}");
    // The Munk moment at 45° turns the bow away from the flow (the current sets towards NE,
    // the hull at heading 0 is pushed to turn to port) and is of MN·m size.
    let munk = find("yaw moment, 0.5 m/s towards 45°").model;
    assert!(munk < -1e6 && munk > -5e6, "{munk}");
    // 24 directions of loads, beam current ≈ 113 kN (Hoerner: ½ρ C_D T L U² at 0.5 m/s) plus
    // the linear LF damping's current share, (M + A22(0)) / 1000 s × 0.5 m/s ≈ 19 kN (the plant
    // file's comment); beam drift ≈ 100 kN.
    assert_eq!(c.loads.len(), 24);
    let beam = &c.loads[6];
    assert_eq!(beam.direction_deg, 90.0);
    assert!(
        (beam.current_kn[1] - (113.0 + 19.0)).abs() < 3.0,
        "{beam:?}"
    );
    assert!((80.0..140.0).contains(&beam.wave_drift_kn[1]), "{beam:?}");
}

#[test]
fn a_wrong_vessel_file_is_caught() {
    // The same data with KG 2 m higher: GM_T falls from 2.5 to 0.5 m, the vessel file no
    // longer matches the restoring in the database, and the roll checks say so.
    let dir = std::env::temp_dir().join(format!("hf_pc_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo("config/vessels/shuttle_tanker.toml"))
        .unwrap()
        .replace("cog_m = [0.0, 0.0, 1.4915]", "cog_m = [0.0, 0.0, -0.5085]");
    let vessel = dir.join("vessel.toml");
    std::fs::write(&vessel, text).unwrap();
    let c = run_files(&vessel, &repo("config/plant/shuttle_tanker.toml"), None).unwrap();
    let roll = c.rows.iter().find(|r| r.item.starts_with("C44")).unwrap();
    assert!(!roll.pass, "{roll:?}");
    assert!(c.failures() >= 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The passivity row allows the BEM solver's round-off (a diagonal damping a few 1e-9 of the
/// mode's peak below zero, as the bundled PSV's yaw at 0.05–0.15 rad/s) but not a damping that
/// feeds energy in: one yaw entry made −1 % of the yaw peak fails it.
#[test]
fn a_negative_damping_fails_the_passivity_row() {
    let mut f = PlantFiles::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        None,
    )
    .unwrap();
    let [diag, _] = passivity(&f.db);
    assert!(diag.pass, "{diag:?}");
    let peak =
        f.db.damping
            .iter()
            .map(|b| b[(5, 5)].abs())
            .fold(0.0, f64::max);
    let i = f.db.omegas.len() / 2;
    f.db.damping[i][(5, 5)] = -3.5e-9 * peak;
    let [diag, _] = passivity(&f.db);
    assert!(diag.pass, "round-off must pass: {diag:?}");
    f.db.damping[i][(5, 5)] = -0.01 * peak;
    let [diag, _] = passivity(&f.db);
    assert!(!diag.pass, "{diag:?}");
    assert!(diag.model < -100.0 * PASSIVITY_ROUND_OFF);
    assert!(diag.item.contains("yaw"), "{}", diag.item);
}
