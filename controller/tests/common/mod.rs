//! The bundled vessel and its estimator model, for the integration tests.

use std::path::{Path, PathBuf};

use controller::observer::ObserverModel;
use shared_types::config::VesselConfig;

fn config(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../config")
        .join(file)
}

/// M_RB + A(0) of the bundled BEM database.
pub fn observer_model(v: &VesselConfig) -> ObserverModel {
    controller::process::observer_model(v, &config("plant/shuttle_tanker.toml")).unwrap()
}

#[allow(dead_code)]
pub fn vessel_config() -> VesselConfig {
    VesselConfig::load(&config("vessels/shuttle_tanker.toml")).unwrap()
}

/// A bundled parameter file (`config/controller/<file>`) on top of the defaults, with the
/// bundled vessel's ranges.
#[allow(dead_code)]
pub fn bundled_params(file: &str) -> controller::params::ControllerParams {
    let v = vessel_config();
    let g = controller::allocation::ThrusterGeometry::from_vessel(&v).unwrap();
    let mut p = controller::params::ControllerParams::defaults(&g);
    controller::params::ParamTable::new(&g, observer_model(&v).inertia)
        .load_file(&mut p, &config("controller").join(file))
        .unwrap();
    p
}
