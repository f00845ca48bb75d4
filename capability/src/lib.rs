//! DP capability after DNV-ST-0111 — Level 1 (prescriptive static balance), Level 2 (the same
//! balance with the project's own load models) and Level 3 (time domain: the full plant and
//! the real controller through the campaign engine) — for the intact vessel and each
//! redundancy group lost, and the consequence analysis of single failures. The static balance
//! is the controller's own allocator (no second allocator).

mod balance;
mod beaufort;
pub mod cli;
mod driver;
mod error;
mod level1_loads;
mod numbers;
mod quasi_static;
mod report;
mod thrust;
mod time_domain;
mod window;

pub use beaufort::{SeaState, HIGHEST_NUMBER};
pub use driver::{run_quasi_static_report, QuasiStaticRun};
pub use error::CapabilityError;
pub use level1_loads::{prescriptive_loads, DnvLoads, Level1Hull};
pub use numbers::{capability_number, combined_wcsf, within_bow_sector, Notation};
pub use quasi_static::{
    collinear_environment, consequences, directions, run as run_quasi_static, Case, CaseResult,
    Consequence, ConsequenceReport, DirectionResult, Level, LoadModel, QuasiStaticInputs,
    QuasiStaticResult, LOAD_FACTOR,
};
pub use report::{write_level3, write_quasi_static, RunInfo};
pub use thrust::{nominal_thrust_n, normal_cdf, ventilation_factor, BETA_MISC};
pub use time_domain::{
    judge, level3_results, recording_path, run_level3, scenario as level3_scenario, Criterion,
    Keep, Level3Plan, LowPass, RunVerdict, TrackResult, HEADING_LIMIT_DEG, PLAN_FILE,
    POSITION_LIMIT_M,
};
pub use window::{
    load_forecast, run_window, windows, Confirm, ForecastStep, HeadingChoice, StepResult, Window,
    WindowOptions, WindowReport,
};
