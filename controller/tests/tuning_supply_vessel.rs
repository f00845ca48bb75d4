//! The supply vessel's parameter file (config/controller/supply_vessel.toml) against its
//! vessel, computed independently of the controller's code: the relative damping of each DOF's
//! PD loop on the low-frequency inertia M_RB + A(0) of its BEM database is ≈ 0.7, as the
//! tanker's (controller/tests/tuning.rs), and the file loads with the vessel's 5 thrusters.

use std::path::{Path, PathBuf};

use controller::allocation::ThrusterGeometry;
use controller::observer::EstimatorKind;
use controller::params::{ControllerParams, ParamTable};
use shared_types::config::VesselConfig;

fn config(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../config")
        .join(rel)
}

#[test]
fn the_supply_vessel_file_damps_every_dof_at_zeta_0_7() {
    let v = VesselConfig::load(&config("vessels/supply_vessel.toml")).unwrap();
    let m = controller::process::observer_model(&v, &config("plant/supply_vessel.toml"))
        .unwrap()
        .inertia;
    let g = ThrusterGeometry::from_vessel(&v).unwrap();
    assert_eq!(g.len(), 5);
    let mut p = ControllerParams::defaults(&g);
    ParamTable::new(&g, m)
        .load_file(&mut p, &config("controller/supply_vessel.toml"))
        .unwrap();
    assert_eq!(p.estimator, EstimatorKind::Passive);
    for k in 0..3 {
        let gains = &p.pid[k];
        let zeta = gains.kd / (2.0 * (gains.kp * m[k]).sqrt());
        assert!((zeta - 0.7).abs() < 0.03, "DOF {k}: ζ = {zeta:.3}");
        // Below the wave band (Env.1's peak 0.785 rad/s) by a factor of 5 at least.
        let omega_n = (gains.kp / m[k]).sqrt();
        assert!(omega_n < 0.785 / 5.0, "DOF {k}: ω_n = {omega_n:.3} rad/s");
    }
}
