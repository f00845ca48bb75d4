//! Holdfast plant simulator: the 6-DOF vessel (Cummins' equation from BEM data), its thrusters
//! and its environment, as a library that the plant-sim process and in-process test campaigns
//! both use.

pub mod check;
pub mod config;
pub mod cummins;
pub mod environment;
pub mod lowfreq;
pub mod mean_loads;
pub mod plant;
pub mod process;
pub mod thrusters;
