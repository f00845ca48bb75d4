//! The onboard PLC: the register map, thrust ↔ rpm scaling, and the link that writes the
//! command block and reads the feedback block every cycle.

pub mod follow;
pub mod link;
pub mod map;
pub mod modbus;
