//! What can go wrong in a capability analysis, naming the input at fault.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum CapabilityError {
    #[error(
        "{file}: the vessel has no [hull] table; DNV-ST-0111 Level 1 needs submerged_length_m, submerged_length_centre_x_m, lateral_underwater_area_m2, lateral_underwater_centroid_x_m, aft_waterplane_area_m2 and bow_angle_deg"
    )]
    NoHull { file: PathBuf },
    #[error(
        "{file}: thruster `{thruster}` has no [thruster.dnv] table; capability analysis needs propeller, pitch, diameter_m, brake_power_kw and shaft_submergence_m"
    )]
    NoThrusterData { file: PathBuf, thruster: String },
    #[error("allocator: {0}")]
    Allocator(#[from] controller::allocation::AllocationSetupError),
    #[error("{0}")]
    Input(String),
}
