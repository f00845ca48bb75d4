//! Configuration schemas (serde + TOML) with validation that names the file, the key and the
//! reason. Units are SI unless a key's suffix says otherwise (`_deg`, `_deg_per_s`
//! are converted to radians at load).

mod dnv;
pub mod exact;
mod process_set;
mod vessel;

pub use dnv::{DnvThruster, HullParticulars, Pitch, PropellerType, RedundancyGroup, TunnelInlet};
pub use process_set::*;
pub use vessel::*;

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use thiserror::Error;

/// A configuration problem: which file, which key (dotted path, `thruster[2].max_thrust_n`),
/// and why.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{}: {}{reason}", file.display(), if key.is_empty() { String::new() } else { format!("{key}: ") })]
pub struct ConfigError {
    pub file: PathBuf,
    pub key: String,
    pub reason: String,
}

impl ConfigError {
    pub fn new(file: &Path, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            key: key.into(),
            reason: reason.into(),
        }
    }
}

/// Reads and parses a TOML file into `T`, reporting the key path of any type or missing-key
/// error and the line of any syntax error.
pub fn load_toml<T: DeserializeOwned>(file: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| ConfigError::new(file, "", format!("cannot read: {e}")))?;
    parse_toml(file, &text)
}

/// Parses TOML `text` as if read from `file` (see [`load_toml`]).
pub fn parse_toml<T: DeserializeOwned>(file: &Path, text: &str) -> Result<T, ConfigError> {
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        let message = e.message().to_string();
        ConfigError::new(
            file,
            "",
            match line {
                Some(l) => format!("{message} (line {l})"),
                None => message,
            },
        )
    })?;
    serde_path_to_error::deserialize(de).map_err(|err| {
        let path = err.path().to_string();
        let inner = err.inner();
        let message = inner.message().to_string();
        let line = inner.span().map(|s| line_of(text, s.start));
        // serde names a missing key in its message, one level below the path it reports.
        let key = match message
            .strip_prefix("missing field `")
            .and_then(|m| m.split('`').next())
        {
            Some(field) if path == "." || path.is_empty() => field.to_string(),
            Some(field) => format!("{path}.{field}"),
            None if path == "." => String::new(),
            None => path,
        };
        let reason = match line {
            Some(l) => format!("{message} (line {l})"),
            None => message,
        };
        ConfigError::new(file, key, reason)
    })
}

fn line_of(text: &str, byte: usize) -> usize {
    text[..byte.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// Collects checks on a parsed file; each failure names its key.
pub(crate) struct Checker<'a> {
    pub file: &'a Path,
}

impl Checker<'_> {
    pub fn err(&self, key: impl Into<String>, reason: impl Into<String>) -> ConfigError {
        ConfigError::new(self.file, key, reason)
    }

    pub fn positive(&self, key: impl Into<String>, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.err(key, format!("must be a finite number > 0, got {v}")))
        }
    }

    pub fn non_negative(&self, key: impl Into<String>, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.err(key, format!("must be a finite number ≥ 0, got {v}")))
        }
    }

    pub fn finite(&self, key: impl Into<String>, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.err(key, format!("must be finite, got {v}")))
        }
    }

    pub fn in_range(
        &self,
        key: impl Into<String>,
        v: f64,
        lo: f64,
        hi: f64,
    ) -> Result<(), ConfigError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(self.err(key, format!("must be within [{lo}, {hi}], got {v}")))
        }
    }
}
