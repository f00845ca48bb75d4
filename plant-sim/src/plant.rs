//! The plant as a library: construct from configuration, give it thrust commands, step it, read
//! its state. The plant-sim process and in-process test campaigns use this same type.

use std::path::Path;

use shared_types::config::VesselConfig;
use shared_types::frames::ned_to_body_planar;
use shared_types::{
    validity, EnvironmentTruth, StateSource, ThrustCommand, ThrusterFeedback, VesselState,
};
use vessel_model::{HydroDatabase, HydroFileError, WindModel};

use crate::config::PlantConfig;
use crate::cummins::CumminsModel;
use crate::environment::current::CurrentModel;
use crate::environment::gust::Gust;
use crate::environment::waves::WaveField;
use crate::environment::{
    CurrentConditions, EnvironmentConfig, FaultKind, GustKind, WindConditions,
};
use crate::thrusters::{Fault, ThrusterBank};

/// Time constant (s) of the low-pass that gives the position at which the first-order wave
/// phase is taken. At the instantaneous position, the product of the first-order force and the
/// vessel's own first-order motion has a non-zero mean — a second-order force the far-field
/// drift already contains (≈ 45 kN spurious beam force in Env.1). 30 s passes slow motion and
/// leaves 4 % of the motion at 0.8 rad/s.
pub const WAVE_PHASE_POSITION_FILTER_S: f64 = 30.0;

/// What a plant is made from, loaded from its files: vessel, plant file and its BEM data, and
/// the environment (calm water without one).
pub struct PlantFiles {
    pub vessel: VesselConfig,
    pub config: PlantConfig,
    pub db: HydroDatabase,
    pub environment: EnvironmentConfig,
}

impl PlantFiles {
    pub fn load(
        vessel: &Path,
        plant: &Path,
        environment: Option<&Path>,
    ) -> Result<Self, PlantError> {
        let vessel = VesselConfig::load(vessel)?;
        let config = PlantConfig::load(plant)?;
        let db = HydroDatabase::load(&config.hydrodynamics, config.base(), &vessel.mass)?;
        let environment = match environment {
            Some(f) => EnvironmentConfig::load(f)?,
            None => EnvironmentConfig::default(),
        };
        Ok(Self {
            vessel,
            config,
            db,
            environment,
        })
    }
}

pub struct Plant {
    model: CumminsModel,
    /// Low-frequency (N, E) position for the wave phase.
    lf_position: [f64; 2],
    thrusters: ThrusterBank,
    waves: Option<WaveField>,
    wind_model: WindModel,
    wind: Option<WindConditions>,
    gust: Option<Gust>,
    /// Scheduled faults not yet struck, latest first (popped as time passes).
    pending_faults: Vec<(f64, usize, Fault)>,
    current_model: CurrentModel,
    current: Option<CurrentConditions>,
    /// The Cummins model's linear LF damping in surge and sway (N·s/m): it acts on the
    /// velocity through the water, so the current's share is given back as a force.
    lf_damping: [f64; 2],
    rho: f64,
    vessel_time_s: f64,
    loads: EnvironmentTruth,
    non_finite_steps: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error(transparent)]
    Config(#[from] shared_types::config::ConfigError),
    #[error(transparent)]
    Data(#[from] HydroFileError),
    #[error("plant step {0} s must be within (0, 1] s")]
    Step(f64),
    #[error("vessel model: {0}")]
    Model(#[from] crate::cummins::ModelError),
    #[error("thruster_fault[{0}]: thruster {1} does not exist (the vessel has {2})")]
    NoSuchThruster(usize, usize, usize),
}

impl Plant {
    pub fn new(
        vessel: &VesselConfig,
        config: &PlantConfig,
        db: &HydroDatabase,
        env: &EnvironmentConfig,
        dt_s: f64,
    ) -> Result<Self, PlantError> {
        if !(dt_s > 0.0 && dt_s <= 1.0) {
            return Err(PlantError::Step(dt_s));
        }
        let model = CumminsModel::new(vessel, db, &config.radiation, &config.damping, dt_s)?;
        Self::with_model(vessel, config, db, env, model)
    }

    /// [`Self::new`] with its Cummins model made before (at rest, the step it was made with):
    /// the radiation kernel is the costly part of a plant's set-up, and many runs of one vessel
    /// share it (`model` must be `CumminsModel::new` of the same vessel, plant file and data).
    pub fn with_model(
        vessel: &VesselConfig,
        config: &PlantConfig,
        db: &HydroDatabase,
        env: &EnvironmentConfig,
        model: CumminsModel,
    ) -> Result<Self, PlantError> {
        let mut loads = EnvironmentTruth::default();
        if let Some(w) = &env.waves {
            (loads.wave_hs_m, loads.wave_tp_s, loads.wave_direction_rad) =
                (w.hs_m, w.tp_s, w.direction_deg.to_radians());
        }
        if let Some(w) = &env.wind {
            (loads.wind_speed_m_s, loads.wind_direction_rad) =
                (w.speed_m_s, w.direction_deg.to_radians());
        }
        if let Some(c) = &env.current {
            (loads.current_speed_m_s, loads.current_direction_rad) =
                (c.speed_m_s, c.direction_deg.to_radians());
        }
        let mut pending_faults = Vec::new();
        for (i, f) in env.thruster_faults.iter().enumerate() {
            if f.thruster > vessel.thrusters.len() {
                return Err(PlantError::NoSuchThruster(
                    i,
                    f.thruster,
                    vessel.thrusters.len(),
                ));
            }
            let fault = match f.kind {
                FaultKind::Lost => Fault::Lost,
                FaultKind::Stuck => Fault::Stuck,
                FaultKind::Degraded => Fault::Degraded(f.fraction.unwrap_or(1.0)),
            };
            pending_faults.push((f.at_s, f.thruster - 1, fault));
        }
        pending_faults.sort_by(|a, b| b.0.total_cmp(&a.0));
        Ok(Self {
            gust: env
                .wind
                .as_ref()
                .filter(|w| w.gust == Some(GustKind::Npd))
                .map(|w| Gust::npd(w.speed_m_s, w.gust_seed, 400)),
            pending_faults,
            model,
            lf_position: [0.0; 2],
            thrusters: ThrusterBank::new(vessel),
            waves: env
                .waves
                .as_ref()
                .filter(|w| w.hs_m > 0.0)
                .map(|w| WaveField::new(w, db)),
            wind_model: config.wind.clone(),
            wind: env.wind.clone(),
            current_model: crate::mean_loads::current_model(config, db),
            lf_damping: crate::mean_loads::lf_damping(vessel, config, db),
            current: env.current.clone(),
            rho: db.rho,
            vessel_time_s: 0.0,
            loads,
            non_finite_steps: 0,
        })
    }

    /// Loads everything from files: vessel, plant file (and its data), optional environment.
    pub fn from_files(
        vessel: &Path,
        plant: &Path,
        environment: Option<&Path>,
        dt_s: f64,
    ) -> Result<Self, PlantError> {
        let f = PlantFiles::load(vessel, plant, environment)?;
        Self::new(&f.vessel, &f.config, &f.db, &f.environment, dt_s)
    }

    pub fn dt_s(&self) -> f64 {
        self.model.dt_s()
    }

    /// Takes a thrust command; a malformed or non-finite one is rejected (and counted), and the
    /// previous command stays in force.
    pub fn command(&mut self, cmd: &ThrustCommand) -> bool {
        self.thrusters.command(cmd)
    }

    /// Advances one step of vessel time.
    pub fn step(&mut self) {
        self.step_with([0.0; 6]);
    }

    /// Advances one step with an extra body force `external` (N, N·m) on top of the thrust and
    /// the environment: a test rig's mooring or a towline.
    pub fn step_with(&mut self, external: [f64; 6]) {
        let dt = self.model.dt_s();
        let (eta, nu) = (self.model.eta, self.model.nu);
        let psi = eta[5];
        let mut tau = [0.0; 6];
        let (mut first, mut drift, mut wind) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        if let Some(w) = &self.waves {
            // Wave loads at mid-step: second-order in time for the forcing; phase at the
            // low-frequency position.
            let a = (dt / WAVE_PHASE_POSITION_FILTER_S).min(1.0);
            for k in 0..2 {
                self.lf_position[k] += a * (eta[k] - self.lf_position[k]);
            }
            let [x, y] = self.lf_position;
            let l = w.loads(self.vessel_time_s + 0.5 * dt, x, y, psi);
            first = l.first_order;
            drift = [l.drift[0], l.drift[1], 0.0, 0.0, 0.0, l.drift[2]];
        }
        while let Some(&(at, i, fault)) = self.pending_faults.last() {
            if at > self.vessel_time_s {
                break;
            }
            self.thrusters.fail(i, fault);
            self.pending_faults.pop();
        }
        if let Some(wc) = &self.wind {
            let speed = wc.speed_m_s
                + self
                    .gust
                    .as_ref()
                    .map(|g| g.speed(self.vessel_time_s + 0.5 * dt))
                    .unwrap_or(0.0);
            let (wu, wv) = ned_to_body_planar(
                psi,
                speed * wc.direction_deg.to_radians().cos(),
                speed * wc.direction_deg.to_radians().sin(),
            );
            let f = self.wind_model.load(nu[0] - wu, nu[1] - wv);
            wind = [f[0], f[1], 0.0, f[2], 0.0, f[3]];
        }
        let (cu, cv) = match &self.current {
            Some(c) => ned_to_body_planar(
                psi,
                c.speed_m_s * c.direction_deg.to_radians().cos(),
                c.speed_m_s * c.direction_deg.to_radians().sin(),
            ),
            None => (0.0, 0.0),
        };
        // The hull's drag through the water acts with or without a current.
        let f = crate::mean_loads::current_load(
            &self.current_model,
            self.lf_damping,
            self.rho,
            [nu[0], nu[1], nu[5]],
            (cu, cv),
        );
        let current = [f[0], f[1], 0.0, 0.0, 0.0, f[2]];
        self.thrusters.step(dt);
        let thrust = self.thrusters.force();
        let thrust6 = [thrust[0], thrust[1], 0.0, 0.0, 0.0, thrust[2]];
        for i in 0..6 {
            tau[i] = thrust6[i] + first[i] + drift[i] + wind[i] + current[i] + external[i];
        }
        if !tau.iter().all(|v| v.is_finite()) {
            // Cannot happen with validated inputs; never let it reach the state.
            self.non_finite_steps += 1;
            tau = thrust6;
        }
        let before = (self.model.eta, self.model.nu);
        self.model.step(tau);
        if !self
            .model
            .eta
            .iter()
            .chain(&self.model.nu)
            .all(|v| v.is_finite())
        {
            self.non_finite_steps += 1;
            (self.model.eta, self.model.nu) = before;
        }
        self.vessel_time_s += dt;
        self.loads.tau_wave_first_order = first;
        self.loads.tau_wave_drift = drift;
        self.loads.tau_wind = wind;
        self.loads.tau_current = current;
    }

    pub fn vessel_time_s(&self) -> f64 {
        self.vessel_time_s
    }

    /// The state, stamped with vessel time (the publisher stamps sequence and host time).
    pub fn state(&self) -> VesselState {
        let mut s = VesselState {
            eta: self.model.eta,
            nu: self.model.nu,
            validity: validity::ALL,
            source: StateSource::Simulator as u32,
            ..Default::default()
        };
        s.header.vessel_time_s = self.vessel_time_s;
        s
    }

    /// Puts the vessel at `eta` at rest (scenario start).
    pub fn place(&mut self, eta: [f64; 6]) {
        self.lf_position = [eta[0], eta[1]];
        self.model.eta = eta;
        self.model.nu = [0.0; 6];
    }

    pub fn truth(&self) -> EnvironmentTruth {
        let mut t = self.loads;
        t.header.vessel_time_s = self.vessel_time_s;
        t
    }

    pub fn feedback(&self) -> ThrusterFeedback {
        self.thrusters.feedback(self.vessel_time_s)
    }

    pub fn rejected_commands(&self) -> u64 {
        self.thrusters.rejected_commands()
    }

    pub fn non_finite_steps(&self) -> u64 {
        self.non_finite_steps
    }

    pub fn thruster_count(&self) -> usize {
        self.thrusters.count()
    }

    pub fn model(&self) -> &CumminsModel {
        &self.model
    }

    pub fn current_model(&self) -> &CurrentModel {
        &self.current_model
    }

    pub fn wind_model(&self) -> &WindModel {
        &self.wind_model
    }
}
