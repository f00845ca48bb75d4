//! One CSV per topic for pandas and MATLAB users: named columns with units in brackets
//! (`eta[0] [m]`), one row per message, read through the same decoder as the report.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::RecordingError;
use crate::json::Recordable;
use crate::reader::Recording;

fn write_topic<T: Recordable>(dir: &Path, rows: &[T]) -> Result<Option<PathBuf>, RecordingError> {
    if rows.is_empty() {
        return Ok(None);
    }
    let path = dir.join(format!("{}.csv", T::TOPIC));
    // Whole or not at all: a full disk leaves no truncated CSV under its name.
    let mut out = shared_types::files::AtomicFile::create(&path)
        .map_err(|e| RecordingError::io("creating", &path, e))?;
    let header: Vec<String> = T::csv_columns().iter().map(|c| quote(c)).collect();
    let mut cells = Vec::new();
    (|| -> std::io::Result<()> {
        writeln!(out, "{}", header.join(","))?;
        for m in rows {
            cells.clear();
            m.csv_cells(&mut cells);
            writeln!(out, "{}", cells.join(","))?;
        }
        out.commit()
    })()
    .map_err(|e| RecordingError::io("writing", &path, e))?;
    Ok(Some(path))
}

/// A cell quoted when it holds a comma or a quote.
fn quote(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes `<topic>.csv` into `dir` for every topic of the recording `mcap` that has messages.
/// Returns the files written.
pub fn export_csv(mcap: &Path, dir: &Path) -> Result<Vec<PathBuf>, RecordingError> {
    let r = Recording::read(mcap)?;
    std::fs::create_dir_all(dir).map_err(|e| RecordingError::io("creating", dir, e))?;
    let written = [
        write_topic(dir, &r.states)?,
        write_topic(dir, &r.commands)?,
        write_topic(dir, &r.feedback)?,
        write_topic(dir, &r.setpoints)?,
        write_topic(dir, &r.telemetry)?,
        write_topic(dir, &r.estimates)?,
        write_topic(dir, &r.environment)?,
        write_topic(dir, &r.loop_health)?,
        write_topic(dir, &r.cycle_inputs)?,
        write_topic(dir, &r.parameter_changes)?,
    ];
    Ok(written.into_iter().flatten().collect())
}
