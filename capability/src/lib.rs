//! DP capability after DNV-ST-0111 — Level 1 (prescriptive static balance), Level 2 (the same
//! balance with the project's own load models) and Level 3 (time domain: the full plant and
//! the real controller through the campaign engine) — for the intact vessel and each
//! redundancy group lost, and the consequence analysis of single failures. The static balance
//! is the controller's own allocator (no second allocator).

mod balance;
mod beaufort;
mod error;
mod level1_loads;
mod numbers;
mod quasi_static;
mod thrust;

pub use beaufort::{SeaState, HIGHEST_NUMBER};
pub use error::CapabilityError;
pub use level1_loads::{prescriptive_loads, DnvLoads, Level1Hull};
pub use numbers::{capability_number, combined_wcsf, within_bow_sector, Notation};
pub use quasi_static::{
    collinear_environment, directions, run as run_quasi_static, Case, CaseResult,
    DirectionResult, Level, LoadModel, QuasiStaticInputs, QuasiStaticResult, LOAD_FACTOR,
};
pub use thrust::{nominal_thrust_n, normal_cdf, ventilation_factor, BETA_MISC};
