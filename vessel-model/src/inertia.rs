//! The vessel's inertia from its mass properties and its BEM data: the rigid-body mass matrix
//! M_RB about the reference point, and the low-frequency inertia diag(M_RB + A(0)) of the
//! horizontal DOFs.

use nalgebra::Matrix6;
use shared_types::config::VesselConfig;

use crate::hydro::HydroDatabase;

/// Rigid-body mass matrix about the reference point for CoG `r_g` in {b} (Fossen).
pub fn rigid_body_mass(vessel: &VesselConfig) -> Matrix6<f64> {
    let m = vessel.mass.mass_kg;
    let [xg, yg, zg] = vessel.mass.cog_m;
    let [r44, r55, r66] = vessel.mass.radii_of_gyration_m;
    let s = nalgebra::Matrix3::new(0.0, -zg, yg, zg, 0.0, -xg, -yg, xg, 0.0);
    let ig = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(
        m * r44 * r44,
        m * r55 * r55,
        m * r66 * r66,
    ));
    let io = ig - s * s * m;
    let mut mrb = Matrix6::zeros();
    mrb.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(nalgebra::Matrix3::identity() * m));
    mrb.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s * m));
    mrb.fixed_view_mut::<3, 3>(3, 0).copy_from(&(s * m));
    mrb.fixed_view_mut::<3, 3>(3, 3).copy_from(&io);
    mrb
}

/// Low-frequency inertia of the horizontal DOFs: diag(M_RB + A(0)) for surge, sway and yaw
/// (kg, kg, kg·m²), A(0) from the database's ω = 0 entry (else its lowest frequency). This is
/// what a DP estimator or controller needs as "M" for slow motion.
pub fn low_frequency_inertia(vessel: &VesselConfig, db: &HydroDatabase) -> [f64; 3] {
    let mrb = rigid_body_mass(vessel);
    let a0 = db
        .added_mass_zero
        .unwrap_or_else(|| db.added_mass_at(db.omegas[0]));
    [0usize, 1, 5].map(|k| mrb[(k, k)] + a0[(k, k)])
}
