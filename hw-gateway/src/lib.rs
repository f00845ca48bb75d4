//! Holdfast hardware gateway: the basin side of the platform. Qualisys motion capture in,
//! thruster PLC out (Modbus/TCP), Froude scaling both ways, and emulators of both peers.

pub mod config;
pub mod emulator;
pub mod net;
pub mod plc;
pub mod pose;
pub mod process;
pub mod qtm;
