pub mod allocation;
pub mod dp;
pub mod observer;
pub mod params;
pub mod pid;
pub mod process;
pub mod reference;
pub mod stage;
