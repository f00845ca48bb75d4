//! The Holdfast contract.
//!
//! Everything that crosses a process boundary is defined here, once:
//! - [`messages`]: the fixed-size, `#[repr(C)]`, zero-copy messages;
//! - [`ipc`]: the service names bound to their payload types, and typed open functions;
//! - [`layout`]: the messages and services described for other languages, and the Python
//!   and C bindings generated from them;
//! - [`config`]: the vessel and process-set schemas, with validation naming file, key and reason;
//! - [`froude`]: model ↔ full-scale scaling, used by the gateway and anything emulating the basin;
//! - [`frames`]: angle wrapping and the NED/body transforms;
//! - [`rng`]: the seeded generator that makes a seed in a file mean the same sea state (and the
//!   same test inputs) on every machine;
//! - [`time`]: the monotonic host clock every message is stamped with.

pub mod config;
pub mod files;
pub mod frames;
pub mod froude;
pub mod ipc;
pub mod layout;
pub mod messages;
pub mod rng;
pub mod test_peers;
pub mod thrust;
pub mod time;

pub use messages::*;
