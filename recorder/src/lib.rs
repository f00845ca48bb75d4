//! Holdfast recordings.
//!
//! Every recording is an MCAP file that Foxglove, Lichtblick and the Python `mcap` tooling open
//! and decode: one channel per topic, JSON messages with a JSON Schema each (`holdfast.<Type>`),
//! what a viewer draws derived from them ([`views`]: Foxglove's own `FrameTransform`,
//! `SceneUpdate` and `Log`, and the station-keeping error), a `holdfast` metadata record and the
//! run's files attached, zstd-compressed chunks. Live sets log wall-clock time; campaigns log vessel time
//! from a fixed origin so their files are the same bytes on every run.
//!
//! - [`Recorder`] writes, [`Recording`] reads back (the one decoder path of the report, the
//!   CSV export and any replay), [`export_csv`] writes one CSV per topic.
//! - [`LiveTopics`] drains every topic of a running set into a [`MessageSink`] (the recorder
//!   process, the live console).
//! - [`process`] is the recorder process of a set (`holdfast sim --record DIR`).

mod csv;
mod error;
mod json;
mod live;
pub mod process;
mod reader;
mod salvage;
pub mod views;
mod writer;

pub use csv::export_csv;
pub use error::{DecodeError, RecordingError};
pub use json::Recordable;
pub use live::{DrainError, LiveTopics, MessageSink};
pub use reader::{decode, Recording};
pub use salvage::{salvage, Salvaged};
pub use writer::{
    partial_path, set_meta, Recorder, RecordingMeta, TimeBase, VESSEL_TIME_ORIGIN_UNIX_NS,
};
