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
