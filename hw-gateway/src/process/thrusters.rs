//! The gateway's thruster loop: `THRUST_COMMAND` → PLC registers (Modbus/TCP) → full-scale
//! `THRUSTER_FEEDBACK`. The registers are written when a command arrives (the loop is triggered
//! by its input); while commands stay away the loop keeps the PLC rate, so the heartbeat goes
//! on and a stopped controller becomes zero rpm, and a stopped gateway trips the PLC watchdog.
//! Connecting happens in the link's own connector, never in this loop.

use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

use fixed_rate::{Flow, Task, Tick};
use shared_types::config::VesselConfig;
use shared_types::froude::FroudeScale;
use shared_types::ipc::{self, TopicPublisher, TopicSubscriber, THRUSTER_FEEDBACK, THRUST_COMMAND};
use shared_types::time::{age_s, monotonic_ns, ChangeWatch};
use shared_types::{feedback_flags, ThrustCommand, ThrusterFeedback};

use crate::config::GatewayConfig;
use crate::plc::link::{DropReason, OperatorState, PlcLink, PlcScaling, PlcSettings};

/// What the PLC link did, for the gateway's summary.
pub struct PlcTotals {
    pub transactions: u64,
    pub failures: u64,
    pub last_error: Option<String>,
}

/// The thruster loop's ports, scaling and link; the runtime calls one cycle per command.
pub struct ThrusterModule {
    commands: TopicSubscriber<ThrustCommand>,
    feedback: TopicPublisher<ThrusterFeedback>,
    scaling: PlcScaling,
    link: PlcLink,
    op: Arc<OperatorState>,
    thruster_count: usize,
    period: Duration,
    latest: Option<ThrustCommand>,
    /// The link error was reported (once per outage).
    reported: bool,
    cycles: ChangeWatch,
    commands_stopped: bool,
    last_woke_ns: Option<u64>,
}

impl ThrusterModule {
    pub fn setup(
        cfg: &GatewayConfig,
        vessel: &VesselConfig,
        op: Arc<OperatorState>,
        node: &ipc::IpcNode,
    ) -> anyhow::Result<Self> {
        let scale = FroudeScale::new(cfg.scale.lambda, cfg.scale.gamma)?;
        let scaling = PlcScaling::new(
            scale,
            &vessel.thrusters,
            cfg.plc.thruster.clone(),
            cfg.scale.model_water_density_kg_m3,
        )?;
        let link = PlcLink::new(PlcSettings {
            host: cfg.plc.host.clone(),
            port: cfg.plc.port,
            unit: cfg.plc.unit,
            timeout: Duration::from_millis(cfg.plc.timeout_ms),
            map: cfg.plc.map.clone(),
            calibration: cfg.plc.thruster.clone(),
            model_water_density: cfg.scale.model_water_density_kg_m3,
            command_timeout: Duration::from_millis(cfg.plc.command_timeout_ms),
            follow: cfg.plc.follow,
        });
        Ok(Self {
            commands: THRUST_COMMAND.subscriber(node)?,
            feedback: THRUSTER_FEEDBACK.publisher(node)?,
            scaling,
            link,
            op,
            thruster_count: vessel.thrusters.len(),
            period: Self::period(cfg),
            latest: None,
            reported: false,
            cycles: ChangeWatch::default(),
            commands_stopped: false,
            last_woke_ns: None,
        })
    }

    /// The loop's period: the PLC rate.
    pub fn period(cfg: &GatewayConfig) -> Duration {
        Duration::from_secs_f64(1.0 / cfg.plc.rate_hz)
    }

    pub fn totals(&self) -> PlcTotals {
        PlcTotals {
            transactions: self.link.transactions,
            failures: self.link.failures,
            last_error: self.link.last_error.as_ref().map(|e| e.to_string()),
        }
    }

    /// The newest command when it may drive the thrusters: fresh, moving, complete and finite.
    /// Old, frozen (the controller cycle stopped moving) or malformed commands become zero rpm.
    fn usable_command(&mut self) -> Option<ThrustCommand> {
        let now = monotonic_ns();
        let timeout = self.link.command_timeout().as_secs_f64();
        let cycles = &mut self.cycles;
        let live = self.latest.is_some_and(|c| {
            age_s(c.header.host_time_ns, now) <= timeout
                && cycles.observe(c.controller_cycle, now) <= timeout
        });
        if self.latest.is_some() && live == self.commands_stopped {
            self.commands_stopped = !live;
            if self.commands_stopped {
                eprintln!(
                    "[hw-gateway] ALARM: thrust commands stopped or froze (older than {} ms): zero rpm",
                    self.link.command_timeout().as_millis()
                );
            } else {
                eprintln!("[hw-gateway] thrust commands are back");
            }
        }
        let n = self.thruster_count;
        self.latest.filter(|c| {
            live && c.thruster_count as usize == n
                && c.thrust_n[..n]
                    .iter()
                    .chain(&c.azimuth_rad[..n])
                    .all(|v| v.is_finite())
        })
    }
}

impl Task for ThrusterModule {
    type Error = anyhow::Error;

    fn wait_for_input(&mut self, timeout: Duration) -> anyhow::Result<Option<u64>> {
        self.commands.wait(timeout)?;
        Ok(self.commands.latest()?.map(|c| {
            self.latest = Some(c);
            c.header.host_time_ns
        }))
    }

    fn run_cycle(&mut self, tick: &Tick) -> anyhow::Result<Flow> {
        // Rate limits act over the time since the last write (cycles are not evenly spaced).
        let period_s = self.period.as_secs_f64();
        let dt = self
            .last_woke_ns
            .map(|w| (tick.woke_ns - w) as f64 * 1e-9)
            .unwrap_or(period_s)
            .min(2.0 * period_s);
        self.last_woke_ns = Some(tick.woke_ns);
        let usable = self.usable_command();
        match self
            .link
            .cycle(&mut self.scaling, usable.as_ref(), &self.op, dt)
        {
            Ok(mut f) => {
                self.reported = false;
                f.header.vessel_time_s = usable.map(|c| c.header.vessel_time_s).unwrap_or(0.0);
                // The write derives from the command's measurement (the QTM frame).
                f.header.source_time_ns = usable.map(|c| c.header.source_time_ns).unwrap_or(0);
                f.command_host_ns = usable.map(|c| c.header.host_time_ns).unwrap_or(0);
                if usable.is_none() {
                    f.written_ns = 0;
                }
                self.feedback.publish(f)?;
            }
            Err(e) => {
                self.op.link_up.store(false, Ordering::SeqCst);
                self.op.drop_enable(DropReason::LinkLost);
                self.op.feedback_cycles.fetch_add(1, Ordering::SeqCst);
                if !self.reported {
                    eprintln!("[hw-gateway] {e}");
                    self.reported = true;
                }
                self.feedback.publish(ThrusterFeedback {
                    thruster_count: self.thruster_count as u32,
                    flags: feedback_flags::LINK_LOST,
                    ..Default::default()
                })?;
            }
        }
        Ok(Flow::Continue)
    }

    fn vessel_time_s(&self) -> f64 {
        self.latest.map(|c| c.header.vessel_time_s).unwrap_or(0.0)
    }

    /// Orderly stop: zero rpm and no enable bit on the PLC before the gateway exits.
    fn teardown(&mut self) -> anyhow::Result<()> {
        match self
            .link
            .stop(&mut self.scaling, &self.op, 5, self.period.as_secs_f64())
        {
            Ok(()) => println!("[hw-gateway] orderly stop: zero rpm written and every enable bit cleared on the PLC"),
            Err(e) => eprintln!("[hw-gateway] orderly stop: could not write zero rpm to the PLC ({e}); its watchdog will stop the thrusters"),
        }
        Ok(())
    }
}
