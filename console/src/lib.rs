//! `holdfast console`: the live view and the operator's desk of a running set, in Foxglove.
//!
//! A non-real-time process that attaches to a set by its iceoryx2 prefix and serves the Foxglove
//! WebSocket protocol (`foxglove.sdk.v1`, and `foxglove.websocket.v1`, its former name, which
//! Lichtblick up to 1.21 offers: see vendor/foxglove/HOLDFAST.md):
//! - every topic of the set as a channel, decoded (JSON with the recordings' JSON Schemas,
//!   `holdfast.<Type>`), and what the recorder derives for the viewer (`recorder::views`: the
//!   pose as `foxglove.FrameTransform` under a z-up root, the scene with hull, thrusters and
//!   setpoint, the station-keeping error, alarms as `foxglove.Log`) — a recording replays as
//!   this showed it;
//! - the controller's parameters in the viewer's Parameters panel; a refused value comes back as
//!   an error status with the controller's reason, and the panel shows the value in force; every
//!   change the controller applies (from the console, the CLI or a script) reaches the viewers
//!   subscribed to that parameter;
//! - setpoints published by the viewer on `setpoint` (JSON `{"x_m", "y_m", "psi_deg",
//!   "standby"}`), each confirmed or refused by the controller as a status;
//! - services `thrusters/enable|disable|reset|status` and `alarms/reset`;
//! - latched alarms as error statuses (one per alarm, removed when cleared).
//!
//! Every operator action goes through [`operator::Operator`], the same code and checks as the
//! CLI. The console never blocks a real-time loop: it only reads shared memory and calls the
//! controller's parameter service, as `holdfast param` does.

mod actions;
mod alarms;
mod channels;
mod server;

use std::time::Duration;

use anyhow::Context;
use fixed_rate::{Flow, LoopOptions, Task, Tick};
use shared_types::ipc::{self, LOOP_HEALTH};

pub use actions::SetpointRequest;

/// The names of the console's services, as the viewer lists them.
pub fn service_names() -> impl Iterator<Item = &'static str> {
    actions::ServiceCall::ALL.iter().map(|(name, _)| *name)
}

/// Topic on which the viewer publishes setpoints.
pub const SETPOINT_TOPIC: &str = "setpoint";

#[derive(Debug, Clone, clap::Args)]
pub struct ConsoleArgs {
    /// Address to listen on (127.0.0.1: this machine only; 0.0.0.0: the lab network).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: String,
    /// WebSocket port (0: any free port; the one taken is printed).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// How often what arrived is forwarded (Hz); every message is forwarded, none dropped here.
    #[arg(long, default_value_t = 20.0)]
    pub rate_hz: f64,
    /// The set's vessel file, drawn in the 3D scene (default: the bundled shuttle tanker).
    #[arg(long)]
    pub vessel: Option<std::path::PathBuf>,
}

/// Runs the console on the set at `prefix` until SIGINT/SIGTERM.
pub fn run(prefix: &str, args: &ConsoleArgs, vessel_file: &std::path::Path) -> anyhow::Result<()> {
    if !(args.rate_hz.is_finite() && args.rate_hz > 0.0 && args.rate_hz <= 1000.0) {
        anyhow::bail!("--rate-hz must be within (0, 1000], got {}", args.rate_hz);
    }
    let vessel = shared_types::config::VesselConfig::load(vessel_file)?;
    let name = ipc::tool_node_name("console");
    let ipc_config = ipc::config_for_prefix(prefix)?;
    let node = ipc::create_node(&name, &ipc_config)?;
    let topics = recorder::LiveTopics::open(&node)?;
    let health_pub = LOOP_HEALTH.publisher(&node)?;

    let desk = actions::Desk::start(prefix).context("attaching the console's operator desk")?;
    let server = server::start(args, &desk)?;
    println!(
        "[console] Foxglove WebSocket server on ws://{}:{}/ for the set on prefix `{prefix}`",
        args.bind,
        server.port()
    );
    println!(
        "[console] open it: Foxglove → Open connection → Foxglove WebSocket → ws://localhost:{}; layout: docs/foxglove/holdfast.json",
        server.port()
    );

    let options = LoopOptions::plain("console", Duration::from_secs_f64(1.0 / args.rate_hz));
    let mut module = ConsoleModule {
        topics,
        sink: channels::FoxgloveSink::new(recorder::views::SceneGeometry::of(&vessel)),
        alarms: alarms::AlarmStatuses::default(),
        server: &server,
    };
    let finished = fixed_rate::run(&options, &mut module, health_pub)?;
    let forwarded = module.sink.forwarded();
    let actions = desk.stop();
    server.stop().wait_blocking();
    println!("[console] forwarded {forwarded} messages; {actions} operator actions");
    finished.report().context("console cycle")
}

/// The console's subscribers and viewers; the runtime calls one cycle per period.
struct ConsoleModule<'a> {
    topics: recorder::LiveTopics,
    sink: channels::FoxgloveSink,
    alarms: alarms::AlarmStatuses,
    server: &'a foxglove::WebSocketServerHandle,
}

impl Task for ConsoleModule<'_> {
    type Error = anyhow::Error;

    fn run_cycle(&mut self, _tick: &Tick) -> anyhow::Result<Flow> {
        self.topics.drain_into(&mut self.sink)?;
        // Viewers subscribed to a parameter see every change, whoever made it.
        let changed = self.sink.take_parameter_changes();
        if !changed.is_empty() {
            self.server.publish_parameter_values(changed);
        }
        if let Some(t) = self.sink.latest_telemetry() {
            self.alarms
                .update(t, server::take_new_client_flag(), self.server);
        }
        Ok(Flow::Continue)
    }

    fn vessel_time_s(&self) -> f64 {
        self.sink.vessel_time_s()
    }
}
