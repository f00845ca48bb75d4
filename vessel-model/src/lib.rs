//! The vessel's particulars that both the DP controller and the plant simulator need, in one
//! place so that neither depends on the other:
//! - [`hydro`]: the hull's frequency-domain BEM database (added mass, damping, excitation, mean
//!   drift, restoring) and its WAMIT reader, with the radiation retardation kernel computed
//!   from it;
//! - [`rigid_body_mass`] and [`low_frequency_inertia`]: M_RB from the vessel's mass properties
//!   and diag(M_RB + A(0)), the "M" of slow motion;
//! - [`WindModel`]: the Blendermann wind coefficients of hull and superstructure;
//! - [`VesselModel`]: what a controller needs of all this, read from the plant file's
//!   `[hydrodynamics]` and `[wind]` tables alone.
//!
//! There is no simulation here: no time stepping, no environment, no thrusters (those are
//! plant-sim's). The one stateful piece, the buffer of past velocities that convolves with the
//! retardation kernel ([`hydro::irf::Memory`]), stays beside the kernel; the plant steps it.

pub mod hydro;
mod inertia;
mod model;
mod wind;

pub use hydro::{DataFrame, HydroDatabase, HydroFileError, HydroSource};
pub use inertia::{low_frequency_inertia, rigid_body_mass};
pub use model::{check_within, VesselModel, VesselModelError};
pub use wind::{WindModel, AIR_DENSITY_KG_M3};
