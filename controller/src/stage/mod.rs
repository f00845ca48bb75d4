//! Replaceable stages of the DP cycle, and their contracts.
//!
//! One controller cycle ([`crate::dp::DpController::run_cycle`]) is a chain:
//!
//!   reference filter → estimator → **motion controller** (τ in {b}) → **allocator**
//!   (τ → thrust and azimuth per thruster) → safety layer ([`safety`]).
//!
//! The reference filter and the two stages in bold are replaceable: a Rust type implements
//! [`ReferenceStage`], [`MotionControlStage`] or [`AllocationStage`] (with the matching
//! `…Plugin` trait for its name and declared parameters) and is added to a [`Registry`] in one
//! line. It is then selected by name
//! through the ordinary parameters `algorithm.motion_controller` / `algorithm.allocator` — in a
//! parameter file, a set file's parameter file, a campaign variant, `holdfast param set` or the
//! console — and its own parameters appear as `<stage name>.<parameter>` in `holdfast param
//! list`, are validated against their declared range, tuned live, saved and replayed like the
//! built-in ones. The built-in PID and the QP, power-cone and pseudo-inverse allocators are
//! the registry's first entries. The safety layer is not replaceable: it applies after every
//! allocator, built-in or not.
//!
//! What every stage may rely on, and must keep to, in [`MotionControlStage::update`] and
//! [`AllocationStage::update`] (they run inside the real-time loop):
//! - inputs are SI, full scale, each with its frame stated on the field; times are vessel
//!   seconds; the inputs are valid for the cycle's vessel time `vessel_time_s`;
//! - the parameter slice holds the stage's declared parameters, in declaration order, each
//!   within its declared range (the table refuses anything else);
//! - no allocation, no blocking (locks, I/O, sleeping), no panics: a stage is built and sized
//!   in `configure`, before the loop starts;
//! - a non-finite output, or one beyond a thruster's limits, never reaches the thrusters: the
//!   cycle holds or clamps it and latches the alarm [`crate::dp::alarm::STAGE_OUTPUT_INVALID`]
//!   (see [`safety`]).
//!
//! The contracts are written out for users in `docs/stages.md`.

pub mod external;
pub mod safety;

use std::sync::OnceLock;

use crate::allocation::{
    Actuation, AllocationSettings, AllocatorKind, StepBounds, ThrusterGeometry,
};
use crate::observer::{Estimate, ObserverModel};

/// One parameter a stage declares: its value is `<stage>.<name>` in the parameter table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageParam {
    pub name: &'static str,
    pub unit: &'static str,
    pub min: f64,
    pub max: f64,
    pub default: f64,
    pub description: &'static str,
}

/// What a stage is built from, once, before the loop starts.
#[derive(Debug, Clone, Copy)]
pub struct StageSetup<'a> {
    pub thrusters: &'a [ThrusterGeometry],
    /// The vessel's low-frequency model: diag(M_RB + A(0)) and its scales.
    pub model: ObserverModel,
    /// The controller step h (vessel s).
    pub step_s: f64,
}

/// The motion controller's inputs for one cycle.
#[derive(Debug, Clone, Copy)]
pub struct MotionInput<'a> {
    pub cycle: u64,
    /// Vessel time of the state this cycle regulates on (s).
    pub vessel_time_s: f64,
    /// Controller step h (vessel s).
    pub step_s: f64,
    /// Pose to regulate, {n}: [x m north, y m east, ψ rad]: the measurement, or the estimator's
    /// prediction while dead reckoning.
    pub pose: [f64; 3],
    /// The estimator's low-frequency estimate (η̂ in {n}; ν̂ = [u m/s, v m/s, r rad/s] in {b};
    /// bias b̂ = [N, N, N·m] in {n}), or None when `algorithm.estimator` is `none`.
    pub estimate: Option<&'a Estimate>,
    /// The reference filter's output, {n}: position [m, m, rad], velocity [m/s, m/s, rad/s],
    /// acceleration [m/s², m/s², rad/s²].
    pub reference_position: [f64; 3],
    pub reference_velocity: [f64; 3],
    pub reference_acceleration: [f64; 3],
    /// DOFs where the allocation could not deliver last cycle's demand (for anti-windup).
    pub saturated: [bool; 3],
    /// The vessel's low-frequency model.
    pub model: &'a ObserverModel,
}

/// A motion controller: pose error → generalised force demand τ in {b}.
pub trait MotionControlStage: Send {
    /// The stage starts to serve from scratch: at selection, a setpoint-mode change and after a
    /// long loss of the position reference. Forget integrals and previous errors.
    fn activate(&mut self);
    /// The position reference came back after a short loss (the reference and the estimate
    /// were kept): forget what depends on consecutive cycles (finite differences); keep
    /// learned offsets. Default: nothing.
    fn resume(&mut self) {}
    /// τ = [X N, Y N, N N·m] in {b}, pushing the vessel towards the reference. `params` are the
    /// stage's declared parameters in declaration order.
    fn update(&mut self, input: &MotionInput<'_>, params: &[f64]) -> [f64; 3];
}

/// The allocator's inputs for one cycle.
#[derive(Debug, Clone, Copy)]
pub struct AllocationInput<'a> {
    pub cycle: u64,
    pub step_s: f64,
    /// Demanded τ = [X N, Y N, N N·m] in {b}; always finite.
    pub demand: [f64; 3],
    pub thrusters: &'a [ThrusterGeometry],
    /// The command now in force (thrust N, azimuth rad in each thruster's representation).
    pub previous: &'a Actuation,
    /// What this cycle may change, per thruster (relative to `previous`): thrust within
    /// [du_min, du_max] N and azimuth within [da_min, da_max] rad. These already hold the
    /// thrust limits, astern limits, deselections, thrust rates, slew rates and forbidden
    /// sectors; the safety layer clamps to exactly these.
    pub bounds: &'a StepBounds,
    /// The allocation settings in force (weights, per-thruster thrust limits with deselected
    /// thrusters at zero).
    pub settings: &'a AllocationSettings,
    /// Thrusters deselected after a reported failure (bit i = thruster i).
    pub deselected: u32,
}

/// A thrust allocator: τ → thrust and azimuth of every thruster.
pub trait AllocationStage: Send {
    /// The stage starts to serve, from the command `current`.
    fn activate(&mut self, current: &Actuation);
    /// The next command. `params` are the stage's declared parameters in declaration order.
    fn update(&mut self, input: &AllocationInput<'_>, params: &[f64]) -> Actuation;
}

/// The reference filter's inputs for one cycle.
#[derive(Debug, Clone, Copy)]
pub struct ReferenceInput<'a> {
    pub cycle: u64,
    pub step_s: f64,
    /// The operator's setpoint, {n} (m, m, rad).
    pub setpoint: [f64; 3],
    /// Velocity and acceleration limits per DOF ({n}: m/s, m/s², rad/s, rad/s²), the
    /// acceleration already capped to what the thrusters can give
    /// ([`crate::dp::REFERENCE_THRUST_FRACTION`] of the capacity).
    pub limits: &'a [crate::reference::ReferenceDof; 3],
}

/// The desired motion a reference filter outputs, {n}.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Reference {
    /// [m, m, rad]
    pub position: [f64; 3],
    /// [m/s, m/s, rad/s]
    pub velocity: [f64; 3],
    /// [m/s², m/s², rad/s²]
    pub acceleration: [f64; 3],
}

/// A reference filter: setpoint → a smooth desired position, velocity and acceleration.
pub trait ReferenceStage: Send {
    /// Start at rest at `pose` ({n}): at selection, start-up, a mode change and after a long
    /// loss of the position reference.
    fn activate(&mut self, pose: [f64; 3]);
    /// The reference for this cycle. `params` are the stage's declared parameters.
    fn update(&mut self, input: &ReferenceInput<'_>, params: &[f64]) -> Reference;
}

/// A reference filter that can be registered by name.
pub trait ReferencePlugin: ReferenceStage + Sized + 'static {
    /// The name it is selected by (`algorithm.reference_filter`) and its parameters' prefix.
    const NAME: &'static str;
    const DESCRIPTION: &'static str;
    const PARAMS: &'static [StageParam];
    /// Builds the stage for a vessel (may allocate; runs before the loop).
    fn configure(setup: &StageSetup<'_>) -> Self;
}

/// A motion controller that can be registered by name.
pub trait MotionControlPlugin: MotionControlStage + Sized + 'static {
    /// The name it is selected by (`algorithm.motion_controller`) and its parameters' prefix.
    const NAME: &'static str;
    const DESCRIPTION: &'static str;
    const PARAMS: &'static [StageParam];
    /// Builds the stage for a vessel (may allocate; runs before the loop).
    fn configure(setup: &StageSetup<'_>) -> Self;
}

/// An allocator that can be registered by name.
pub trait AllocationPlugin: AllocationStage + Sized + 'static {
    /// The name it is selected by (`algorithm.allocator`) and its parameters' prefix.
    const NAME: &'static str;
    const DESCRIPTION: &'static str;
    const PARAMS: &'static [StageParam];
    /// Builds the stage for a vessel (may allocate; runs before the loop).
    fn configure(setup: &StageSetup<'_>) -> Self;
}

/// Which implementation serves a stage: a built-in one, another process ([`external`]), or
/// registered plug-in number i.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choice<B> {
    Builtin(B),
    External,
    Plugin(usize),
}

/// The choice name of a stage served by another process.
pub const EXTERNAL: &str = "external";

impl Choice<MotionControllerKind> {
    /// Its number in telemetry: the position of its name in
    /// [`Registry::motion_controller_names`].
    pub fn code(&self) -> u32 {
        match self {
            Choice::Builtin(k) => *k as u32,
            Choice::External => MotionControllerKind::ALL.len() as u32,
            Choice::Plugin(i) => (MotionControllerKind::ALL.len() + 1 + i) as u32,
        }
    }
}

impl Choice<AllocatorKind> {
    /// Its number in telemetry: the position of its name in [`Registry::allocator_names`].
    pub fn code(&self) -> u32 {
        match self {
            Choice::Builtin(k) => *k as u32,
            Choice::External => AllocatorKind::ALL.len() as u32,
            Choice::Plugin(i) => (AllocatorKind::ALL.len() + 1 + i) as u32,
        }
    }
}

impl Choice<crate::params::ReferenceFilterKind> {
    /// Its number in telemetry: the position of its name in
    /// [`Registry::reference_filter_names`] (a reference filter is never external).
    pub fn code(&self) -> u32 {
        let builtin = crate::params::ReferenceFilterKind::ALL.len();
        match self {
            Choice::Builtin(k) => *k as u32,
            Choice::External => builtin as u32,
            Choice::Plugin(i) => (builtin + i) as u32,
        }
    }
}

/// The built-in motion controllers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum MotionControllerKind {
    Pid = 0,
}

impl MotionControllerKind {
    pub const ALL: [MotionControllerKind; 1] = [Self::Pid];
    pub fn name(&self) -> &'static str {
        "pid"
    }
}

/// What kind of stage a plug-in serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageKind {
    MotionController,
    Allocator,
    ReferenceFilter,
}

type MakeMotion = fn(&StageSetup<'_>) -> Box<dyn MotionControlStage>;
type MakeAllocation = fn(&StageSetup<'_>) -> Box<dyn AllocationStage>;
type MakeReference = fn(&StageSetup<'_>) -> Box<dyn ReferenceStage>;

/// A registered plug-in.
#[derive(Clone)]
pub struct PluginEntry<M> {
    pub name: &'static str,
    pub description: &'static str,
    pub params: &'static [StageParam],
    /// Index of its first parameter in [`crate::params::ControllerParams::stage_values`].
    pub first_value: usize,
    make: M,
}

impl<M> PluginEntry<M> {
    /// The slice of `values` that holds this plug-in's parameters.
    pub fn values<'a>(&self, values: &'a [f64]) -> &'a [f64] {
        &values[self.first_value..self.first_value + self.params.len()]
    }
}

/// One instance of every registered plug-in, in registration order.
pub struct StageInstances {
    pub motion: Vec<Box<dyn MotionControlStage>>,
    pub allocators: Vec<Box<dyn AllocationStage>>,
    pub reference_filters: Vec<Box<dyn ReferenceStage>>,
}

/// Why a plug-in could not be registered (a programming error, reported at start-up).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RegistryError {
    #[error(
        "stage name `{0}`: use lower-case letters, digits, `-` and `_`, starting with a letter"
    )]
    BadName(String),
    #[error("stage name `{0}` is taken (a built-in stage, a parameter group or another plug-in)")]
    Taken(String),
    #[error("stage `{stage}`: parameter `{param}`: {why}")]
    BadParam {
        stage: String,
        param: String,
        why: String,
    },
    #[error("the stage registry is already in use; install it before building any controller")]
    AlreadyInstalled,
}

/// Every implementation a controller can select, built-in first.
#[derive(Clone)]
pub struct Registry {
    motion: Vec<PluginEntry<MakeMotion>>,
    allocators: Vec<PluginEntry<MakeAllocation>>,
    reference_filters: Vec<PluginEntry<MakeReference>>,
    motion_names: Vec<&'static str>,
    allocator_names: Vec<&'static str>,
    reference_names: Vec<&'static str>,
    value_count: usize,
}

/// Names plug-ins cannot take: the built-in stages and the parameter groups.
const RESERVED: &[&str] = &[
    "pid",
    "qp",
    "power-cone",
    "pseudo-inverse",
    "reference",
    "allocation",
    "thruster",
    "stale",
    "observer",
    "control",
    "setpoint",
    "algorithm",
    "kalman",
    "passive",
    "none",
    EXTERNAL,
];

impl Registry {
    /// The built-in stages only.
    pub fn builtin() -> Self {
        Self {
            motion: Vec::new(),
            allocators: Vec::new(),
            reference_filters: Vec::new(),
            reference_names: crate::params::ReferenceFilterKind::ALL
                .iter()
                .map(|k| k.name())
                .collect(),
            motion_names: MotionControllerKind::ALL
                .iter()
                .map(|k| k.name())
                .chain([EXTERNAL])
                .collect(),
            allocator_names: AllocatorKind::ALL
                .iter()
                .map(|k| k.name())
                .chain([EXTERNAL])
                .collect(),
            value_count: 0,
        }
    }

    /// Registers motion controller `P`.
    pub fn add_motion_controller<P: MotionControlPlugin>(&mut self) -> Result<(), RegistryError> {
        self.check(P::NAME, P::PARAMS)?;
        self.motion.push(PluginEntry {
            name: P::NAME,
            description: P::DESCRIPTION,
            params: P::PARAMS,
            first_value: self.value_count,
            make: |s| Box::new(P::configure(s)),
        });
        self.motion_names.push(P::NAME);
        self.value_count += P::PARAMS.len();
        Ok(())
    }

    /// Registers allocator `P`.
    pub fn add_allocator<P: AllocationPlugin>(&mut self) -> Result<(), RegistryError> {
        self.check(P::NAME, P::PARAMS)?;
        self.allocators.push(PluginEntry {
            name: P::NAME,
            description: P::DESCRIPTION,
            params: P::PARAMS,
            first_value: self.value_count,
            make: |s| Box::new(P::configure(s)),
        });
        self.allocator_names.push(P::NAME);
        self.value_count += P::PARAMS.len();
        Ok(())
    }

    /// Registers reference filter `P`.
    pub fn add_reference_filter<P: ReferencePlugin>(&mut self) -> Result<(), RegistryError> {
        self.check(P::NAME, P::PARAMS)?;
        self.reference_filters.push(PluginEntry {
            name: P::NAME,
            description: P::DESCRIPTION,
            params: P::PARAMS,
            first_value: self.value_count,
            make: |s| Box::new(P::configure(s)),
        });
        self.reference_names.push(P::NAME);
        self.value_count += P::PARAMS.len();
        Ok(())
    }

    fn check(&self, name: &str, params: &[StageParam]) -> Result<(), RegistryError> {
        let ok_char =
            |c: char| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_';
        if !name.starts_with(|c: char| c.is_ascii_lowercase()) || !name.chars().all(ok_char) {
            return Err(RegistryError::BadName(name.into()));
        }
        if RESERVED.contains(&name)
            || self.motion_names.contains(&name)
            || self.allocator_names.contains(&name)
            || self.reference_names.contains(&name)
        {
            return Err(RegistryError::Taken(name.into()));
        }
        for (i, p) in params.iter().enumerate() {
            let bad = |why: &str| RegistryError::BadParam {
                stage: name.into(),
                param: p.name.into(),
                why: why.into(),
            };
            if p.name.is_empty() || p.name.contains('.') || !p.name.chars().all(ok_char) {
                return Err(bad("use lower-case letters, digits, `-` and `_`"));
            }
            if params[..i].iter().any(|q| q.name == p.name) {
                return Err(bad("declared twice"));
            }
            if !(p.min.is_finite() && p.max.is_finite() && p.min <= p.max) {
                return Err(bad("the range must be finite, min ≤ max"));
            }
            if !(p.default >= p.min && p.default <= p.max) {
                return Err(bad("the default must lie within the range"));
            }
            if p.unit.is_empty() {
                return Err(bad("declare a unit (`-` for none)"));
            }
        }
        Ok(())
    }

    /// Names selectable as `algorithm.motion_controller`: built-in, `external`, plug-ins.
    pub fn motion_controller_names(&self) -> &[&'static str] {
        &self.motion_names
    }

    /// Names selectable as `algorithm.allocator`, built-in first.
    pub fn allocator_names(&self) -> &[&'static str] {
        &self.allocator_names
    }

    /// Names selectable as `algorithm.reference_filter`, built-in first.
    pub fn reference_filter_names(&self) -> &[&'static str] {
        &self.reference_names
    }

    pub fn reference_filters(&self) -> &[PluginEntry<MakeReference>] {
        &self.reference_filters
    }

    /// The name of a reference-filter choice.
    pub fn reference_filter_name(
        &self,
        c: Choice<crate::params::ReferenceFilterKind>,
    ) -> &'static str {
        match c {
            Choice::Builtin(k) => k.name(),
            Choice::External => EXTERNAL,
            Choice::Plugin(i) => self.reference_filters[i].name,
        }
    }

    pub fn motion_controllers(&self) -> &[PluginEntry<MakeMotion>] {
        &self.motion
    }

    pub fn allocators(&self) -> &[PluginEntry<MakeAllocation>] {
        &self.allocators
    }

    /// Number of plug-in parameter values ([`crate::params::ControllerParams::stage_values`]).
    pub fn value_count(&self) -> usize {
        self.value_count
    }

    /// Every plug-in parameter with its stage: (kind, plug-in index, stage name, declaration),
    /// in value order.
    pub fn params(
        &self,
    ) -> impl Iterator<Item = (StageKind, usize, &'static str, &'static StageParam)> + '_ {
        let m = self.motion.iter().enumerate().flat_map(|(i, e)| {
            e.params
                .iter()
                .map(move |p| (StageKind::MotionController, i, e.name, p))
        });
        let a = self.allocators.iter().enumerate().flat_map(|(i, e)| {
            e.params
                .iter()
                .map(move |p| (StageKind::Allocator, i, e.name, p))
        });
        let r = self
            .reference_filters
            .iter()
            .enumerate()
            .flat_map(|(i, e)| {
                e.params
                    .iter()
                    .map(move |p| (StageKind::ReferenceFilter, i, e.name, p))
            });
        m.chain(a).chain(r)
    }

    /// One instance of every plug-in motion controller and allocator, for a vessel.
    pub fn instantiate(&self, setup: &StageSetup<'_>) -> StageInstances {
        StageInstances {
            motion: self.motion.iter().map(|e| (e.make)(setup)).collect(),
            allocators: self.allocators.iter().map(|e| (e.make)(setup)).collect(),
            reference_filters: self
                .reference_filters
                .iter()
                .map(|e| (e.make)(setup))
                .collect(),
        }
    }

    /// The name of a motion-controller choice.
    pub fn motion_controller_name(&self, c: Choice<MotionControllerKind>) -> &'static str {
        match c {
            Choice::Builtin(k) => k.name(),
            Choice::External => EXTERNAL,
            Choice::Plugin(i) => self.motion[i].name,
        }
    }

    /// The name of an allocator choice.
    pub fn allocator_name(&self, c: Choice<AllocatorKind>) -> &'static str {
        match c {
            Choice::Builtin(k) => k.name(),
            Choice::External => EXTERNAL,
            Choice::Plugin(i) => self.allocators[i].name,
        }
    }
}

static REGISTRY: OnceLock<Registry> = OnceLock::new();

/// Makes `registry` the one every controller of this process uses. Call it once, first thing in
/// `main`, before any parameter table or controller is built.
pub fn install(registry: Registry) -> Result<(), RegistryError> {
    REGISTRY
        .set(registry)
        .map_err(|_| RegistryError::AlreadyInstalled)
}

/// The installed registry (the built-in stages if none was installed).
pub fn registry() -> &'static Registry {
    REGISTRY.get_or_init(Registry::builtin)
}
