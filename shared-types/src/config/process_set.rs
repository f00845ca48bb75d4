//! Process-set files (`config/sets/*.toml`): which processes a set runs, and for each its core,
//! real-time priority and loop rate.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{load_toml, parse_toml, Checker, ConfigError};

/// The programs a set can start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Program {
    Controller,
    PlantSim,
    HwGateway,
    /// Records every topic; started only when the set is run with `--record DIR`.
    Recorder,
    /// A stage served by another program (`command`, any executable with its arguments):
    /// started with the set, stopped with it; the controller selects it as `external`.
    External,
}

impl Program {
    /// The name used on the command line (`holdfast proc <name>`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Program::Controller => "controller",
            Program::PlantSim => "plant-sim",
            Program::HwGateway => "hw-gateway",
            Program::Recorder => "recorder",
            Program::External => "external",
        }
    }
}

/// What starts a loop's cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Trigger {
    /// Every period of the wall clock, on an absolute grid.
    #[default]
    Clock,
    /// The arrival of the loop's input (the controller: a state one step h newer than the last
    /// it ran on), with a backup deadline 1.5 periods after the last input that runs the cycle
    /// anyway, then every period until an input comes (the controller's stale-state policy
    /// then acts at its usual pace).
    State,
}

impl Trigger {
    pub fn name(self) -> &'static str {
        match self {
            Trigger::Clock => "clock",
            Trigger::State => "state",
        }
    }
}

/// Loop rates above this are refused: nothing in a DP set needs more, and a typo (70000 for
/// 70) would otherwise spin a core.
pub const MAX_RATE_HZ: f64 = 10_000.0;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessConfig {
    /// Unique within the set; used in logs, node names and the launcher's reports.
    pub name: String,
    pub program: Program,
    /// Wall-clock loop rate (Hz). In the basin this is √λ / h for a full-scale step h. Not
    /// for an external stage (the controller's cycle paces it).
    #[serde(default = "no_rate")]
    pub rate_hz: f64,
    /// An external stage's program and arguments, run in the set file's folder with the set's
    /// iceoryx2 prefix in `HOLDFAST_IPC_PREFIX` (only with `program = "external"`).
    #[serde(default)]
    pub command: Vec<String>,
    /// CPU core to pin the process to; none = let the OS choose.
    pub core: Option<usize>,
    /// SCHED_FIFO priority 1..=99; none = SCHED_OTHER.
    pub priority: Option<i32>,
    /// Sleep until this many µs before each deadline, then spin (0 = pure sleep). With
    /// `trigger = "state"`: poll for the state, without sleeping, from this many µs before it
    /// is due to as many after (a woken thread starts its cycle ~100 µs late on a VM).
    #[serde(default)]
    pub spin_margin_us: u64,
    /// mlockall(MCL_CURRENT | MCL_FUTURE) at start-up.
    #[serde(default = "yes")]
    pub lock_memory: bool,
    /// Hold /dev/cpu_dma_latency at 0 while running.
    #[serde(default)]
    pub cpu_dma_latency: bool,
    /// What starts a cycle: `clock` (default) or `state` (controllers only).
    #[serde(default)]
    pub trigger: Trigger,
    /// Extra command-line arguments for the program.
    #[serde(default)]
    pub args: Vec<String>,
}

fn yes() -> bool {
    true
}

/// `rate_hz` not given (only an external stage may leave it out).
fn no_rate() -> f64 {
    f64::NAN
}

/// The controller's step h (vessel s) when its `--step-s` is not given.
pub const DEFAULT_CONTROLLER_STEP_S: f64 = 0.1;

impl ProcessConfig {
    /// The value after `flag` in the process's `args`, if given.
    pub fn arg(&self, flag: &str) -> Option<&str> {
        let k = self.args.iter().position(|a| a == flag)?;
        self.args.get(k + 1).map(String::as_str)
    }

    /// A controller's step h (vessel s): its `--step-s`, else the default.
    pub fn controller_step_s(&self) -> f64 {
        self.arg("--step-s")
            .and_then(|v| v.parse().ok())
            .unwrap_or(DEFAULT_CONTROLLER_STEP_S)
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProcessSetFile {
    name: String,
    /// Vessel file, relative to the set file.
    vessel: PathBuf,
    /// Controller parameter file, relative to the set file (given to controller processes).
    controller_params: Option<PathBuf>,
    /// Plant file, relative to the set file (given to plant-sim processes, and to controllers
    /// for the BEM database their estimator reads M = M_RB + A(0) from).
    plant_config: Option<PathBuf>,
    /// Environment file, relative to the set file (given to plant-sim processes).
    environment: Option<PathBuf>,
    /// Gateway file, relative to the set file (given to hw-gateway processes).
    gateway_config: Option<PathBuf>,
    #[serde(rename = "process")]
    processes: Vec<ProcessConfig>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ProcessSetConfig {
    pub name: String,
    pub source: PathBuf,
    /// Resolved vessel file path.
    pub vessel: PathBuf,
    /// Resolved controller parameter file path, if any.
    pub controller_params: Option<PathBuf>,
    pub plant_config: Option<PathBuf>,
    pub environment: Option<PathBuf>,
    pub gateway_config: Option<PathBuf>,
    pub processes: Vec<ProcessConfig>,
}

impl ProcessSetConfig {
    pub fn load(file: &Path) -> Result<Self, ConfigError> {
        Self::validate(file, load_toml(file)?)
    }

    pub fn parse(file: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::validate(file, parse_toml(file, text)?)
    }

    fn validate(file: &Path, raw: ProcessSetFile) -> Result<Self, ConfigError> {
        let c = Checker { file };
        if raw.processes.is_empty() {
            return Err(c.err("process", "at least one [[process]] is required"));
        }
        for (i, p) in raw.processes.iter().enumerate() {
            let key = |k: &str| format!("process[{i}].{k}");
            if p.name.is_empty()
                || !p
                    .name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
            {
                return Err(c.err(
                    key("name"),
                    format!(
                        "must be non-empty letters, digits, '-' or '_', got `{}`",
                        p.name
                    ),
                ));
            }
            if let Some(j) = raw.processes[..i].iter().position(|o| o.name == p.name) {
                return Err(c.err(
                    key("name"),
                    format!("duplicate process name `{}` (also process[{j}])", p.name),
                ));
            }
            if p.program == Program::External {
                if p.command.is_empty() {
                    return Err(c.err(
                        key("command"),
                        "an external stage needs its program: command = [\"python3\", \"my_stage.py\"]",
                    ));
                }
                let not_for_external = [
                    ("rate_hz", !p.rate_hz.is_nan()),
                    ("core", p.core.is_some()),
                    ("priority", p.priority.is_some()),
                    ("args", !p.args.is_empty()),
                    ("spin_margin_us", p.spin_margin_us != 0),
                    ("cpu_dma_latency", p.cpu_dma_latency),
                ];
                if let Some((k, _)) = not_for_external.iter().find(|(_, set)| *set) {
                    return Err(c.err(
                        key(k),
                        "not for an external stage: Holdfast starts and stops it, the controller's cycle paces it (arguments go in `command`)",
                    ));
                }
                continue;
            }
            if !p.command.is_empty() {
                return Err(c.err(
                    key("command"),
                    format!(
                        "only an external stage has a command; `{}` is started by Holdfast",
                        p.program.as_str()
                    ),
                ));
            }
            if p.rate_hz.is_nan() {
                return Err(c.err(key("rate_hz"), "missing field `rate_hz`"));
            }
            c.in_range(key("rate_hz"), p.rate_hz, 1e-3, MAX_RATE_HZ)?;
            if let Some(prio) = p.priority {
                if !(1..=99).contains(&prio) {
                    return Err(c.err(
                        key("priority"),
                        format!("SCHED_FIFO priority must be 1..=99, got {prio}"),
                    ));
                }
            }
            if p.trigger == Trigger::State && p.program != Program::Controller {
                return Err(c.err(
                    key("trigger"),
                    format!(
                        "only a controller's cycles can start on its input; `{}` runs on the clock",
                        p.program.as_str()
                    ),
                ));
            }
            if p.program == Program::Recorder {
                // It writes to disk: it must not take a real-time priority or a core from the
                // loops that must not wait.
                if p.priority.is_some() {
                    return Err(c.err(
                        key("priority"),
                        "the recorder is not a real-time loop: no SCHED_FIFO priority",
                    ));
                }
                if p.core.is_some() {
                    return Err(c.err(
                        key("core"),
                        "the recorder is not a real-time loop: do not pin it to a core",
                    ));
                }
                if p.lock_memory {
                    return Err(c.err(
                        key("lock_memory"),
                        "the recorder is not a real-time loop: set lock_memory = false",
                    ));
                }
            }
            let period_us = 1e6 / p.rate_hz;
            if p.spin_margin_us as f64 >= period_us {
                return Err(c.err(
                    key("spin_margin_us"),
                    format!(
                        "must be shorter than the period ({period_us:.0} µs), got {}",
                        p.spin_margin_us
                    ),
                ));
            }
        }
        if raw.plant_config.is_none()
            && raw.processes.iter().any(|p| p.program == Program::PlantSim)
        {
            return Err(c.err("plant_config", "a set with a plant-sim process needs plant_config (e.g. \"../plant/shuttle_tanker.toml\")"));
        }
        if raw.plant_config.is_none()
            && raw
                .processes
                .iter()
                .any(|p| p.program == Program::Controller)
        {
            return Err(c.err("plant_config", "a set with a controller needs plant_config: its state estimator reads the vessel's low-frequency inertia from the BEM database named there (e.g. \"../plant/shuttle_tanker.toml\")"));
        }
        if raw.gateway_config.is_none()
            && raw
                .processes
                .iter()
                .any(|p| p.program == Program::HwGateway)
        {
            return Err(c.err("gateway_config", "a set with an hw-gateway process needs gateway_config (e.g. \"../gateway/basin.toml\")"));
        }
        let base = file.parent().unwrap_or(Path::new("."));
        Ok(Self {
            name: raw.name,
            source: file.to_path_buf(),
            vessel: base.join(raw.vessel),
            controller_params: raw.controller_params.map(|p| base.join(p)),
            plant_config: raw.plant_config.map(|p| base.join(p)),
            environment: raw.environment.map(|p| base.join(p)),
            gateway_config: raw.gateway_config.map(|p| base.join(p)),
            processes: raw.processes,
        })
    }
}
