//! The `holdfast` launcher: starts and supervises process sets, and carries the operator
//! commands.

pub mod dry_run;
pub mod operator;
pub mod output_folder;
pub mod replay;
pub mod scenario_run;
pub mod station_keeping;
pub mod supervisor;
