//! State estimation between the measured pose and the motion controller.
//!
//! The measured pose of a vessel in waves is low-frequency (LF) motion — what DP must control —
//! plus first-order wave-frequency (WF) motion, which thrusters cannot and should not follow
//! (docs/estimation.md: WF motion fed to the PID drives the thrusters flat out at
//! wave frequency). Each estimator here separates the two with the same model:
//!
//!   wave:      ξ̇₁ = ξ₂,  ξ̇₂ = −ω₀² ξ₁ − 2λω₀ ξ₂          (per DOF, {n})
//!   LF:        η̇ = R(ψ) ν,  M ν̇ = −D ν + Rᵀ(ψ) b + τ       (ν in {b})
//!   bias:      ḃ = −b / T_b                                 ({n}, slowly varying loads)
//!   measured:  y = η + ξ₂
//!
//! - [`PassiveObserver`]: the nonlinear passive observer of Fossen & Strand (1999), with notch
//!   gains from (ω₀, λ, ζₙ, ω_c) — no covariance to tune, globally exponentially stable;
//! - [`KalmanObserver`]: a linear time-varying Kalman filter on the same 15 states, linearised
//!   about the measured heading (R(ψ_measured)), tuned by noise intensities;
//! - [`EstimatorKind::None`]: the measurement itself (the behaviour before this stage).
//!
//! M and D come from an [`ObserverModel`] built from the vessel and its BEM data (M_RB + A(0)),
//! never typed in. The force input τ is the commanded thrust through the thrusters' lag (or the
//! thrusters' reported thrust when there is feedback). With no measurement, every estimator
//! predicts on its model ("dead reckoning"); the DP pipeline decides for how long it trusts that.
//!
//! All state is fixed-size: an update allocates nothing.

mod kalman;
mod passive;

pub use kalman::KalmanObserver;
pub use passive::PassiveObserver;

use shared_types::frames::{angle_difference, body_to_ned_planar, wrap_to_pi};

/// Which estimator feeds the motion controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum EstimatorKind {
    /// The measurement is used as it is; no wave filtering, no dead reckoning.
    None = 0,
    Passive = 1,
    Kalman = 2,
}

impl EstimatorKind {
    pub const ALL: [EstimatorKind; 3] = [Self::None, Self::Passive, Self::Kalman];

    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Passive => "passive",
            Self::Kalman => "kalman",
        }
    }

    pub fn from_raw(raw: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|k| *k as u32 == raw)
    }
}

/// The low-frequency model the estimators use (surge, sway, yaw; {b}; SI), and the vessel
/// scales that make their dimensionless gains dimensional.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverModel {
    /// Diagonal of M = M_RB + A(0): kg, kg, kg·m².
    pub inertia: [f64; 3],
    pub mass_kg: f64,
    /// Length between perpendiculars (m).
    pub length_m: f64,
}

/// An observer model with a non-finite or non-positive entry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("observer model: low-frequency inertia {inertia:?}, mass {mass_kg} kg and length {length_m} m must be finite and positive")]
pub struct ObserverModelError {
    pub inertia: [f64; 3],
    pub mass_kg: f64,
    pub length_m: f64,
}

impl ObserverModel {
    /// Every entry must be finite and positive.
    pub fn new(inertia: [f64; 3], mass_kg: f64, length_m: f64) -> Result<Self, ObserverModelError> {
        if inertia
            .iter()
            .chain([&mass_kg, &length_m])
            .all(|m| m.is_finite() && *m > 0.0)
        {
            Ok(Self {
                inertia,
                mass_kg,
                length_m,
            })
        } else {
            Err(ObserverModelError {
                inertia,
                mass_kg,
                length_m,
            })
        }
    }

    /// The model of `vessel` with M = M_RB + A(0) from its BEM database.
    pub fn from_database(
        vessel: &shared_types::config::VesselConfig,
        db: &vessel_model::HydroDatabase,
    ) -> Result<Self, ObserverModelError> {
        Self::new(
            vessel_model::low_frequency_inertia(vessel, db),
            vessel.mass.mass_kg,
            vessel.main_dimensions.lpp_m,
        )
    }

    /// The model of `vessel` with M = M_RB + A(0) as its [`vessel_model::VesselModel`] holds it.
    pub fn from_vessel_model(
        vessel: &shared_types::config::VesselConfig,
        model: &vessel_model::VesselModel,
    ) -> Result<Self, ObserverModelError> {
        Self::new(
            model.inertia,
            vessel.mass.mass_kg,
            vessel.main_dimensions.lpp_m,
        )
    }

    /// Linear damping D = M / T per DOF for the observer's time constants.
    pub fn damping(&self, time_constants_s: &[f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| self.inertia[k] / time_constants_s[k])
    }
}

/// Tunables of the estimators (validated by the parameter table; SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverSettings {
    /// ω₀: peak frequency of the wave model (rad/s), ≈ 2π / Tp.
    pub wave_omega_rad_s: f64,
    /// Adapt ω₀ to the measured wave motion (zero-crossing period of the WF estimate).
    pub adaptive_wave_omega: bool,
    /// λ: relative damping of the wave model.
    pub wave_damping: f64,
    /// ζₙ: relative damping of the notch (passive observer).
    pub notch_zeta: f64,
    /// ω_c / ω₀: cut-off of the passive observer's kinematic gain.
    pub cutoff_ratio: f64,
    /// K₄ (dimensionless: × m, m, m·L² / L) of the passive observer's kinetic injection.
    pub k4: [f64; 3],
    /// K₃ = k3_ratio · K₄ / √(L/g) (passive observer's bias gain).
    pub k3_ratio: f64,
    /// T_b: bias time constant (s).
    pub bias_time_constant_s: f64,
    /// T of the observer's linear damping D = M / T (s): surge, sway, yaw.
    pub damping_time_constants_s: [f64; 3],
    /// Kalman filter: measurement noise, position (m) and heading (rad), standard deviation.
    pub kalman_position_noise_m: f64,
    pub kalman_heading_noise_rad: f64,
    /// Kalman filter: process noise intensities: wave (m/s², rad/s² per √Hz), bias (N per
    /// √s, as a fraction of the vessel's mass × g·1e-3) and velocity (m/s² per √Hz).
    pub kalman_wave_noise: f64,
    pub kalman_bias_noise: f64,
    pub kalman_velocity_noise: f64,
    /// Sub-steps of the observer's integration per controller cycle.
    pub substeps: u32,
}

impl ObserverSettings {
    /// Values that work on the bundled tanker in the seed paper's Env.1 with no per-direction
    /// tuning, ω₀ for Tp = 8 s: the first working tuning of docs/estimation.md, with a
    /// lower cut-off and a deeper notch (ω_c = 0.7 ω₀, ζₙ = 2), which halve the aft azimuth's
    /// thrust activity in beam seas, K₄ × 5 and K₃ ÷ 2, which bring the box manoeuvre's tracking
    /// error under 1 m; the Kalman noises chosen on the same sweep.
    /// The parameter table's defaults (declared there, once).
    pub fn defaults() -> Self {
        crate::params::ControllerParams::defaults(&[]).observer
    }
}

/// What an estimator knows after a cycle ({n} for poses and bias, {b} for velocity).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Estimate {
    /// LF pose [x, y, ψ].
    pub eta: [f64; 3],
    /// LF velocity [u, v, r] in {b}.
    pub nu: [f64; 3],
    /// Bias force [N, E (N), N·m] in {n}.
    pub bias: [f64; 3],
    /// WF motion [x, y, ψ] (the model's ξ₂).
    pub wave: [f64; 3],
    /// Measurement minus prediction (zero when predicting).
    pub innovation: [f64; 3],
    /// ω₀ in use (rad/s).
    pub wave_omega_rad_s: f64,
}

/// A measured pose [x, y, ψ]: the only input an estimator corrects with.
pub type Pose = [f64; 3];

/// y − (η̂ + ξ̂₂), the heading on the shortest angle.
fn innovation(y: &Pose, eta: &[f64; 3], wave: &[f64; 3]) -> [f64; 3] {
    [
        y[0] - eta[0] - wave[0],
        y[1] - eta[1] - wave[1],
        angle_difference(y[2], wrap_to_pi(eta[2] + wave[2])),
    ]
}

/// {n} ← {b} for a planar force or velocity.
fn to_ned(psi: f64, v: [f64; 3]) -> [f64; 3] {
    let (n, e) = body_to_ned_planar(psi, v[0], v[1]);
    [n, e, v[2]]
}

/// {b} ← {n}.
fn to_body(psi: f64, v: [f64; 3]) -> [f64; 3] {
    let (x, y) = shared_types::frames::ned_to_body_planar(psi, v[0], v[1]);
    [x, y, v[2]]
}

/// Tracks ω₀ from the zero crossings of the measured WF motion (y − η̂) in the DOF with most of
/// it: the mean interval between upward crossings is its zero-crossing period T_z. A large
/// vessel's WF motion is narrow-banded around the wave peak (its response rolls off above ωp),
/// so T_z of the motion is taken as Tp — unlike T_z of the sea surface, which is ≈ Tp / 1.29
/// for JONSWAP γ = 3.3. Smoothed over ~20 crossings, bounded to [0.3, 2] × the parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveFrequencyTracker {
    last_sign: [bool; 3],
    since_crossing_s: [f64; 3],
    period_s: [f64; 3],
    energy: [f64; 3],
}

impl WaveFrequencyTracker {
    pub fn new(omega0: f64) -> Self {
        let tz = 2.0 * std::f64::consts::PI / omega0;
        Self {
            last_sign: [false; 3],
            since_crossing_s: [0.0; 3],
            period_s: [tz; 3],
            energy: [0.0; 3],
        }
    }

    /// Feeds one cycle's measured WF motion; returns the new ω₀ estimate.
    pub fn update(&mut self, h_s: f64, wave: &[f64; 3], nominal: f64) -> f64 {
        const SMOOTHING: f64 = 0.05;
        for k in 0..3 {
            let scale = if k == 2 { 100.0 } else { 1.0 };
            self.energy[k] += (h_s / 120.0) * ((wave[k] * scale).powi(2) - self.energy[k]);
            self.since_crossing_s[k] += h_s;
            let up = wave[k] > 0.0;
            if up && !self.last_sign[k] {
                let t = self.since_crossing_s[k];
                if t > 1.0 && t < 60.0 {
                    self.period_s[k] += SMOOTHING * (t - self.period_s[k]);
                }
                self.since_crossing_s[k] = 0.0;
            }
            self.last_sign[k] = up;
        }
        let k = (0..3)
            .max_by(|a, b| self.energy[*a].total_cmp(&self.energy[*b]))
            .unwrap_or(0);
        let w = 2.0 * std::f64::consts::PI / self.period_s[k];
        w.clamp(0.3 * nominal, 2.0 * nominal)
    }
}

/// An innovation this large (m, m, rad) is not wave motion or noise but a jump of the position
/// reference (or garbage that passed the plausibility checks): the estimator restarts at the
/// measurement rather than integrate it. Counted in [`StateEstimator::resets`].
pub const RESET_INNOVATION: [f64; 3] = [20.0, 20.0, 0.35];

/// The selected estimator. Only it runs; a live switch starts the newly selected one from the
/// last estimate, so the command does not jump.
pub struct StateEstimator {
    model: ObserverModel,
    passive: PassiveObserver,
    kalman: KalmanObserver,
    tracker: WaveFrequencyTracker,
    kind: EstimatorKind,
    omega0: f64,
    last: Estimate,
    initialised: bool,
    resets: u64,
}

impl StateEstimator {
    pub fn new(model: ObserverModel, settings: &ObserverSettings) -> Self {
        Self {
            model,
            passive: PassiveObserver::default(),
            kalman: KalmanObserver::new(settings),
            tracker: WaveFrequencyTracker::new(settings.wave_omega_rad_s),
            kind: EstimatorKind::None,
            omega0: settings.wave_omega_rad_s,
            last: Estimate::default(),
            initialised: false,
            resets: 0,
        }
    }

    /// Restarts forced by a jump in the measurement or a non-finite estimate.
    pub fn resets(&self) -> u64 {
        self.resets
    }

    pub fn model(&self) -> &ObserverModel {
        &self.model
    }

    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// Restarts at the measured pose, at rest, with no bias.
    pub fn reset(&mut self, y: &Pose, settings: &ObserverSettings) {
        self.last = Estimate {
            eta: *y,
            wave_omega_rad_s: settings.wave_omega_rad_s,
            ..Default::default()
        };
        self.passive.start_from(&self.last);
        self.kalman.start_from(&self.last, settings);
        self.tracker = WaveFrequencyTracker::new(settings.wave_omega_rad_s);
        self.omega0 = settings.wave_omega_rad_s;
        self.initialised = true;
    }

    /// One controller cycle of `h_s`: predicts under the body force `tau` (N, N, N·m) and
    /// corrects with `y` when there is a measurement. For [`EstimatorKind::None`] the estimate
    /// is the measurement itself (and the last one while there is none).
    pub fn update(
        &mut self,
        kind: EstimatorKind,
        h_s: f64,
        y: Option<&Pose>,
        tau: [f64; 3],
        settings: &ObserverSettings,
    ) -> Estimate {
        if !self.initialised {
            match y {
                Some(y) => self.reset(y, settings),
                None => return self.last,
            }
        }
        if kind != self.kind {
            match kind {
                EstimatorKind::Passive => self.passive.start_from(&self.last),
                EstimatorKind::Kalman => self.kalman.start_from(&self.last, settings),
                EstimatorKind::None => {}
            }
            self.kind = kind;
        }
        self.omega0 = if settings.adaptive_wave_omega && kind != EstimatorKind::None {
            let wf = [0, 1, 2].map(|k| self.last.wave[k] + self.last.innovation[k]);
            self.tracker.update(h_s, &wf, settings.wave_omega_rad_s)
        } else {
            settings.wave_omega_rad_s
        };
        let d = self.model.damping(&settings.damping_time_constants_s);
        let previous = self.last;
        self.last = match kind {
            EstimatorKind::Passive => {
                self.passive
                    .update(h_s, y, tau, &self.model, &d, self.omega0, settings)
            }
            EstimatorKind::Kalman => {
                self.kalman
                    .update(h_s, y, tau, &self.model, &d, self.omega0, settings)
            }
            EstimatorKind::None => Estimate {
                eta: y.copied().unwrap_or(self.last.eta),
                wave_omega_rad_s: self.omega0,
                ..Default::default()
            },
        };
        let e = &self.last;
        let finite = [e.eta, e.nu, e.bias, e.wave, e.innovation]
            .iter()
            .flatten()
            .all(|v| v.is_finite());
        let jump = (0..3).any(|k| e.innovation[k].abs() > RESET_INNOVATION[k]);
        if let (Some(y), true) = (y, !finite || jump) {
            self.resets += 1;
            self.reset(y, settings);
            if finite {
                // A jump of the reference: the slowly varying loads are still what they were.
                self.last.bias = previous.bias;
                self.passive.start_from(&self.last);
                self.kalman.start_from(&self.last, settings);
            }
        } else if !finite {
            // Predicting with nothing to restart from: keep the last finite estimate and
            // restart at the next measurement.
            self.resets += 1;
            self.last = previous;
            self.initialised = false;
        }
        self.last
    }
}

#[cfg(test)]
mod tests;
