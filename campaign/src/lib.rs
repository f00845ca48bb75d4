//! Holdfast test campaigns: scenario files, in-process runs faster than real time with the very
//! same controller and plant library code as the processes, MCAP recordings, metrics, plots and
//! reports computed from the recordings.

pub mod campaign;
pub mod compare;
pub mod metrics;
pub mod plan;

pub mod runner;
pub mod scenario;
mod settings;
pub mod shard;
pub mod svg;
pub mod twin;

pub use settings::RunSettings;
