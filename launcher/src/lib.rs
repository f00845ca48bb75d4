//! The `holdfast` launcher: starts and supervises process sets; the operator commands are the
//! `operator` crate's, the live console the `console` crate's.

pub mod dry_run;
pub mod output_folder;
pub mod replay;
pub mod scenario_run;
pub mod station_keeping;
pub mod supervisor;
