//! The 6-DOF vessel: Cummins' equation about the hydrodynamic reference point, in {b},
//!
//!   [M_RB + A(∞)] ν̇ + ∫₀^Tc K(τ) ν(t−τ) dτ + (D_visc + D_lf) ν + C η = τ,   η̇ = J(η) ν
//!
//! with K from B(ω) ([`vessel_model::hydro::irf`]), hydrostatic restoring C on heave, roll and
//! pitch, viscous roll damping (a fraction of critical at the roll natural frequency) and a
//! linear low-frequency damping in surge, sway and yaw. J turns horizontal body velocities into
//! {n} with the full heading; heave, roll and pitch are small (seakeeping linearisation).
//! Integration: classical RK4 with the memory force of past velocities frozen over the step
//! and the current velocity's share (½ΔtK(0)) treated as an instantaneous damping.

use nalgebra::{Matrix6, Vector6};
use serde::Deserialize;
use shared_types::config::VesselConfig;
use shared_types::frames::wrap_to_pi;
use vessel_model::hydro::irf::{Memory, RetardationKernel};
use vessel_model::{low_frequency_inertia, rigid_body_mass, HydroDatabase};

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingConfig {
    /// Viscous roll damping as a fraction of critical (0.05–0.10 is usual).
    pub roll_viscous_fraction: f64,
    /// Time constants of the linear low-frequency damping in surge, sway, yaw (s): D = M/T with
    /// M the low-frequency inertia (M_RB + A(0)).
    #[serde(deserialize_with = "shared_types::config::exact::array")]
    pub low_frequency_time_constants_s: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadiationConfig {
    /// Kernel cutoff Tc (s); 40–60 s recovers A(0) within a few %.
    pub cutoff_s: f64,
    /// Fraction of the window, at its end, over which a Hann taper brings K to zero.
    #[serde(default = "half")]
    pub taper_fraction: f64,
}

fn half() -> f64 {
    0.5
}

/// The natural frequency of DOF `k` alone from C_kk = ω²(M_kk + A_kk(ω)), by fixed-point
/// iteration on the data's A(ω).
pub fn natural_frequency(db: &HydroDatabase, mrb: &Matrix6<f64>, k: usize) -> f64 {
    let c = db.restoring[(k, k)];
    let mut w = (c / (mrb[(k, k)] + db.added_mass_infinite[(k, k)])).sqrt();
    for _ in 0..100 {
        w = (c / (mrb[(k, k)] + db.added_mass_at(w)[(k, k)])).sqrt();
    }
    w
}

#[derive(Clone)]
pub struct CumminsModel {
    mass: Matrix6<f64>,
    mass_inv: Matrix6<f64>,
    restoring: Matrix6<f64>,
    damping: Matrix6<f64>,
    memory: Memory,
    dt_s: f64,
    /// η = [x, y, z, φ, θ, ψ] ({n}, z down), ν = [u, v, w, p, q, r] ({b}).
    pub eta: [f64; 6],
    pub nu: [f64; 6],
}

fn kinematics(eta: &[f64; 6], nu: &Vector6<f64>) -> [f64; 6] {
    let (s, c) = eta[5].sin_cos();
    [
        c * nu[0] - s * nu[1],
        s * nu[0] + c * nu[1],
        nu[2],
        nu[3],
        nu[4],
        nu[5],
    ]
}

/// A vessel the Cummins model cannot move: it would not be a physical body.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("M_RB + A(∞) is not positive definite (smallest eigenvalue {0:.3e}): check the mass properties and the A(∞) rows (PER = 0) of the .1 file")]
    MassNotPositiveDefinite(f64),
    #[error("M_RB + A(∞) is singular: check the mass properties and the A(∞) rows of the .1 file")]
    MassSingular,
    #[error("heave stiffness C33 = {0:.3e} N/m must be > 0 (a floating hull has a waterplane): check the .hst file")]
    NoHeaveStiffness(f64),
}

impl CumminsModel {
    pub fn new(
        vessel: &VesselConfig,
        db: &HydroDatabase,
        radiation: &RadiationConfig,
        damping: &DampingConfig,
        dt_s: f64,
    ) -> Result<Self, ModelError> {
        let mrb = rigid_body_mass(vessel);
        let mass = mrb + db.added_mass_infinite;
        // A physical vessel: inertia positive definite, and it floats (heave stiffness > 0).
        let sym = (mass + mass.transpose()) * 0.5;
        if sym.cholesky().is_none() {
            return Err(ModelError::MassNotPositiveDefinite(
                sym.symmetric_eigenvalues().min(),
            ));
        }
        if db.restoring[(2, 2)].is_nan() || db.restoring[(2, 2)] <= 0.0 {
            return Err(ModelError::NoHeaveStiffness(db.restoring[(2, 2)]));
        }
        let kernel =
            RetardationKernel::from_damping(db, radiation.cutoff_s, radiation.taper_fraction, dt_s);
        let memory = Memory::new(kernel);
        // Restoring acts on heave, roll and pitch only.
        let mut restoring = db.restoring;
        for k in [0usize, 1, 5] {
            for j in 0..6 {
                restoring[(k, j)] = 0.0;
                restoring[(j, k)] = 0.0;
            }
        }
        let mut d = Matrix6::zeros();
        let w_roll = natural_frequency(db, &mrb, 3);
        let i44 = mrb[(3, 3)] + db.added_mass_at(w_roll)[(3, 3)];
        d[(3, 3)] = damping.roll_viscous_fraction * 2.0 * (db.restoring[(3, 3)] * i44).sqrt();
        let lf = low_frequency_inertia(vessel, db);
        for (slot, k) in [0usize, 1, 5].into_iter().enumerate() {
            d[(k, k)] = lf[slot] / damping.low_frequency_time_constants_s[slot];
        }
        let damping_total = d + memory.instantaneous_damping();
        let mass_inv = mass.try_inverse().ok_or(ModelError::MassSingular)?;
        Ok(Self {
            mass,
            mass_inv,
            restoring,
            damping: damping_total,
            memory,
            dt_s,
            eta: [0.0; 6],
            nu: [0.0; 6],
        })
    }

    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    pub fn mass(&self) -> &Matrix6<f64> {
        &self.mass
    }

    pub fn restoring(&self) -> &Matrix6<f64> {
        &self.restoring
    }

    /// Linear damping added to the potential damping (viscous roll, low-frequency), without the
    /// kernel's instantaneous share.
    pub fn added_damping(&self) -> Matrix6<f64> {
        self.damping - self.memory.instantaneous_damping()
    }

    pub fn kernel(&self) -> &RetardationKernel {
        self.memory.kernel()
    }

    fn acceleration(
        &self,
        eta: &[f64; 6],
        nu: &Vector6<f64>,
        force: &Vector6<f64>,
    ) -> Vector6<f64> {
        let e = Vector6::new(0.0, 0.0, eta[2], eta[3], eta[4], 0.0);
        self.mass_inv * (force - self.damping * nu - self.restoring * e)
    }

    /// Advances one step under the external force `tau` (body frame, 6 DOF), constant over it.
    pub fn step(&mut self, tau: [f64; 6]) {
        let h = self.dt_s;
        let mu = self.memory.past_force();
        let force = Vector6::from_column_slice(&tau) - Vector6::from_column_slice(&mu);
        let nu0 = Vector6::from_column_slice(&self.nu);
        let eta0 = self.eta;
        let add = |e: &[f64; 6], d: &[f64; 6], s: f64| {
            std::array::from_fn::<f64, 6, _>(|i| e[i] + s * d[i])
        };
        let k1e = kinematics(&eta0, &nu0);
        let k1v = self.acceleration(&eta0, &nu0, &force);
        let e2 = add(&eta0, &k1e, 0.5 * h);
        let v2 = nu0 + k1v * (0.5 * h);
        let k2e = kinematics(&e2, &v2);
        let k2v = self.acceleration(&e2, &v2, &force);
        let e3 = add(&eta0, &k2e, 0.5 * h);
        let v3 = nu0 + k2v * (0.5 * h);
        let k3e = kinematics(&e3, &v3);
        let k3v = self.acceleration(&e3, &v3, &force);
        let e4 = add(&eta0, &k3e, h);
        let v4 = nu0 + k3v * h;
        let k4e = kinematics(&e4, &v4);
        let k4v = self.acceleration(&e4, &v4, &force);
        let nu1 = nu0 + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        for i in 0..6 {
            self.eta[i] = eta0[i] + h / 6.0 * (k1e[i] + 2.0 * k2e[i] + 2.0 * k3e[i] + k4e[i]);
            self.nu[i] = nu1[i];
        }
        self.eta[5] = wrap_to_pi(self.eta[5]);
        self.memory.push(self.nu);
    }

    /// Mechanical energy ½νᵀ(M_RB + A∞)ν + ½η̃ᵀCη̃ (for passivity checks).
    pub fn energy(&self) -> f64 {
        let v = Vector6::from_column_slice(&self.nu);
        let e = Vector6::new(0.0, 0.0, self.eta[2], self.eta[3], self.eta[4], 0.0);
        0.5 * (v.transpose() * self.mass * v)[0] + 0.5 * (e.transpose() * self.restoring * e)[0]
    }
}
