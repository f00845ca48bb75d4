//! Example stage plug-ins, the pattern for your own (`docs/stages.md`):
//!
//! - [`ConstantSpeed`]: a reference filter that travels to the setpoint at constant speed;
//! - [`Backstepping`]: a backstepping motion controller (Fossen, *Handbook of Marine Craft
//!   Hydrodynamics and Motion Control*, 2011, ch. 13 — the "vectorial backstepping" design);
//! - [`BiasedPseudoInverse`]: a weighted pseudo-inverse allocator on the thrusters' extended
//!   (x, y) thrust with a null-space bias that keeps the azimuth thrusters working against each
//!   other, so they need not swing through zero thrust when the demand changes sign.
//!
//! Each is registered in one line in `plugins/src/lib.rs`. They use only the controller's public
//! stage contract (`controller::stage`).

mod backstepping;
mod biased_pseudo_inverse;
mod constant_speed;

pub use backstepping::Backstepping;
pub use biased_pseudo_inverse::BiasedPseudoInverse;
pub use constant_speed::ConstantSpeed;
