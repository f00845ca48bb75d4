//! The recorder's errors: what was being done, to which file, and why.

use std::path::PathBuf;

use thiserror::Error;

#[derive(Debug, Error)]
pub enum RecordingError {
    /// The file system refused (a full disk, a missing folder, permissions).
    #[error("{action} {}: {cause}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        cause: std::io::Error,
    },
    /// The MCAP layer refused or found the file corrupt.
    #[error("{action} {}: {cause}", path.display())]
    Mcap {
        action: &'static str,
        path: PathBuf,
        cause: mcap::McapError,
    },
    /// The file is MCAP but not a Holdfast recording as this version reads it.
    #[error("reading {}: {what}", path.display())]
    Content { path: PathBuf, what: String },
}

impl RecordingError {
    pub(crate) fn io(action: &'static str, path: &std::path::Path, cause: std::io::Error) -> Self {
        Self::Io {
            action,
            path: path.to_path_buf(),
            cause,
        }
    }

    pub(crate) fn mcap(
        action: &'static str,
        path: &std::path::Path,
        cause: mcap::McapError,
    ) -> Self {
        // A write that failed below MCAP (ENOSPC) is an I/O error: say so plainly.
        match cause {
            mcap::McapError::Io(e) => Self::io(action, path, e),
            cause => Self::Mcap {
                action,
                path: path.to_path_buf(),
                cause,
            },
        }
    }
}
