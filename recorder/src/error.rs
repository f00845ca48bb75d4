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

/// What is wrong with one recorded message's JSON, and where in it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DecodeError {
    #[error("not JSON: {0}")]
    NotJson(String),
    #[error("expected {expected}, found {found}")]
    Type { expected: String, found: String },
    #[error("expected {want} elements, found {got}")]
    Length { want: usize, got: usize },
    #[error("no field `{0}`")]
    MissingField(&'static str),
    #[error("channel `{topic}` has schema `{found}`, `{expected}` expected")]
    Schema {
        topic: &'static str,
        found: String,
        expected: &'static str,
    },
    #[error("unknown topic `{topic}` (schema `{schema}`)")]
    UnknownTopic { topic: String, schema: String },
    /// `inner`, at `at` (a schema, or `schema.field`).
    #[error("{at}: {inner}")]
    At { at: String, inner: Box<DecodeError> },
}

impl DecodeError {
    pub(crate) fn wrong_type(expected: impl Into<String>, found: &serde_json::Value) -> Self {
        Self::Type {
            expected: expected.into(),
            found: found.to_string(),
        }
    }

    pub(crate) fn at(self, at: impl Into<String>) -> Self {
        Self::At {
            at: at.into(),
            inner: Box::new(self),
        }
    }
}
