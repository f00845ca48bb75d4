//! The PLC link: each cycle, full-scale `ThrustCommand` → model-scale thrust (÷ γλ³) → rpm
//! through each thruster's calibration, azimuth in 0.01°, clamped and rate-limited with
//! Froude-scaled limits; heartbeat every cycle; one FC16 write of the command block and one FC3
//! read of the feedback block; feedback → `ThrusterFeedback` at full scale. A failed
//! transaction closes the connection, raises "PLC link lost" and retries. Enable and fault
//! reset come only from the operator (see [`OperatorState`]).

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use shared_types::config::Thruster;
use shared_types::froude::{FroudeScale, Quantity};
use shared_types::{feedback_flags, ThrustCommand, ThrusterFeedback, MAX_THRUSTERS};

use super::follow::{self, DriveSample, FollowConfig, FollowMonitor};
use super::map::{self, control, status, Calibration, RegisterMap, COMMAND_LEN, FEEDBACK_LEN};
use super::modbus::{ModbusClient, ModbusError};

/// Shared between the operator service and the PLC thread: plain atomics, no locks.
///
/// Safety semantics: `enable` is set only by the operator's `enable` and cleared by `disable`,
/// by any watchdog trip or emergency stop the PLC reports, and by a loss of the PLC link —
/// so a `reset` alone never restarts thrusters, and after any trip a fresh `enable` is needed.
#[derive(Debug, Default)]
pub struct OperatorState {
    pub enable: AtomicBool,
    pub reset_requested: AtomicBool,
    pub link_up: AtomicBool,
    pub plc_status: AtomicU32,
    /// Why the enable request was last dropped (a [`DropReason`] as u32; 0 = never).
    pub dropped: AtomicU32,
    /// Feedback cycles completed (the operator service waits for the next one).
    pub feedback_cycles: std::sync::atomic::AtomicU64,
    /// Thrusters whose drives do not follow their commands (bit i = thruster i, from 0), until
    /// a reset.
    pub follow_failed: AtomicU32,
}

/// Why the gateway dropped the operator's enable request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum DropReason {
    WatchdogTripped = 1,
    EmergencyStop = 2,
    LinkLost = 3,
    Stopping = 4,
    InconsistentStatus = 5,
}

impl DropReason {
    pub fn from_raw(raw: u32) -> Option<Self> {
        [
            Self::WatchdogTripped,
            Self::EmergencyStop,
            Self::LinkLost,
            Self::Stopping,
            Self::InconsistentStatus,
        ]
        .into_iter()
        .find(|r| *r as u32 == raw)
    }

    pub fn text(&self) -> &'static str {
        match self {
            Self::WatchdogTripped => "enable was dropped: the PLC watchdog tripped",
            Self::EmergencyStop => "enable was dropped: the emergency stop went active",
            Self::LinkLost => "enable was dropped: the PLC link was lost",
            Self::Stopping => "enable was dropped: the gateway is stopping",
            Self::InconsistentStatus => {
                "enable was dropped: the PLC's status bits contradict each other"
            }
        }
    }
}

impl OperatorState {
    /// Clears the enable request (if set) and remembers why.
    pub fn drop_enable(&self, why: DropReason) {
        if self.enable.swap(false, Ordering::SeqCst) {
            self.dropped.store(why as u32, Ordering::SeqCst);
        }
    }

    /// Why `enable` cannot be accepted now, if it cannot.
    pub fn enable_refusal(&self) -> Option<&'static str> {
        let st = self.plc_status.load(Ordering::SeqCst) as u16;
        if !self.link_up.load(Ordering::SeqCst) {
            Some("refused: the PLC link is lost (check the PLC and the network; the gateway reconnects by itself)")
        } else if st & status::ESTOP != 0 {
            Some("refused: the emergency stop is active on the PLC")
        } else if st & status::WATCHDOG_TRIPPED != 0 {
            Some("refused: the PLC watchdog is tripped — run `holdfast thrusters reset` first")
        } else {
            None
        }
    }
}

#[derive(Debug, Clone)]
pub struct PlcSettings {
    pub host: String,
    pub port: u16,
    pub unit: u8,
    pub timeout: Duration,
    pub map: RegisterMap,
    pub calibration: Vec<Calibration>,
    pub model_water_density: f64,
    /// A command older than this (wall) is replaced by zero rpm.
    pub command_timeout: Duration,
    /// When a drive that does not follow its command is reported failed.
    pub follow: FollowConfig,
}

/// The cycle's logic without sockets (so it can be tested and benchmarked alone).
pub struct PlcScaling {
    scale: FroudeScale,
    thrusters: Vec<Thruster>,
    calibration: Vec<Calibration>,
    density: f64,
    /// Last sent model thrust (N) and azimuth (rad), for rate limits.
    thrust_model: [f64; MAX_THRUSTERS],
    azimuth: [f64; MAX_THRUSTERS],
}

/// A vessel and calibration the PLC map cannot drive.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlcScalingError {
    #[error("the default PLC map has 4 thrusters, the vessel has {0}")]
    TooManyThrusters(usize),
    #[error("{calibrations} thruster calibrations for {thrusters} thrusters")]
    CalibrationCount {
        calibrations: usize,
        thrusters: usize,
    },
}

impl PlcScaling {
    pub fn new(
        scale: FroudeScale,
        thrusters: &[Thruster],
        calibration: Vec<Calibration>,
        density: f64,
    ) -> Result<Self, PlcScalingError> {
        if thrusters.len() > 4 {
            return Err(PlcScalingError::TooManyThrusters(thrusters.len()));
        }
        if calibration.len() != thrusters.len() {
            return Err(PlcScalingError::CalibrationCount {
                calibrations: calibration.len(),
                thrusters: thrusters.len(),
            });
        }
        let mut azimuth = [0.0; MAX_THRUSTERS];
        for (a, t) in azimuth.iter_mut().zip(thrusters) {
            *a = t.fixed_azimuth_rad;
        }
        Ok(Self {
            scale,
            thrusters: thrusters.to_vec(),
            calibration,
            density,
            thrust_model: [0.0; MAX_THRUSTERS],
            azimuth,
        })
    }

    /// Registers of the command block for `cmd` (None = no usable command: zero rpm) after a
    /// cycle of `dt_wall_s`. Returns the block and whether anything was clamped.
    pub fn command_block(
        &mut self,
        cmd: Option<&ThrustCommand>,
        heartbeat: u16,
        control_word: u16,
        dt_wall_s: f64,
    ) -> ([u16; COMMAND_LEN as usize], bool) {
        let mut block = [0u16; COMMAND_LEN as usize];
        block[0] = heartbeat;
        block[1] = control_word;
        let mut clamped = false;
        if control_word & control::SYS_ENABLE == 0 {
            // Disabled: zero rpm, at once (the rate limit is for running thrusters), azimuths
            // held where they are.
            self.thrust_model = [0.0; MAX_THRUSTERS];
            for i in 0..self.thrusters.len() {
                block[2 + 2 * i] = map::encode_rpm(0.0);
                block[3 + 2 * i] = map::encode_azimuth(self.azimuth[i]);
            }
            return (block, false);
        }
        let force = self.scale.factor(Quantity::Force);
        // Full-scale rates become model rates: thrust rate scales as force / time, slew as an
        // angular velocity.
        let rate_factor = force / self.scale.factor(Quantity::Time);
        let slew_factor = self.scale.factor(Quantity::AngularVelocity);
        for (i, t) in self.thrusters.iter().enumerate() {
            let (want_full, want_az) = match cmd {
                Some(c) => (
                    c.thrust_n[i].clamp(-t.max_astern_thrust_n, t.max_thrust_n),
                    if t.is_rotatable() {
                        c.azimuth_rad[i]
                    } else {
                        t.fixed_azimuth_rad
                    },
                ),
                None => (0.0, self.azimuth[i]),
            };
            if let Some(c) = cmd {
                clamped |= want_full != c.thrust_n[i];
            }
            let max_step = t.thrust_rate_n_per_s / rate_factor * dt_wall_s;
            let want_model = want_full / force;
            let step = (want_model - self.thrust_model[i]).clamp(-max_step, max_step);
            self.thrust_model[i] += step;
            if t.is_rotatable() {
                let max_turn = t.slew_rate_rad_per_s / slew_factor * dt_wall_s;
                let turn = shared_types::frames::angle_difference(want_az, self.azimuth[i])
                    .clamp(-max_turn, max_turn);
                self.azimuth[i] = shared_types::frames::wrap_to_pi(self.azimuth[i] + turn);
            }
            let rpm = self.calibration[i].rpm_for_thrust(self.thrust_model[i], self.density);
            clamped |= rpm.abs() >= self.calibration[i].max_rpm;
            block[2 + 2 * i] = map::encode_rpm(rpm);
            block[3 + 2 * i] = map::encode_azimuth(self.azimuth[i]);
        }
        (block, clamped)
    }

    /// Each thruster's commanded and fed-back shaft speed and azimuth (model scale), for the
    /// follow monitor.
    pub fn drive_samples(&self, fb: &[u16], commanded: &[u16]) -> [DriveSample; 4] {
        let mut out = [DriveSample {
            commanded_rpm: 0.0,
            rpm: 0.0,
            max_rpm: 1.0,
            azimuth_rad: None,
        }; 4];
        for (i, t) in self.thrusters.iter().enumerate().take(4) {
            let at = map::feedback::FIRST_THRUSTER + 2 * i;
            out[i] = DriveSample {
                commanded_rpm: map::decode_rpm(commanded[2 + 2 * i]),
                rpm: map::decode_rpm(fb[at]),
                max_rpm: self.calibration[i].max_rpm,
                azimuth_rad: t.is_rotatable().then(|| {
                    (
                        map::decode_azimuth(commanded[3 + 2 * i]),
                        map::decode_azimuth(fb[at + 1]),
                    )
                }),
            };
        }
        out
    }

    /// Full-scale feedback from the feedback block.
    pub fn feedback(&self, fb: &[u16], commanded: &[u16]) -> ThrusterFeedback {
        let force = self.scale.factor(Quantity::Force);
        let rpm_factor = self.scale.factor(Quantity::Rpm);
        let mut out = ThrusterFeedback {
            thruster_count: self.thrusters.len() as u32,
            ..Default::default()
        };
        let st = fb[map::feedback::STATUS];
        if st & status::SYS_ENABLED != 0 {
            out.flags |= feedback_flags::ENABLED;
        }
        if st & status::WATCHDOG_TRIPPED != 0 {
            out.flags |= feedback_flags::WATCHDOG_TRIPPED;
        }
        if st & status::CMD_CLAMPED != 0 {
            out.flags |= feedback_flags::CLAMPED;
        }
        for i in 0..self.thrusters.len() {
            let rpm_model = map::decode_rpm(fb[map::feedback::FIRST_THRUSTER + 2 * i]);
            out.rpm[i] = rpm_model * rpm_factor;
            out.thrust_n[i] = self.calibration[i].thrust_for_rpm(rpm_model, self.density) * force;
            out.azimuth_rad[i] = map::decode_azimuth(fb[map::feedback::FIRST_THRUSTER + 2 * i + 1]);
            let crpm = map::decode_rpm(commanded[2 + 2 * i]);
            out.commanded_thrust_n[i] =
                self.calibration[i].thrust_for_rpm(crpm, self.density) * force;
            out.commanded_azimuth_rad[i] = map::decode_azimuth(commanded[3 + 2 * i]);
        }
        out
    }
}

/// Connects off the write path: a thread of its own resolves the PLC's name and opens the TCP
/// connection when asked, and hands the client back, so a PLC cycle never waits on DNS or a
/// handshake (a hung connect would stop the heartbeat of a link that is merely slow).
struct Connector {
    requests: Option<mpsc::Sender<()>>,
    results: mpsc::Receiver<Result<ModbusClient, ModbusError>>,
    pending: bool,
}

impl Connector {
    fn start(s: &PlcSettings) -> Self {
        let (request_tx, request_rx) = mpsc::channel::<()>();
        let (result_tx, results) = mpsc::channel();
        let (host, port, unit, timeout) = (s.host.clone(), s.port, s.unit, s.timeout);
        let spawned = std::thread::Builder::new()
            .name("plc-connect".into())
            .spawn(move || {
                while request_rx.recv().is_ok() {
                    let r = ModbusClient::connect(&host, port, unit, timeout);
                    if result_tx.send(r).is_err() {
                        break;
                    }
                }
            });
        Self {
            // Without the thread (the OS refused one) the link connects inline.
            requests: spawned.ok().map(|_| request_tx),
            results,
            pending: false,
        }
    }
}

/// How long the gateway holds FAULT_RESET: longer than any PLC scan, so the PLC sees the edge
/// whatever the write rate (a single 10 ms write at a 100 Hz command rate can fall between two
/// 10 ms scans, and the reset is lost).
pub const RESET_PULSE: Duration = Duration::from_millis(100);

/// Why a PLC cycle wrote nothing. Cheap to clone (the loop reports it without allocating).
#[derive(Debug, Clone, thiserror::Error)]
pub enum PlcLinkError {
    /// No connection yet: one is being opened (or the next attempt is due in a second).
    #[error("PLC link: connecting to {0}")]
    Connecting(Arc<str>),
    #[error("PLC link lost: {0}")]
    Lost(Arc<ModbusError>),
}

/// The link's state between cycles.
pub struct PlcLink {
    settings: PlcSettings,
    /// `host:port`, for [`PlcLinkError::Connecting`].
    address: Arc<str>,
    connector: Connector,
    client: Option<ModbusClient>,
    next_connect: Instant,
    heartbeat: u16,
    /// While set and in the future, FAULT_RESET is written.
    reset_until: Option<Instant>,
    follow: FollowMonitor,
    pub transactions: u64,
    pub failures: u64,
    pub last_error: Option<PlcLinkError>,
}

impl PlcLink {
    pub fn new(settings: PlcSettings) -> Self {
        Self {
            follow: FollowMonitor::new(settings.follow),
            connector: Connector::start(&settings),
            address: format!("{}:{}", settings.host, settings.port).into(),
            settings,
            client: None,
            next_connect: Instant::now(),
            heartbeat: 0,
            reset_until: None,
            transactions: 0,
            failures: 0,
            last_error: None,
        }
    }

    /// One cycle: write the command block, read the feedback block. Err means the link is
    /// down for this cycle (already closed; a reconnect is tried after a second).
    pub fn cycle(
        &mut self,
        scaling: &mut PlcScaling,
        cmd: Option<&ThrustCommand>,
        op: &OperatorState,
        dt_wall_s: f64,
    ) -> Result<ThrusterFeedback, PlcLinkError> {
        self.heartbeat = self.heartbeat.wrapping_add(1);
        let mut word = 0u16;
        if op.enable.load(Ordering::SeqCst) {
            word |= control::SYS_ENABLE;
            for i in 0..scaling.thrusters.len() {
                word |= control::thruster_enable(i);
            }
        }
        // A reset is a rising edge: the bit held for RESET_PULSE, then a cycle without it. A
        // request during a pulse waits for the next.
        let now = Instant::now();
        if self.reset_until.is_none() && op.reset_requested.swap(false, Ordering::SeqCst) {
            self.reset_until = Some(now + RESET_PULSE);
            // A reset clears the thrusters' faults: each is judged afresh.
            self.follow.reset();
        }
        match self.reset_until {
            Some(until) if now < until => word |= control::FAULT_RESET,
            Some(_) => self.reset_until = None,
            None => {}
        }
        let (block, clamped) = scaling.command_block(cmd, self.heartbeat, word, dt_wall_s);
        if self.client.is_none() {
            self.poll_connection()?;
        }
        let client = self.client.as_mut().expect("connected above");
        let mut fb = [0u16; FEEDBACK_LEN as usize];
        let result = client
            .write_multiple(self.settings.map.command_start, &block)
            .map(|_| shared_types::time::monotonic_ns())
            .and_then(|written_ns| {
                client
                    .read_holding_into(self.settings.map.feedback_start, &mut fb)
                    .map(|_| (written_ns, fb))
            });
        match result {
            Ok((written_ns, fb)) => {
                self.transactions += 1;
                let st = fb[map::feedback::STATUS];
                let inconsistent = follow::status_inconsistent(st, scaling.thrusters.len());
                if inconsistent {
                    op.drop_enable(DropReason::InconsistentStatus);
                } else if st & status::ESTOP != 0 {
                    op.drop_enable(DropReason::EmergencyStop);
                } else if st & status::WATCHDOG_TRIPPED != 0 {
                    op.drop_enable(DropReason::WatchdogTripped);
                }
                op.link_up.store(true, Ordering::SeqCst);
                op.plc_status.store(st as u32, Ordering::SeqCst);
                op.feedback_cycles.fetch_add(1, Ordering::SeqCst);
                let mut f = scaling.feedback(&fb, &block);
                f.written_ns = written_ns;
                if clamped {
                    f.flags |= feedback_flags::CLAMPED;
                }
                if inconsistent {
                    f.flags |= feedback_flags::PLC_STATUS_INCONSISTENT;
                }
                let failed = self.follow.cycle(
                    &scaling.drive_samples(&fb, &block)[..scaling.thrusters.len().min(4)],
                    st & status::SYS_ENABLED != 0 && !inconsistent,
                    st & status::CMD_CLAMPED != 0,
                    dt_wall_s,
                );
                for i in (0..scaling.thrusters.len()).filter(|i| failed & (1 << i) != 0) {
                    f.flags |= feedback_flags::THRUSTER_FAULT | feedback_flags::thruster_fault(i);
                }
                op.follow_failed.store(failed, Ordering::SeqCst);
                Ok(f)
            }
            Err(e) => Err(self.fail(e)),
        }
    }

    /// The orderly stop: zero rpm and every enable bit cleared on the PLC, confirmed by a
    /// successful write (up to `attempts` cycles, reconnecting if needed).
    pub fn stop(
        &mut self,
        scaling: &mut PlcScaling,
        op: &OperatorState,
        attempts: u32,
        dt_wall_s: f64,
    ) -> Result<(), PlcLinkError> {
        op.drop_enable(DropReason::Stopping);
        let mut last = PlcLinkError::Connecting(self.address.clone());
        for _ in 0..attempts {
            // The stop may wait for a connection (no loop runs any more).
            if self.client.is_none() {
                if let Err(e) = self.connect_now() {
                    last = e;
                    continue;
                }
            }
            match self.cycle(scaling, None, op, dt_wall_s) {
                Ok(_) => return Ok(()),
                Err(e) => last = e,
            }
        }
        Err(last)
    }

    /// Takes a connection the connector made, or asks it for one when a reconnect is due.
    /// Err while there is none yet (the cycle then writes nothing).
    fn poll_connection(&mut self) -> Result<(), PlcLinkError> {
        let waiting = || {
            self.last_error
                .clone()
                .unwrap_or_else(|| PlcLinkError::Connecting(self.address.clone()))
        };
        let Some(requests) = &self.connector.requests else {
            // No connector thread: connect inline.
            if Instant::now() < self.next_connect {
                return Err(waiting());
            }
            return self.connect_now();
        };
        if self.connector.pending {
            return match self.connector.results.try_recv() {
                Ok(r) => {
                    self.connector.pending = false;
                    match r {
                        Ok(c) => {
                            self.client = Some(c);
                            Ok(())
                        }
                        Err(e) => Err(self.fail(e)),
                    }
                }
                Err(_) => Err(waiting()),
            };
        }
        if Instant::now() >= self.next_connect && requests.send(()).is_ok() {
            self.connector.pending = true;
        }
        Err(waiting())
    }

    /// Connects in the caller's thread (the orderly stop, which may wait).
    fn connect_now(&mut self) -> Result<(), PlcLinkError> {
        match ModbusClient::connect(
            &self.settings.host,
            self.settings.port,
            self.settings.unit,
            self.settings.timeout,
        ) {
            Ok(c) => {
                self.client = Some(c);
                Ok(())
            }
            Err(e) => Err(self.fail(e)),
        }
    }

    fn fail(&mut self, e: ModbusError) -> PlcLinkError {
        self.failures += 1;
        self.client = None;
        self.next_connect = Instant::now() + Duration::from_secs(1);
        let e = PlcLinkError::Lost(Arc::new(e));
        self.last_error = Some(e.clone());
        e
    }

    pub fn heartbeat(&self) -> u16 {
        self.heartbeat
    }

    pub fn command_timeout(&self) -> Duration {
        self.settings.command_timeout
    }
}

/// Shared handle to the operator state.
pub type SharedOperator = Arc<OperatorState>;
