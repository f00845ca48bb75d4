//! The bundled vessel and its estimator model, for the integration tests.

use std::path::{Path, PathBuf};

use controller::observer::ObserverModel;
use shared_types::config::VesselConfig;

fn config(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../config").join(file)
}

/// M_RB + A(0) of the bundled BEM database.
pub fn observer_model(v: &VesselConfig) -> ObserverModel {
    controller::process::observer_model(v, &config("plant/shuttle_tanker.toml")).unwrap()
}

#[allow(dead_code)]
pub fn vessel_config() -> VesselConfig {
    VesselConfig::load(&config("vessels/shuttle_tanker.toml")).unwrap()
}
