//! The environment's mean loads on the hull at rest — mean wind (no gusts), current, and the
//! spectral mean wave drift — by the same models the plant steps with. Used for quasi-static
//! analyses (DP capability Level 2) and the plant check's load table.

use shared_types::config::VesselConfig;
use shared_types::frames::ned_to_body_planar;
use vessel_model::{low_frequency_inertia, HydroDatabase, WindModel};

use crate::config::PlantConfig;
use crate::environment::current::CurrentModel;
use crate::environment::waves::WaveField;
use crate::environment::EnvironmentConfig;

/// Mean loads [X (N), Y (N), N (N·m)] in {b}, per source.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MeanLoads {
    pub wind: [f64; 3],
    pub current: [f64; 3],
    pub wave_drift: [f64; 3],
}

impl MeanLoads {
    pub fn total(&self) -> [f64; 3] {
        [0, 1, 2].map(|k| self.wind[k] + self.current[k] + self.wave_drift[k])
    }
}

/// The plant's load models, without its dynamics.
pub struct MeanLoadModel<'a> {
    db: &'a HydroDatabase,
    wind: WindModel,
    current: CurrentModel,
    lf_damping: [f64; 2],
}

/// The plant file's current model completed by the database (its Munk added mass).
pub(crate) fn current_model(config: &PlantConfig, db: &HydroDatabase) -> CurrentModel {
    let a0 = db
        .added_mass_zero
        .unwrap_or_else(|| db.added_mass_at(db.omegas[0]));
    CurrentModel {
        munk_added_mass_kg: a0[(1, 1)] - a0[(0, 0)],
        ..config.current.clone()
    }
}

/// The Cummins model's linear LF damping in surge and sway (N·s/m). It acts on the velocity
/// through the water, so a current gives its share back as a force.
pub(crate) fn lf_damping(
    vessel: &VesselConfig,
    config: &PlantConfig,
    db: &HydroDatabase,
) -> [f64; 2] {
    let lf = low_frequency_inertia(vessel, db);
    let t = &config.damping.low_frequency_time_constants_s;
    [lf[0] / t[0], lf[1] / t[1]]
}

/// The current load on a hull moving at ν = (u, v, r) with the current (cu, cv) in {b}:
/// drag on the relative velocity, and the linear damping's current share.
pub(crate) fn current_load(
    model: &CurrentModel,
    lf_damping: [f64; 2],
    rho: f64,
    nu: [f64; 3],
    current_body: (f64, f64),
) -> [f64; 3] {
    let (cu, cv) = current_body;
    let f = model.load(rho, nu[0] - cu, nu[1] - cv, nu[2]);
    [f[0] + lf_damping[0] * cu, f[1] + lf_damping[1] * cv, f[2]]
}

impl<'a> MeanLoadModel<'a> {
    pub fn new(vessel: &VesselConfig, config: &PlantConfig, db: &'a HydroDatabase) -> Self {
        Self {
            db,
            wind: config.wind.clone(),
            current: current_model(config, db),
            lf_damping: lf_damping(vessel, config, db),
        }
    }

    /// Mean loads of `env` on the hull at rest with heading `psi_rad` (waves: the spectral
    /// mean drift 2∫S(ω)D(ω)dω over the plant's band; wind: the mean speed; faults ignored).
    pub fn loads(&self, env: &EnvironmentConfig, psi_rad: f64) -> MeanLoads {
        let mut out = MeanLoads::default();
        if let Some(w) = &env.wind {
            let d = w.direction_deg.to_radians();
            let (wu, wv) =
                ned_to_body_planar(psi_rad, w.speed_m_s * d.cos(), w.speed_m_s * d.sin());
            let f = self.wind.load(-wu, -wv);
            out.wind = [f[0], f[1], f[3]];
        }
        if let Some(c) = &env.current {
            let d = c.direction_deg.to_radians();
            let body = ned_to_body_planar(psi_rad, c.speed_m_s * d.cos(), c.speed_m_s * d.sin());
            out.current = current_load(&self.current, self.lf_damping, self.db.rho, [0.0; 3], body);
        }
        if let Some(w) = env.waves.as_ref().filter(|w| w.hs_m > 0.0 && w.drift) {
            out.wave_drift = WaveField::new(w, self.db).spectral_mean_drift(self.db, psi_rad);
        }
        out
    }
}
