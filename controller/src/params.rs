//! Every tunable of the controller, by name: gains, filter parameters, allocation weights and
//! bounds, stale-input handling and the algorithm choices. The table is what the parameter
//! service, the parameter files and `holdfast param` all use, so a name means the same thing
//! everywhere, and every change is validated here (range, kind) before anything is touched.
//!
//! Units are SI. The seed paper's PID table is in kN, m, rad: the bundled parameter file holds
//! those numbers × 1000.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use shared_types::config::ConfigError;

use crate::allocation::{AllocationSettings, AllocatorKind, ThrusterGeometry};
use crate::observer::{EstimatorKind, ObserverSettings};
use crate::pid::PidGains;
use crate::reference::ReferenceDof;
use crate::stage::{Choice, MotionControllerKind, Registry, StageKind};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ReferenceFilterKind {
    /// Fossen's third-order reference model.
    ThirdOrder = 0,
    /// No filter: the setpoint is the reference (a step).
    Off = 1,
}

impl ReferenceFilterKind {
    pub const ALL: [ReferenceFilterKind; 2] = [Self::ThirdOrder, Self::Off];

    pub fn name(&self) -> &'static str {
        REFERENCE_FILTERS[*self as usize]
    }
}

/// Handling of a state that stopped arriving (docs/realtime.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaleSettings {
    /// A state older than this (wall-clock s, by its host timestamp) is stale.
    pub stale_after_s: f64,
    /// Vessel seconds the last command is held once the state is stale.
    pub hold_s: f64,
    /// Vessel seconds over which thrust then ramps to zero.
    pub ramp_down_s: f64,
    /// Vessel seconds the controller regulates on the estimator's prediction once the state is
    /// stale, before the hold (needs an estimator other than `none`).
    pub dead_reckoning_s: f64,
}

/// How the motion controller uses the estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlSettings {
    /// Fraction of the estimated bias fed forward as the integral action (0 = off).
    pub bias_feedforward: f64,
    /// The estimator's force input is the thrusters' feedback while it is fresh (else the
    /// command through the thrusters' lag).
    pub feedback_force_input: bool,
    /// Fraction of the wind load, computed from a measured wind with the vessel's wind model,
    /// fed forward (0 = off). Needs a wind measurement: the sim publishes one, the basin none.
    pub wind_feedforward: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ControllerParams {
    pub reference: [ReferenceDof; 3],
    pub pid: [PidGains; 3],
    pub allocation: AllocationSettings,
    pub stale: StaleSettings,
    pub observer: ObserverSettings,
    pub control: ControlSettings,
    pub estimator: EstimatorKind,
    /// Setpoints farther than this from the vessel are refused (m).
    pub setpoint_max_distance_m: f64,
    /// Wall-clock time an external stage has to reply each cycle (ms).
    pub external_budget_ms: f64,
    pub reference_filter: Choice<ReferenceFilterKind>,
    pub motion_controller: Choice<MotionControllerKind>,
    pub allocator: Choice<AllocatorKind>,
    /// The registered plug-in stages' parameters, in the registry's value order
    /// ([`crate::stage::PluginEntry::values`] picks a stage's own).
    pub stage_values: Vec<f64>,
}

impl ControllerParams {
    /// Every parameter at the default its [`ParamTable`] entry declares (the seed paper's PID
    /// gains in SI, no estimator; see each entry).
    pub fn defaults(thrusters: &[ThrusterGeometry]) -> Self {
        // The inertia only sets the gains' ranges, not their defaults.
        ParamTable::new(thrusters, [1.0; 3]).defaults()
    }
}

/// Why a change was refused; fixed capacity, so refusing never allocates.
pub type Reason = heapless::String<{ shared_types::PARAM_TEXT_LEN }>;

fn reason(args: std::fmt::Arguments<'_>) -> Reason {
    let mut r = Reason::new();
    let _ = r.write_fmt(args);
    r
}

/// Which value a parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamId {
    Zeta(usize),
    Omega(usize),
    MaxVelocity(usize),
    MaxAcceleration(usize),
    Kp(usize),
    Ki(usize),
    Kd(usize),
    IntegralLimit(usize),
    SlackWeight(usize),
    ThrustChangeWeight,
    AzimuthChangeWeight,
    SingularityWeight,
    SingularityEpsilon,
    ThrusterMax(usize),
    ThrusterPowerWeight(usize),
    StaleAfter,
    Hold,
    RampDown,
    DeadReckoning,
    WaveOmega,
    AdaptiveWaveOmega,
    WaveDamping,
    NotchZeta,
    CutoffRatio,
    K4(usize),
    K3Ratio,
    BiasTimeConstant,
    ObserverDamping(usize),
    KalmanPositionNoise,
    KalmanHeadingNoise,
    KalmanWaveNoise,
    KalmanBiasNoise,
    KalmanVelocityNoise,
    Substeps,
    BiasFeedforward,
    WindFeedforward,
    SetpointMaxDistance,
    ExternalBudget,
    ForceInput,
    Estimator,
    ReferenceFilter,
    MotionController,
    Allocator,
    /// A plug-in stage's parameter: index into [`ControllerParams::stage_values`].
    Stage(usize),
}

#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Number(f64),
    Choice(&'static str),
}

/// A requested new value: a number, or the name of a choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamInput<'a> {
    Number(f64),
    Text(&'a str),
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Number(v) => write!(f, "{v}"),
            ParamValue::Choice(c) => write!(f, "{c}"),
        }
    }
}

#[derive(Debug, Clone)]
pub struct ParamSpec {
    pub id: ParamId,
    pub name: String,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    /// Allowed names of a choice (empty for numbers).
    pub choices: &'static [&'static str],
    /// The value a controller starts with when no file or change sets it.
    pub default: ParamValue,
    pub description: String,
}

const DOF: [&str; 3] = ["x", "y", "psi"];
const REFERENCE_FILTERS: &[&str] = &["third-order", "off"];
const ESTIMATORS: &[&str] = &["none", "passive", "kalman"];
const ON_OFF: &[&str] = &["off", "on"];
const FORCE_INPUTS: &[&str] = &["commanded", "feedback"];

fn choice(
    id: ParamId,
    name: &str,
    choices: &'static [&'static str],
    default: usize,
    description: &str,
) -> ParamSpec {
    ParamSpec {
        id,
        name: name.into(),
        unit: "",
        min: f64::NAN,
        max: f64::NAN,
        choices,
        default: ParamValue::Choice(choices[default]),
        description: description.into(),
    }
}

/// The fastest PD loop a parameter may ask for (rad/s): DP loops are 0.05–0.2 rad/s.
pub const MAX_LOOP_RAD_S: f64 = 1.0;
/// The most damping a parameter may ask for.
pub const MAX_ZETA: f64 = 5.0;

/// A number as a person reads it: 2.26e7 rather than 22600000.000000004.
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        // Four significant digits: 0.1° in radians reads 0.001745, not 0.0017.
        let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let t = format!("{v:.decimals$}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let t = format!("{v:.3e}");
        let (m, e) = t.split_once('e').unwrap_or((&t, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        format!("{m}e{e}")
    }
}

pub struct ParamTable {
    specs: Vec<ParamSpec>,
    registry: &'static Registry,
}

/// A number parameter: `[min, max]` in `unit`, starting at `default`.
struct Number {
    min: f64,
    max: f64,
    default: f64,
}

fn number(
    id: ParamId,
    name: String,
    unit: &'static str,
    range: Number,
    description: String,
) -> ParamSpec {
    ParamSpec {
        id,
        name,
        unit,
        min: range.min,
        max: range.max,
        choices: &[],
        default: ParamValue::Number(range.default),
        description,
    }
}

/// `[min, max]` starting at `default`.
fn range(min: f64, max: f64, default: f64) -> Number {
    Number { min, max, default }
}

impl ParamTable {
    /// The table for a vessel with these thrusters and low-frequency inertia `inertia` =
    /// diag(M_RB + A(0)) (kg, kg, kg·m²): gain ranges follow from it — a loop faster than
    /// [`MAX_LOOP_RAD_S`] or damped beyond ζ = [`MAX_ZETA`] is not DP, it is a typing error.
    /// The stages are those of the installed registry ([`crate::stage::registry`]).
    pub fn new(thrusters: &[ThrusterGeometry], inertia: [f64; 3]) -> Self {
        Self::with_registry(thrusters, inertia, crate::stage::registry())
    }

    /// [`Self::new`] with the stages of `registry`: its names are the choices of
    /// `algorithm.motion_controller` and `algorithm.allocator`, and each plug-in's declared
    /// parameters are `<stage>.<name>`.
    pub fn with_registry(
        thrusters: &[ThrusterGeometry],
        inertia: [f64; 3],
        registry: &'static Registry,
    ) -> Self {
        let mut s = Vec::new();
        let rated: f64 = thrusters.iter().map(|t| t.max_thrust_n).sum();
        let lever = thrusters
            .iter()
            .map(|t| t.x_m.hypot(t.y_m))
            .fold(1.0, f64::max);
        for (k, d) in DOF.iter().enumerate() {
            let (lin, rate, acc) = if k == 2 {
                ("rad", "rad/s", "rad/s²")
            } else {
                ("m", "m/s", "m/s²")
            };
            s.push(number(
                ParamId::Zeta(k),
                format!("reference.zeta_{d}"),
                "-",
                range(0.1, 5.0, 1.0),
                format!("reference-filter relative damping, {d}"),
            ));
            s.push(number(
                ParamId::Omega(k),
                format!("reference.omega_{d}"),
                "rad/s",
                range(1e-3, 2.0, 0.05),
                format!("reference-filter natural frequency, {d}"),
            ));
            s.push(number(
                ParamId::MaxVelocity(k),
                format!("reference.max_velocity_{d}"),
                rate,
                range(1e-4, 10.0, if k == 2 { 1f64.to_radians() } else { 0.5 }),
                format!("reference velocity limit, {d} ({lin})"),
            ));
            s.push(number(
                ParamId::MaxAcceleration(k),
                format!("reference.max_acceleration_{d}"),
                acc,
                range(1e-5, 5.0, if k == 2 { 0.1f64.to_radians() } else { 0.05 }),
                format!("reference acceleration limit, {d}"),
            ));
        }
        for (k, d) in DOF.iter().enumerate() {
            let (p, i, dd, f) = if k == 2 {
                ("N·m/rad", "N·m/(rad·s)", "N·m·s/rad", "N·m")
            } else {
                ("N/m", "N/(m·s)", "N·s/m", "N")
            };
            s.push(number(
                ParamId::Kp(k),
                format!("pid.kp_{d}"),
                p,
                range(
                    0.0,
                    inertia[k] * MAX_LOOP_RAD_S * MAX_LOOP_RAD_S,
                    [400e3, 400e3, 400e6][k],
                ),
                format!("proportional gain, {d} (at most M ω² for ω = {MAX_LOOP_RAD_S} rad/s)"),
            ));
            s.push(number(
                ParamId::Ki(k),
                format!("pid.ki_{d}"),
                i,
                range(
                    0.0,
                    inertia[k] * MAX_LOOP_RAD_S.powi(3),
                    [50.0, 50.0, 2e3][k],
                ),
                format!("integral gain, {d} (at most M ω³)"),
            ));
            s.push(number(
                ParamId::Kd(k),
                format!("pid.kd_{d}"),
                dd,
                range(
                    0.0,
                    2.0 * MAX_ZETA * inertia[k] * MAX_LOOP_RAD_S,
                    [2000e3, 2000e3, 200e6][k],
                ),
                format!("derivative gain, {d} (at most 2 ζ ω M for ζ = {MAX_ZETA})"),
            ));
            s.push(number(
                ParamId::IntegralLimit(k),
                format!("pid.integral_limit_{d}"),
                f,
                range(
                    0.0,
                    if k == 2 { rated * lever } else { rated },
                    [300e3, 300e3, 15e6][k],
                ),
                format!("largest integral term, {d} (at most what all thrusters together give)"),
            ));
        }
        for (k, d) in DOF.iter().enumerate() {
            s.push(number(
ParamId::SlackWeight(k),
format!("allocation.slack_weight_{d}"),
"1/kN²",
range(1.0, 1e5, 500.0),
format!("Q_{d}, weight of the squared slack in {d} (higher = priority; the moment row is in kN after dividing by the largest lever arm)"),
));
        }
        s.push(number(
            ParamId::ThrustChangeWeight,
            "allocation.thrust_change_weight".into(),
            "1/kN²",
            range(0.0, 1e4, 0.0),
            "weight of the squared thrust change per cycle (damps dither)".into(),
        ));
        s.push(number(
            ParamId::AzimuthChangeWeight,
            "allocation.azimuth_change_weight".into(),
            "1/rad²",
            range(0.0, 1e7, 1000.0),
            "Ω, weight of the squared azimuth change per cycle".into(),
        ));
        s.push(number(
            ParamId::SingularityWeight,
            "allocation.singularity_weight".into(),
            "-",
            range(0.0, 1e5, 10.0),
            "ρ of the singularity-avoidance term".into(),
        ));
        s.push(number(
            ParamId::SingularityEpsilon,
            "allocation.singularity_epsilon".into(),
            "-",
            range(1e-6, 1e3, 1.0),
            "ε of the singularity-avoidance term".into(),
        ));
        for (i, t) in thrusters.iter().enumerate() {
            s.push(number(
                ParamId::ThrusterMax(i),
                format!("thruster.{}.max_thrust_n", i + 1),
                "N",
                range(0.0, t.max_thrust_n, t.max_thrust_n),
                format!("thrust limit of {} (≤ its rating)", t.name),
            ));
            s.push(number(
                ParamId::ThrusterPowerWeight(i),
                format!("thruster.{}.power_weight", i + 1),
                "-",
                range(1e-3, 1e3, 1.0),
                format!("power weight of {}", t.name),
            ));
        }
        s.push(number(
            ParamId::StaleAfter,
            "stale.after_s".into(),
            "s (wall)",
            range(0.01, 60.0, 0.5),
            "age at which the state is stale".into(),
        ));
        s.push(number(
            ParamId::Hold,
            "stale.hold_s".into(),
            "s",
            range(0.0, 600.0, 2.0),
            "how long the last command is held on stale state".into(),
        ));
        s.push(number(
            ParamId::RampDown,
            "stale.ramp_down_s".into(),
            "s",
            range(0.0, 600.0, 10.0),
            "ramp to zero thrust after the hold".into(),
        ));
        s.push(number(
            ParamId::DeadReckoning,
            "stale.dead_reckoning_s".into(),
            "s",
            range(0.0, 600.0, 0.0),
            "regulate on the estimator's prediction this long before the hold (estimator ≠ none)"
                .into(),
        ));
        let obs: [(ParamId, &str, &str, Number, &str); 14] = [
            (
                ParamId::WaveOmega,
                "observer.wave_omega_rad_s",
                "rad/s",
                range(0.1, 3.0, 2.0 * std::f64::consts::PI / 8.0),
                "ω₀, wave-model peak frequency (2π/Tp)",
            ),
            (
                ParamId::WaveDamping,
                "observer.wave_damping",
                "-",
                range(0.01, 1.0, 0.1),
                "λ, wave-model relative damping",
            ),
            (
                ParamId::NotchZeta,
                "observer.notch_zeta",
                "-",
                range(0.1, 5.0, 2.0),
                "ζₙ, notch relative damping (passive)",
            ),
            (
                ParamId::CutoffRatio,
                "observer.cutoff_ratio",
                "-",
                range(0.1, 10.0, 0.7),
                "ω_c / ω₀, kinematic cut-off (passive)",
            ),
            (
                ParamId::K4(0),
                "observer.k4_x",
                "-",
                range(0.0, 10.0, 0.5),
                "K₄ surge, × m·g/L (passive)",
            ),
            (
                ParamId::K4(1),
                "observer.k4_y",
                "-",
                range(0.0, 10.0, 0.5),
                "K₄ sway, × m·g/L (passive)",
            ),
            (
                ParamId::K4(2),
                "observer.k4_psi",
                "-",
                range(0.0, 10.0, 0.05),
                "K₄ yaw, × m·g·L (passive)",
            ),
            (
                ParamId::K3Ratio,
                "observer.k3_ratio",
                "-",
                range(0.0, 10.0, 0.05),
                "K₃ = ratio · K₄ / √(L/g), bias gain (passive)",
            ),
            (
                ParamId::BiasTimeConstant,
                "observer.bias_time_constant_s",
                "s",
                range(10.0, 1e9, 1e6),
                "T_b, bias time constant",
            ),
            (
                ParamId::KalmanPositionNoise,
                "observer.kalman_position_noise_m",
                "m",
                range(1e-4, 10.0, 0.5),
                "measurement noise, position (Kalman)",
            ),
            (
                ParamId::KalmanHeadingNoise,
                "observer.kalman_heading_noise_rad",
                "rad",
                range(1e-5, 1.0, 0.01),
                "measurement noise, heading (Kalman)",
            ),
            (
                ParamId::KalmanWaveNoise,
                "observer.kalman_wave_noise",
                "m/s^1.5",
                range(1e-4, 100.0, 1.0),
                "process noise of the wave model (Kalman; heading ÷ L)",
            ),
            (
                ParamId::KalmanBiasNoise,
                "observer.kalman_bias_noise",
                "N/s^0.5",
                range(0.0, 1e7, 100.0),
                "process noise of the bias (Kalman; yaw × L)",
            ),
            (
                ParamId::KalmanVelocityNoise,
                "observer.kalman_velocity_noise",
                "m/s^1.5",
                range(1e-8, 1.0, 2e-4),
                "process noise of the LF velocity (Kalman; yaw ÷ L)",
            ),
        ];
        for (id, name, unit, r, d) in obs {
            s.push(number(id, name.into(), unit, r, d.into()));
        }
        for (k, d) in DOF.iter().enumerate() {
            s.push(number(
                ParamId::ObserverDamping(k),
                format!("observer.damping_time_constant_{d}"),
                "s",
                range(1.0, 1e5, [300.0, 100.0, 100.0][k]),
                format!("T of the observer's linear damping D = M / T, {d}"),
            ));
        }
        s.push(number(
            ParamId::Substeps,
            "observer.substeps".into(),
            "-",
            range(1.0, 50.0, 5.0),
            "integration sub-steps per cycle (whole number)".into(),
        ));
        s.push(number(
            ParamId::BiasFeedforward,
            "control.bias_feedforward".into(),
            "-",
            range(0.0, 1.0, 0.0),
            "fraction of the estimated bias fed forward as integral action".into(),
        ));
        s.push(number(
            ParamId::WindFeedforward,
            "control.wind_feedforward".into(),
            "-",
            range(0.0, 1.0, 0.0),
            "fraction of the measured wind's load fed forward (needs a wind measurement)".into(),
        ));
        s.push(number(
            ParamId::SetpointMaxDistance,
            "setpoint.max_distance_m".into(),
            "m",
            range(1.0, 10_000.0, 300.0),
            "setpoints farther than this from the vessel are refused".into(),
        ));
        s.push(number(
            ParamId::ExternalBudget,
            "external.budget_ms".into(),
            "ms (wall)",
            range(0.1, 1000.0, 20.0),
            "how long an external stage has to reply each cycle; later, the built-in stage serves"
                .into(),
        ));
        s.push(choice(
            ParamId::AdaptiveWaveOmega,
            "observer.adaptive_wave_omega",
            ON_OFF,
            0,
            "track ω₀ from the measured wave-frequency motion",
        ));
        s.push(choice(
            ParamId::ForceInput,
            "observer.force_input",
            FORCE_INPUTS,
            0,
            "estimator force input: the command through the thrusters' lag, or the thrusters' fresh feedback",
        ));
        s.push(choice(
            ParamId::Estimator,
            "algorithm.estimator",
            ESTIMATORS,
            0,
            "state estimator between the measurement and the motion controller",
        ));
        s.push(choice(
            ParamId::ReferenceFilter,
            "algorithm.reference_filter",
            registry.reference_filter_names(),
            0,
            "reference filter",
        ));
        s.push(choice(
            ParamId::MotionController,
            "algorithm.motion_controller",
            registry.motion_controller_names(),
            0,
            "motion controller",
        ));
        s.push(choice(
            ParamId::Allocator,
            "algorithm.allocator",
            registry.allocator_names(),
            0,
            "thrust allocator",
        ));
        for (i, (_, _, stage, p)) in registry.params().enumerate() {
            s.push(number(
                ParamId::Stage(i),
                format!("{stage}.{}", p.name),
                p.unit,
                range(p.min, p.max, p.default),
                format!("{stage}: {}", p.description),
            ));
        }
        Self { specs: s, registry }
    }

    /// Every parameter at its declared default.
    pub fn defaults(&self) -> ControllerParams {
        let mut p = blank(self.registry.value_count());
        for spec in &self.specs {
            match spec.default {
                ParamValue::Number(v) => write_number(&mut p, spec.id, v),
                ParamValue::Choice(c) => {
                    let pos = spec.choices.iter().position(|x| *x == c).unwrap_or(0);
                    write_choice(&mut p, spec.id, pos)
                }
            }
        }
        p
    }

    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    pub fn find(&self, name: &str) -> Option<&ParamSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    pub fn get(&self, p: &ControllerParams, id: ParamId) -> ParamValue {
        use ParamId::*;
        ParamValue::Number(match id {
            Zeta(k) => p.reference[k].zeta,
            Omega(k) => p.reference[k].omega_rad_s,
            MaxVelocity(k) => p.reference[k].max_velocity,
            MaxAcceleration(k) => p.reference[k].max_acceleration,
            Kp(k) => p.pid[k].kp,
            Ki(k) => p.pid[k].ki,
            Kd(k) => p.pid[k].kd,
            IntegralLimit(k) => p.pid[k].integral_limit,
            SlackWeight(k) => p.allocation.slack_weight[k],
            ThrustChangeWeight => p.allocation.thrust_change_weight,
            AzimuthChangeWeight => p.allocation.azimuth_change_weight,
            SingularityWeight => p.allocation.singularity_weight,
            SingularityEpsilon => p.allocation.singularity_epsilon,
            ThrusterMax(i) => p.allocation.max_thrust_n[i],
            ThrusterPowerWeight(i) => p.allocation.power_weight[i],
            StaleAfter => p.stale.stale_after_s,
            Hold => p.stale.hold_s,
            RampDown => p.stale.ramp_down_s,
            DeadReckoning => p.stale.dead_reckoning_s,
            WaveOmega => p.observer.wave_omega_rad_s,
            WaveDamping => p.observer.wave_damping,
            NotchZeta => p.observer.notch_zeta,
            CutoffRatio => p.observer.cutoff_ratio,
            K4(k) => p.observer.k4[k],
            K3Ratio => p.observer.k3_ratio,
            BiasTimeConstant => p.observer.bias_time_constant_s,
            ObserverDamping(k) => p.observer.damping_time_constants_s[k],
            KalmanPositionNoise => p.observer.kalman_position_noise_m,
            KalmanHeadingNoise => p.observer.kalman_heading_noise_rad,
            KalmanWaveNoise => p.observer.kalman_wave_noise,
            KalmanBiasNoise => p.observer.kalman_bias_noise,
            KalmanVelocityNoise => p.observer.kalman_velocity_noise,
            Substeps => p.observer.substeps as f64,
            BiasFeedforward => p.control.bias_feedforward,
            WindFeedforward => p.control.wind_feedforward,
            SetpointMaxDistance => p.setpoint_max_distance_m,
            ExternalBudget => p.external_budget_ms,
            AdaptiveWaveOmega => {
                return ParamValue::Choice(ON_OFF[p.observer.adaptive_wave_omega as usize])
            }
            Estimator => return ParamValue::Choice(p.estimator.name()),
            ForceInput => {
                return ParamValue::Choice(FORCE_INPUTS[p.control.feedback_force_input as usize])
            }
            ReferenceFilter => {
                return ParamValue::Choice(self.registry.reference_filter_name(p.reference_filter))
            }
            MotionController => {
                return ParamValue::Choice(
                    self.registry.motion_controller_name(p.motion_controller),
                )
            }
            Allocator => return ParamValue::Choice(self.registry.allocator_name(p.allocator)),
            Stage(i) => p.stage_values[i],
        })
    }

    /// Validates and applies one change. On error nothing is changed and the reason says why.
    /// Runs inside the control loop, so it never allocates: the reason is a fixed-size string.
    // The reason is a fixed-size string on purpose: refusals happen inside the loop.
    #[allow(clippy::result_large_err)]
    pub fn set(
        &self,
        p: &mut ControllerParams,
        name: &str,
        value: ParamInput<'_>,
    ) -> Result<(), Reason> {
        let Some(spec) = self.find(name) else {
            return Err(reason(format_args!(
                "unknown parameter `{name}` (see `holdfast param list`)"
            )));
        };
        use ParamId::*;
        if !spec.choices.is_empty() {
            let pos = match value {
                ParamInput::Text(c) => spec.choices.iter().position(|x| *x == c),
                ParamInput::Number(_) => None,
            };
            let Some(pos) = pos else {
                let mut r = reason(format_args!("`{name}` must be one of "));
                for (i, c) in spec.choices.iter().enumerate() {
                    let _ = write!(r, "{}{c}", if i > 0 { ", " } else { "" });
                }
                if let ParamInput::Text(c) = value {
                    let _ = write!(r, "; got `{c}`");
                }
                return Err(r);
            };
            write_choice(p, spec.id, pos);
            return Ok(());
        }
        let ParamInput::Number(v) = value else {
            return Err(reason(format_args!("`{name}` is a number ({})", spec.unit)));
        };
        if !(v.is_finite() && v >= spec.min && v <= spec.max) {
            return Err(reason(format_args!(
                "{} is out of range for `{name}`: must be within [{}, {}] {}",
                readable(v),
                readable(spec.min),
                readable(spec.max),
                spec.unit
            )));
        }
        if spec.id == Substeps && v.fract() != 0.0 {
            return Err(reason(format_args!(
                "`{name}` must be a whole number, got {v}"
            )));
        }
        write_number(p, spec.id, v);
        Ok(())
    }

    /// Applies a parameter file (nested TOML tables; `[pid] kp_x = …` is `pid.kp_x`). Any
    /// unknown key or bad value is an error naming the file and the key; then nothing applies.
    pub fn load_file(&self, p: &mut ControllerParams, file: &Path) -> Result<(), ConfigError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| ConfigError::new(file, "", format!("cannot read: {e}")))?;
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::new(file, "", e.to_string()))?;
        let mut flat = BTreeMap::new();
        flatten("", &toml::Value::Table(table), &mut flat);
        let mut candidate = p.clone();
        for (key, value) in flat {
            let v = match &value {
                toml::Value::Float(f) => ParamInput::Number(*f),
                toml::Value::Integer(i) => ParamInput::Number(*i as f64),
                toml::Value::String(s) => ParamInput::Text(s),
                other => {
                    return Err(ConfigError::new(
                        file,
                        key,
                        format!("expected a number or a name, got {other}"),
                    ))
                }
            };
            self.set(&mut candidate, &key, v)
                .map_err(|why| ConfigError::new(file, key.clone(), why.as_str()))?;
        }
        *p = candidate;
        Ok(())
    }

    /// The parameter file form of `values` (name → value), loadable with [`Self::load_file`].
    pub fn to_file_text(values: &[(String, toml::Value)]) -> String {
        let mut groups: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
        for (name, v) in values {
            let (group, key) = name.rsplit_once('.').unwrap_or(("", name));
            groups
                .entry(group.to_string())
                .or_default()
                .push((key.to_string(), v.to_string()));
        }
        let mut out = String::from(
            "# Holdfast controller parameters (SI units; see `holdfast param list`).\n",
        );
        for (group, entries) in groups {
            out += &format!("\n[{group}]\n");
            for (k, v) in entries {
                out += &format!("{k} = {v}\n");
            }
        }
        out
    }

    /// A parameter file holding every value of `p`, loadable with [`Self::load_file`].
    /// A plug-in's parameters, and the external stages', are written when that stage is
    /// selected or one differs from its default (the others are in force nowhere; leaving them
    /// out keeps a file independent of which plug-ins a build registered).
    pub fn file_text(&self, p: &ControllerParams) -> String {
        let owners: Vec<_> = self.registry.params().collect();
        let values: Vec<_> = self
            .specs()
            .iter()
            .filter(|s| match s.id {
                ParamId::Stage(i) => {
                    let (kind, plugin, _, _) = owners[i];
                    let selected = match kind {
                        StageKind::MotionController => {
                            p.motion_controller == Choice::Plugin(plugin)
                        }
                        StageKind::Allocator => p.allocator == Choice::Plugin(plugin),
                        StageKind::ReferenceFilter => p.reference_filter == Choice::Plugin(plugin),
                    };
                    selected || self.get(p, s.id) != s.default
                }
                ParamId::ExternalBudget => {
                    p.motion_controller == Choice::External
                        || p.allocator == Choice::External
                        || self.get(p, s.id) != s.default
                }
                _ => true,
            })
            .map(|s| (s.name.clone(), Self::file_value(&self.get(p, s.id))))
            .collect();
        Self::to_file_text(&values)
    }

    /// `value` as it is written in a parameter file.
    pub fn file_value(value: &ParamValue) -> toml::Value {
        match value {
            ParamValue::Number(x) => toml::Value::Float(*x),
            ParamValue::Choice(c) => toml::Value::String(c.to_string()),
        }
    }
}

/// Writes choice `pos` of parameter `id` (already validated).
fn write_choice(p: &mut ControllerParams, id: ParamId, pos: usize) {
    use ParamId::*;
    match id {
        ReferenceFilter => {
            p.reference_filter = match ReferenceFilterKind::ALL.get(pos) {
                Some(k) => Choice::Builtin(*k),
                None => Choice::Plugin(pos - ReferenceFilterKind::ALL.len()),
            }
        }
        MotionController => p.motion_controller = choice_at(&MotionControllerKind::ALL, pos),
        Allocator => p.allocator = choice_at(&AllocatorKind::ALL, pos),
        Estimator => p.estimator = EstimatorKind::ALL[pos],
        AdaptiveWaveOmega => p.observer.adaptive_wave_omega = pos == 1,
        ForceInput => p.control.feedback_force_input = pos == 1,
        _ => unreachable!("only choice ids have choices"),
    }
}

/// The stage choice at position `pos` of its name list: the built-ins, `external`, plug-ins.
fn choice_at<B: Copy>(builtin: &[B], pos: usize) -> Choice<B> {
    match builtin.get(pos) {
        Some(k) => Choice::Builtin(*k),
        None if pos == builtin.len() => Choice::External,
        None => Choice::Plugin(pos - builtin.len() - 1),
    }
}

/// Writes number `v` to parameter `id` (already validated).
fn write_number(p: &mut ControllerParams, id: ParamId, v: f64) {
    use ParamId::*;
    match id {
        Zeta(k) => p.reference[k].zeta = v,
        Omega(k) => p.reference[k].omega_rad_s = v,
        MaxVelocity(k) => p.reference[k].max_velocity = v,
        MaxAcceleration(k) => p.reference[k].max_acceleration = v,
        Kp(k) => p.pid[k].kp = v,
        Ki(k) => p.pid[k].ki = v,
        Kd(k) => p.pid[k].kd = v,
        IntegralLimit(k) => p.pid[k].integral_limit = v,
        SlackWeight(k) => p.allocation.slack_weight[k] = v,
        ThrustChangeWeight => p.allocation.thrust_change_weight = v,
        AzimuthChangeWeight => p.allocation.azimuth_change_weight = v,
        SingularityWeight => p.allocation.singularity_weight = v,
        SingularityEpsilon => p.allocation.singularity_epsilon = v,
        ThrusterMax(i) => p.allocation.max_thrust_n[i] = v,
        ThrusterPowerWeight(i) => p.allocation.power_weight[i] = v,
        StaleAfter => p.stale.stale_after_s = v,
        Hold => p.stale.hold_s = v,
        RampDown => p.stale.ramp_down_s = v,
        DeadReckoning => p.stale.dead_reckoning_s = v,
        WaveOmega => p.observer.wave_omega_rad_s = v,
        WaveDamping => p.observer.wave_damping = v,
        NotchZeta => p.observer.notch_zeta = v,
        CutoffRatio => p.observer.cutoff_ratio = v,
        K4(k) => p.observer.k4[k] = v,
        K3Ratio => p.observer.k3_ratio = v,
        BiasTimeConstant => p.observer.bias_time_constant_s = v,
        ObserverDamping(k) => p.observer.damping_time_constants_s[k] = v,
        KalmanPositionNoise => p.observer.kalman_position_noise_m = v,
        KalmanHeadingNoise => p.observer.kalman_heading_noise_rad = v,
        KalmanWaveNoise => p.observer.kalman_wave_noise = v,
        KalmanBiasNoise => p.observer.kalman_bias_noise = v,
        KalmanVelocityNoise => p.observer.kalman_velocity_noise = v,
        Substeps => p.observer.substeps = v as u32,
        BiasFeedforward => p.control.bias_feedforward = v,
        WindFeedforward => p.control.wind_feedforward = v,
        SetpointMaxDistance => p.setpoint_max_distance_m = v,
        ExternalBudget => p.external_budget_ms = v,
        Stage(i) => p.stage_values[i] = v,
        Estimator | ForceInput | AdaptiveWaveOmega | ReferenceFilter | MotionController
        | Allocator => {
            unreachable!("choices are handled above")
        }
    }
}

/// Every field zero or its first kind: what [`ParamTable::defaults`] writes the declared
/// defaults over (every field is a parameter, so none stays blank).
fn blank(stage_values: usize) -> ControllerParams {
    let dof = ReferenceDof {
        zeta: 0.0,
        omega_rad_s: 0.0,
        max_velocity: 0.0,
        max_acceleration: 0.0,
    };
    let pid = PidGains {
        kp: 0.0,
        ki: 0.0,
        kd: 0.0,
        integral_limit: 0.0,
    };
    ControllerParams {
        reference: [dof; 3],
        pid: [pid; 3],
        allocation: AllocationSettings {
            slack_weight: [0.0; 3],
            thrust_change_weight: 0.0,
            azimuth_change_weight: 0.0,
            singularity_weight: 0.0,
            singularity_epsilon: 0.0,
            // Slots beyond the vessel's thrusters are never read; 1 keeps them neutral.
            power_weight: [1.0; shared_types::MAX_THRUSTERS],
            max_thrust_n: [0.0; shared_types::MAX_THRUSTERS],
        },
        stale: StaleSettings {
            stale_after_s: 0.0,
            hold_s: 0.0,
            ramp_down_s: 0.0,
            dead_reckoning_s: 0.0,
        },
        observer: ObserverSettings {
            wave_omega_rad_s: 0.0,
            adaptive_wave_omega: false,
            wave_damping: 0.0,
            notch_zeta: 0.0,
            cutoff_ratio: 0.0,
            k4: [0.0; 3],
            k3_ratio: 0.0,
            bias_time_constant_s: 0.0,
            damping_time_constants_s: [0.0; 3],
            kalman_position_noise_m: 0.0,
            kalman_heading_noise_rad: 0.0,
            kalman_wave_noise: 0.0,
            kalman_bias_noise: 0.0,
            kalman_velocity_noise: 0.0,
            substeps: 0,
        },
        control: ControlSettings {
            bias_feedforward: 0.0,
            feedback_force_input: false,
            wind_feedforward: 0.0,
        },
        estimator: EstimatorKind::ALL[0],
        setpoint_max_distance_m: 0.0,
        external_budget_ms: 0.0,
        reference_filter: Choice::Builtin(ReferenceFilterKind::ThirdOrder),
        motion_controller: Choice::Builtin(MotionControllerKind::Pid),
        allocator: Choice::Builtin(AllocatorKind::ALL[0]),
        stage_values: vec![0.0; stage_values],
    }
}

fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, toml::Value>) {
    match v {
        toml::Value::Table(t) => {
            for (k, child) in t {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, child, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.clone());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled tanker's M_RB + A(0) (kg, kg, kg·m²).
    const INERTIA: [f64; 3] = [2.26e7, 3.87e7, 3.87e10];

    #[test]
    fn every_declared_default_is_a_valid_value() {
        let g = geometry();
        let table = ParamTable::new(&g, INERTIA);
        let mut p = ControllerParams::defaults(&g);
        for spec in table.specs() {
            let input = match &spec.default {
                ParamValue::Number(v) => ParamInput::Number(*v),
                ParamValue::Choice(c) => ParamInput::Text(c),
            };
            table
                .set(&mut p, &spec.name, input)
                .unwrap_or_else(|why| panic!("{}: default refused: {why}", spec.name));
            assert_eq!(table.get(&p, spec.id), spec.default, "{}", spec.name);
        }
        assert_eq!(p, ControllerParams::defaults(&g));
    }

    /// The bundled parameter files use only the table's names, within its ranges (loading
    /// checks both), and every unit they write in a comment is the table's.
    #[test]
    fn the_bundled_parameter_files_agree_with_the_table() {
        let g = geometry();
        let table = ParamTable::new(&g, INERTIA);
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/controller");
        let mut files = 0;
        let mut units = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let file = entry.unwrap().path();
            if file.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            files += 1;
            let mut p = ControllerParams::defaults(&g);
            table.load_file(&mut p, &file).unwrap();
            let text = std::fs::read_to_string(&file).unwrap();
            let mut section = String::new();
            for line in text.lines() {
                let line = line.trim();
                if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                    section = name.to_string();
                    continue;
                }
                let (Some((key, _)), Some((_, comment))) =
                    (line.split_once('='), line.split_once('#'))
                else {
                    continue;
                };
                if line.starts_with('#') {
                    continue;
                }
                let name = format!("{section}.{}", key.trim());
                let spec = table.find(&name).unwrap();
                let written = comment.split_whitespace().next().unwrap_or("");
                let written = written.replace('*', "·").replace("^2", "²");
                assert_eq!(written, spec.unit, "{}: {name}", file.display());
                units += 1;
            }
        }
        assert!(files >= 2 && units >= 20, "{files} files, {units} units");
    }

    /// The seed paper's loop is the table's defaults: its file sets them to the same values.
    #[test]
    fn the_paper_file_holds_the_declared_defaults() {
        let g = geometry();
        let table = ParamTable::new(&g, INERTIA);
        let mut p = ControllerParams::defaults(&g);
        let file =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/controller/paper_pid.toml");
        table.load_file(&mut p, &file).unwrap();
        for spec in table.specs() {
            if let (ParamValue::Number(a), ParamValue::Number(b)) =
                (table.get(&p, spec.id), &spec.default)
            {
                assert!(
                    (a - b).abs() <= 1e-4 * b.abs(),
                    "{}: file {a}, declared {b}",
                    spec.name
                );
            }
        }
    }

    fn geometry() -> Vec<ThrusterGeometry> {
        let v = shared_types::config::VesselConfig::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
        )
        .unwrap();
        ThrusterGeometry::from_vessel(&v).unwrap()
    }

    #[test]
    fn every_parameter_round_trips_through_get_and_set() {
        let g = geometry();
        let t = ParamTable::new(&g, INERTIA);
        let mut p = ControllerParams::defaults(&g);
        for spec in t.specs() {
            let v = t.get(&p, spec.id);
            let input = match &v {
                ParamValue::Number(x) => ParamInput::Number(*x),
                ParamValue::Choice(c) => ParamInput::Text(c),
            };
            t.set(&mut p, &spec.name, input)
                .unwrap_or_else(|e| panic!("{}: {e}", spec.name));
            assert_eq!(t.get(&p, spec.id), v);
        }
        assert_eq!(p, ControllerParams::defaults(&g));
        assert!(t.specs().len() > 40);
    }

    #[test]
    fn rejections_change_nothing_and_say_why() {
        let g = geometry();
        let t = ParamTable::new(&g, INERTIA);
        let mut p = ControllerParams::defaults(&g);
        let before = p.clone();
        let e = t
            .set(&mut p, "pid.kp_x", ParamInput::Number(-1.0))
            .unwrap_err();
        assert!(e.contains("out of range") && e.contains("pid.kp_x"), "{e}");
        let e = t
            .set(&mut p, "pid.kp_q", ParamInput::Number(1.0))
            .unwrap_err();
        assert!(e.contains("unknown parameter `pid.kp_q`"), "{e}");
        let e = t
            .set(&mut p, "algorithm.allocator", ParamInput::Text("magic"))
            .unwrap_err();
        assert!(
            e.contains("one of qp, power-cone, pseudo-inverse, external; got `magic`"),
            "{e}"
        );
        let e = t
            .set(&mut p, "thruster.1.max_thrust_n", ParamInput::Number(300e3))
            .unwrap_err();
        assert!(e.contains("2.46e5"), "{e}");
        assert!(t
            .set(&mut p, "pid.ki_x", ParamInput::Number(f64::NAN))
            .is_err());
        // A gain no DP loop on this vessel could use is refused, the limit printed readably.
        let e = t
            .set(&mut p, "pid.kp_x", ParamInput::Number(1e12))
            .unwrap_err();
        assert!(
            e.contains("1e12 is out of range") && e.contains("[0, 2.26e7] N/m"),
            "{e}"
        );
        assert!(t
            .set(&mut p, "pid.kd_psi", ParamInput::Number(4e11))
            .is_err());
        assert_eq!(p, before);
        t.set(
            &mut p,
            "algorithm.allocator",
            ParamInput::Text("pseudo-inverse"),
        )
        .unwrap();
        assert_eq!(p.allocator, Choice::Builtin(AllocatorKind::PseudoInverse));
    }

    #[test]
    fn numbers_print_as_a_person_reads_them() {
        assert_eq!(readable(22_600_000.000000004), "2.26e7");
        assert_eq!(readable(0.5), "0.5");
        assert_eq!(readable(0.1f64.to_radians()), "0.001745");
        assert_eq!(readable(12_345.6), "12346");
        assert_eq!(readable(-4.56789), "-4.568");
        assert_eq!(readable(246000.0), "2.46e5");
        assert_eq!(readable(1.0), "1");
        assert_eq!(readable(-1e-5), "-1e-5");
        assert_eq!(readable(0.0), "0");
    }

    #[test]
    fn file_round_trip_and_errors() {
        let g = geometry();
        let t = ParamTable::new(&g, INERTIA);
        let mut p = ControllerParams::defaults(&g);
        t.set(&mut p, "pid.kd_y", ParamInput::Number(1234.5))
            .unwrap();
        t.set(
            &mut p,
            "algorithm.allocator",
            ParamInput::Text("power-cone"),
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("hf_params_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("p.toml");
        std::fs::write(&file, t.file_text(&p)).unwrap();
        let mut q = ControllerParams::defaults(&g);
        t.load_file(&mut q, &file).unwrap();
        assert_eq!(q, p);

        std::fs::write(&file, "[pid]\nkp_x = 1.0\nkp_z = 2.0\n").unwrap();
        let e = t.load_file(&mut q, &file).unwrap_err();
        assert_eq!(e.key, "pid.kp_z");
        assert!(e.reason.contains("unknown parameter"));
        assert_eq!(q, p, "a bad file changes nothing");
        std::fs::write(&file, "[pid]\nkp_x = -4.0\n").unwrap();
        assert_eq!(t.load_file(&mut q, &file).unwrap_err().key, "pid.kp_x");
    }
}
