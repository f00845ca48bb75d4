//! The bundled default parameter file against the bundled vessel, computed independently of
//! the controller's code: the relative damping of each DOF's PD loop on the low-frequency
//! inertia M_RB + A(0) of the BEM database is ≈ 0.7, and the estimator is on; the paper's file
//! keeps the paper's loop.

mod common;

use controller::observer::EstimatorKind;
use controller::params::ControllerParams;

fn load(file: &str) -> ControllerParams {
    common::bundled_params(file)
}

#[test]
fn the_default_file_damps_every_dof_at_zeta_0_7() {
    let v = common::vessel_config();
    let m = common::observer_model(&v).inertia;
    let p = load("shuttle_tanker.toml");
    assert_eq!(p.estimator, EstimatorKind::Passive);
    assert_eq!(p.control.bias_feedforward, 1.0);
    for k in 0..3 {
        let g = &p.pid[k];
        let zeta = g.kd / (2.0 * (g.kp * m[k]).sqrt());
        assert!((zeta - 0.7).abs() < 0.03, "DOF {k}: ζ = {zeta:.3}");
    }
    let paper = load("paper_pid.toml");
    assert_eq!(paper.estimator, EstimatorKind::None);
    let yaw = paper.pid[2].kd / (2.0 * (paper.pid[2].kp * m[2]).sqrt());
    assert!(
        yaw < 0.05,
        "the paper's yaw loop is almost undamped on this hull: ζ = {yaw:.3}"
    );
}

/// The bundled default file is the complete declaration of the default loop: it names every
/// parameter of the table exactly once (a parameter added to the table without a reviewed
/// default in the file fails here) — except the per-thruster limits, whose defaults are the
/// vessel file's — and `param save` of what it loads gives the same values.
#[test]
fn the_default_file_names_every_parameter_of_the_table_once() {
    let v = common::vessel_config();
    let g = controller::allocation::ThrusterGeometry::from_vessel(&v).unwrap();
    let table = controller::params::ParamTable::new(&g, common::observer_model(&v).inertia);
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../config/controller/shuttle_tanker.toml");
    let doc: toml::Table = std::fs::read_to_string(&file).unwrap().parse().unwrap();
    let mut in_file: Vec<String> = Vec::new();
    for (group, entries) in &doc {
        for key in entries.as_table().expect("grouped keys").keys() {
            in_file.push(format!("{group}.{key}"));
        }
    }
    in_file.sort();
    let mut in_table: Vec<String> = table
        .specs()
        .iter()
        .map(|s| s.name.clone())
        .filter(|n| !n.starts_with("thruster."))
        .collect();
    in_table.sort();
    let missing: Vec<_> = in_table.iter().filter(|n| !in_file.contains(n)).collect();
    let unknown: Vec<_> = in_file.iter().filter(|n| !in_table.contains(n)).collect();
    assert!(
        missing.is_empty() && unknown.is_empty(),
        "not in the bundled file: {missing:?}; not parameters: {unknown:?}"
    );
    // What it loads, saved and loaded again, is the same parameter set.
    let p = load("shuttle_tanker.toml");
    let dir = std::env::temp_dir().join(format!("hf_params_rt_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("saved.toml");
    std::fs::write(&saved, table.file_text(&p)).unwrap();
    let mut q = controller::params::ControllerParams::defaults(&g);
    table.load_file(&mut q, &saved).unwrap();
    assert_eq!(table.file_text(&q), table.file_text(&p));
    let _ = std::fs::remove_dir_all(&dir);
}
