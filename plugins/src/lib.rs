//! The stages this Holdfast build can select: the built-in ones, then every plug-in registered
//! below. The `holdfast` binary installs this registry before anything else, so a plug-in
//! registered here is selectable by name in the sim and basin sets, campaigns, capability,
//! windows, comparisons and replay alike (`docs/stages.md`).
//!
//! To add your own stage: put your crate in `plugins/Cargo.toml` and add one line below.

use controller::stage::{Registry, RegistryError};

/// The built-in stages and the registered plug-ins.
pub fn registry() -> Result<Registry, RegistryError> {
    let mut r = Registry::builtin();
    r.add_motion_controller::<example_stages::Backstepping>()?;
    r.add_allocator::<example_stages::BiasedPseudoInverse>()?;
    r.add_reference_filter::<example_stages::ConstantSpeed>()?;
    Ok(r)
}
