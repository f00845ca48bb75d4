//! Service names bound to their payload types, declared once.
//!
//! Each [`Topic`] constant names one publish-subscribe service and fixes its payload type, so a
//! name can never be opened with the wrong type. Every topic is paired with an event service
//! (`<name>/ready`) so that a reader may sleep until a message arrives (lock-step mode) instead
//! of polling. Processes of one run share an iceoryx2 file prefix, taken from the
//! [`PREFIX_ENV`] environment variable; the launcher sets it, and tests use a unique prefix
//! each so that they can run in parallel.

use std::fmt::Debug;
use std::marker::PhantomData;
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use thiserror::Error;

use crate::messages::*;

use crate::time::monotonic_ns;
/// The bound of every payload type (so that other crates can be generic over topics).
pub use iceoryx2::prelude::ZeroCopySend;

/// A process's iceoryx2 node (inter-process services).
pub type IpcNode = Node<ipc::Service>;

/// Environment variable holding the iceoryx2 file prefix of a run.
pub const PREFIX_ENV: &str = "HOLDFAST_IPC_PREFIX";
/// Prefix used when [`PREFIX_ENV`] is unset: the operator's default run.
pub const DEFAULT_PREFIX: &str = "holdfast_";

#[derive(Debug, Error)]
#[error("iceoryx2: {action} `{target}`: {reason}")]
pub struct IpcError {
    pub action: &'static str,
    pub target: String,
    pub reason: String,
}

impl IpcError {
    fn new(action: &'static str, target: &str, reason: impl Debug) -> Self {
        let mut reason = format!("{reason:?}");
        // iceoryx2 says "InsufficientPermissions" (or, for a node, "InternalError") when another
        // user's files are in the way; say which files and what to do.
        if reason.contains("InsufficientPermissions")
            || (action == "create node" && reason.contains("InternalError"))
        {
            if let Some(why) = permission_problem() {
                reason = format!("{reason}: {why}");
            }
        }
        Self {
            action,
            target: target.to_string(),
            reason,
        }
    }
}

/// The iceoryx2 locations this process cannot write, with the fix, or None when all are
/// writable (the problem is elsewhere).
fn permission_problem() -> Option<String> {
    let root = Config::default().global.root_path().to_string();
    let root = std::path::PathBuf::from(root.trim_end_matches('/'));
    let mut blocked = Vec::new();
    for dir in [
        root.clone(),
        root.join("nodes"),
        root.join("services"),
        "/dev/shm".into(),
    ] {
        let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_encoded_bytes()) else {
            continue;
        };
        // SAFETY: access(2) on a valid NUL-terminated path.
        let denied = unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) } != 0
            && std::io::Error::last_os_error().raw_os_error() == Some(libc::EACCES);
        if denied {
            blocked.push(dir.display().to_string());
        }
    }
    if blocked.is_empty() {
        return None;
    }
    Some(format!(
        "this user may not write {}: iceoryx2's files there belong to another user (every \
         process of a set, and the operator commands, must run as one user). Run as the user \
         that started the set, or, with no set running, have that user remove {} and the \
         /dev/shm files of the prefix",
        blocked.join(", "),
        root.display()
    ))
}

/// The prefix from [`PREFIX_ENV`], or [`DEFAULT_PREFIX`].
pub fn prefix_from_env() -> String {
    std::env::var(PREFIX_ENV).unwrap_or_else(|_| DEFAULT_PREFIX.to_string())
}

/// An iceoryx2 configuration whose files all carry `prefix`.
pub fn config_for_prefix(prefix: &str) -> Result<Config, IpcError> {
    let mut config = Config::default();
    config.global.prefix =
        FileName::new(prefix.as_bytes()).map_err(|e| IpcError::new("use prefix", prefix, e))?;
    Ok(config)
}

/// A node for this process. Signal handling is left to the caller's loop (the fixed-rate
/// runtime installs its own SIGINT/SIGTERM handlers), so iceoryx2 is told not to install any.
pub fn create_node(name: &str, config: &Config) -> Result<Node<ipc::Service>, IpcError> {
    set_log_level(LogLevel::Warn);
    let node_name = NodeName::new(name).map_err(|e| IpcError::new("name node", name, e))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(config)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| IpcError::new("create node", name, e))
}

/// Node names of the tools that attach to a running set (console, CLI, `status --watch`,
/// `bench live`): they are not part of any set, and do not keep a set from starting on their
/// prefix. [`tool_node_name`] makes them.
pub const TOOL_NODE_PREFIX: &str = "holdfast-tool-";

/// The node name of tool `tool` in this process.
pub fn tool_node_name(tool: &str) -> String {
    format!("{TOOL_NODE_PREFIX}{tool}-{}", std::process::id())
}

/// The nodes of a prefix, after [`remove_dead_nodes`] cleaned the dead ones.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NodeCensus {
    /// Dead nodes whose files were removed.
    pub cleaned: usize,
    /// Live nodes of processes of a set (named; `?` where the node's details are unreadable).
    pub set_nodes: Vec<String>,
    /// Live tool nodes ([`TOOL_NODE_PREFIX`]).
    pub tools: Vec<String>,
}

/// Removes the files of dead nodes under `config`'s prefix (after a peer was killed), and
/// counts the live ones: a set's processes apart from attached tools.
pub fn remove_dead_nodes(config: &Config) -> Result<NodeCensus, IpcError> {
    let mut dead = Vec::new();
    let mut census = NodeCensus::default();
    Node::<ipc::Service>::list(config, |state| {
        match state {
            NodeState::Dead(view) => dead.push(view),
            NodeState::Alive(view) => {
                let name = iceoryx2::node::NodeView::details(&view)
                    .as_ref()
                    .map(|d| d.name().as_str().to_string())
                    .unwrap_or_else(|| "?".into());
                if name.starts_with(TOOL_NODE_PREFIX) {
                    census.tools.push(name);
                } else {
                    census.set_nodes.push(name);
                }
            }
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => {
                census.set_nodes.push("?".into())
            }
        }
        CallbackProgression::Continue
    })
    .map_err(|e| IpcError::new("list nodes", "", e))?;
    census.cleaned = dead.len();
    for view in dead {
        // A node another process is already cleaning is skipped; that is fine.
        let _ = view.try_remove_stale_resources();
    }
    Ok(census)
}

/// Ends a run: removes dead nodes' files and, when no node of the prefix is left alive, the
/// prefix's persistent node-counter segment too, so that a finished run leaves nothing behind.
/// Returns how many dead nodes were cleaned.
pub fn remove_run_leftovers(config: &Config) -> Result<usize, IpcError> {
    let census = remove_dead_nodes(config)?;
    if census.set_nodes.is_empty() && census.tools.is_empty() {
        // SAFETY: iceoryx2 requires that no process uses the domain; no node of it is alive.
        unsafe { iceoryx2::testing::remove_global_mgmt_segment::<ipc::Service>(config) }
            .map_err(|e| IpcError::new("remove node counter", "", e))?;
    }
    Ok(census.cleaned)
}

/// Access to a message's header, so that the publisher stamps sequence and host time in one
/// place.
pub trait Stamped {
    fn header(&self) -> &MessageHeader;
    fn header_mut(&mut self) -> &mut MessageHeader;
}

macro_rules! stamped {
    ($($t:ty),*) => {$(
        impl Stamped for $t {
            fn header(&self) -> &MessageHeader { &self.header }
            fn header_mut(&mut self) -> &mut MessageHeader { &mut self.header }
        }
    )*};
}
stamped!(
    VesselState,
    ThrustCommand,
    ThrusterFeedback,
    Setpoint,
    ControllerTelemetry,
    StateEstimate,
    EnvironmentTruth,
    LoopHealth,
    ControllerCycleInputs,
    ParameterChange,
    StageRequest,
    StageReply
);

/// A publish-subscribe service name bound to its payload type.
pub struct Topic<T> {
    pub name: &'static str,
    /// Publishers the service admits: 1 for the topics a set must have exactly one source of
    /// (two plants, or a plant and a gateway, would fight over the vessel state).
    pub max_publishers: usize,
    /// Samples a late subscriber receives on connection (the latest state, setpoint, …).
    pub history: usize,
    /// Samples a subscriber can queue before the oldest is overwritten.
    pub buffer: usize,
    _payload: PhantomData<fn() -> T>,
}

impl<T> Topic<T> {
    pub const fn new(name: &'static str, history: usize, buffer: usize) -> Self {
        Self {
            name,
            max_publishers: MAX_PUBLISHERS,
            history,
            buffer,
            _payload: PhantomData,
        }
    }

    /// The same topic admitting a single publisher.
    pub const fn single_source(self) -> Self {
        Self {
            max_publishers: 1,
            ..self
        }
    }

    /// A topic every loop of a set publishes to (a process may run several loops).
    pub const fn every_loop(self) -> Self {
        Self {
            max_publishers: LOOPS_PER_SET,
            ..self
        }
    }
}

/// Loops a set may run at once, counting tools attached to it (the gateway alone runs three;
/// the console and `bench` add theirs).
const LOOPS_PER_SET: usize = 12;

/// Samples of the recorded topics a late subscriber still receives: the recorder, started with
/// the set, gets every message from the first (a replay needs them all), even when it attaches
/// a second after the loops began.
pub const REPLAY_HISTORY: usize = 32;

pub const VESSEL_STATE: Topic<VesselState> =
    Topic::new("holdfast/vessel_state", REPLAY_HISTORY, 64).single_source();
pub const THRUST_COMMAND: Topic<ThrustCommand> =
    Topic::new("holdfast/thrust_command", REPLAY_HISTORY, 64).single_source();
pub const THRUSTER_FEEDBACK: Topic<ThrusterFeedback> =
    Topic::new("holdfast/thruster_feedback", REPLAY_HISTORY, 64);
pub const SETPOINT: Topic<Setpoint> = Topic::new("holdfast/setpoint", 16, 16);
/// Every setpoint the controller took in (applied or refused), re-published by the controller
/// under its own numbers and stamped with the vessel time of the cycle that took it: what
/// recordings keep. An operator's one-shot publisher is often gone before the recorder's next
/// read, and iceoryx2 drops a vanished publisher's unread samples.
pub const SETPOINT_RECEIVED: Topic<Setpoint> =
    Topic::new("holdfast/setpoint_received", REPLAY_HISTORY, 64).single_source();
pub const CONTROLLER_TELEMETRY: Topic<ControllerTelemetry> =
    Topic::new("holdfast/controller_telemetry", REPLAY_HISTORY, 64);
pub const STATE_ESTIMATE: Topic<StateEstimate> =
    Topic::new("holdfast/state_estimate", REPLAY_HISTORY, 64);
pub const ENVIRONMENT_TRUTH: Topic<EnvironmentTruth> =
    Topic::new("holdfast/environment_truth", REPLAY_HISTORY, 64);
pub const LOOP_HEALTH: Topic<LoopHealth> = Topic::new("holdfast/loop_health", 4, 16).every_loop();
/// What each controller cycle consumed (for replay).
pub const CONTROLLER_CYCLE_INPUTS: Topic<ControllerCycleInputs> =
    Topic::new("holdfast/controller_cycle_inputs", REPLAY_HISTORY, 64).single_source();
/// Accepted parameter changes, as applied (for replay and the console).
pub const PARAMETER_CHANGE: Topic<ParameterChange> =
    Topic::new("holdfast/parameter_change", REPLAY_HISTORY, 64);

/// A stage served by another process (`docs/external-stages.md`): the controller publishes
/// each cycle's request; the one external process of a stage publishes its replies and
/// heartbeats (a second would be refused).
pub const MOTION_STAGE_REQUEST: Topic<StageRequest> =
    Topic::new("holdfast/stage/motion_controller/request", 0, 4).single_source();
pub const MOTION_STAGE_REPLY: Topic<StageReply> =
    Topic::new("holdfast/stage/motion_controller/reply", 0, 16).single_source();
pub const ALLOCATOR_STAGE_REQUEST: Topic<StageRequest> =
    Topic::new("holdfast/stage/allocator/request", 0, 4).single_source();
pub const ALLOCATOR_STAGE_REPLY: Topic<StageReply> =
    Topic::new("holdfast/stage/allocator/reply", 0, 16).single_source();

/// The latency benchmarker's ping-pong pair (payload the size of a state, on purpose).
pub const BENCH_PING: Topic<VesselState> = Topic::new("holdfast/bench/ping", 0, 4);
pub const BENCH_PONG: Topic<VesselState> = Topic::new("holdfast/bench/pong", 0, 4);

/// A request-response service name bound to its request and response types.
pub struct Rpc<Req, Resp> {
    pub name: &'static str,
    _types: PhantomData<fn(Req) -> Resp>,
}

impl<Req, Resp> Rpc<Req, Resp> {
    pub const fn new(name: &'static str) -> Self {
        Self {
            name,
            _types: PhantomData,
        }
    }
}

/// The controller's parameter server: list, get and set gains, limits and algorithm choices.
pub const CONTROLLER_PARAMETERS: Rpc<ParamRequest, ParamResponse> =
    Rpc::new("holdfast/controller/parameters");

/// hw-gateway's thruster control (enable / disable / fault reset) for the operator.
pub const THRUSTER_CONTROL: Rpc<ThrusterControlRequest, ThrusterControlResponse> =
    Rpc::new("holdfast/gateway/thrusters");

/// Most processes publish to a topic at once (a set has one state source, but a test or a
/// hand-started tool may add one).
const MAX_PUBLISHERS: usize = 4;
const MAX_SUBSCRIBERS: usize = 16;
const MAX_NODES: usize = 32;

type Factory<T> =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>;
type EventFactory = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

impl<T: Debug + Copy + ZeroCopySend + Stamped + 'static> Topic<T> {
    fn open(&self, node: &Node<ipc::Service>) -> Result<(Factory<T>, EventFactory), IpcError> {
        let name =
            ServiceName::new(self.name).map_err(|e| IpcError::new("name service", self.name, e))?;
        let data = node
            .service_builder(&name)
            .publish_subscribe::<T>()
            .history_size(self.history)
            .subscriber_max_buffer_size(self.buffer)
            .max_publishers(self.max_publishers)
            .max_subscribers(MAX_SUBSCRIBERS)
            .max_nodes(MAX_NODES)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(|e| IpcError::new("open service", self.name, e))?;
        let event_name = format!("{}/ready", self.name);
        let ename = ServiceName::new(&event_name)
            .map_err(|e| IpcError::new("name service", &event_name, e))?;
        let event = node
            .service_builder(&ename)
            .event()
            .max_nodes(MAX_NODES)
            .max_notifiers(self.max_publishers.max(MAX_PUBLISHERS))
            .max_listeners(MAX_SUBSCRIBERS)
            .open_or_create()
            .map_err(|e| IpcError::new("open service", &event_name, e))?;
        Ok((data, event))
    }

    /// A publisher that stamps every message and wakes the topic's listeners.
    pub fn publisher(&self, node: &Node<ipc::Service>) -> Result<TopicPublisher<T>, IpcError> {
        let (data, event) = self.open(node)?;
        let publisher = data.publisher_builder().create().map_err(|e| {
            if matches!(
                e,
                iceoryx2::port::publisher::PublisherCreateError::ExceedsMaxSupportedPublishers
            ) {
                IpcError::new(
                    "create publisher",
                    self.name,
                    format!(
                        "{e:?}: another process already publishes it and a set may have only {} \
                         (is a second plant, gateway or controller running on this prefix?)",
                        self.max_publishers
                    ),
                )
            } else {
                IpcError::new("create publisher", self.name, e)
            }
        })?;
        let notifier = event
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::new("create notifier", self.name, e))?;
        Ok(TopicPublisher {
            name: self.name,
            publisher,
            notifier,
            seq: 0,
        })
    }

    /// A subscriber that keeps the latest message and counts sequence gaps.
    pub fn subscriber(&self, node: &Node<ipc::Service>) -> Result<TopicSubscriber<T>, IpcError> {
        let (data, event) = self.open(node)?;
        let subscriber = data
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::new("create subscriber", self.name, e))?;
        let listener = event
            .listener_builder()
            .create()
            .map_err(|e| IpcError::new("create listener", self.name, e))?;
        Ok(TopicSubscriber {
            name: self.name,
            subscriber,
            listener,
            last_seq: 0,
            received: 0,
            gaps: 0,
        })
    }
}

pub struct TopicPublisher<T: Debug + ZeroCopySend + 'static> {
    name: &'static str,
    publisher: Publisher<ipc::Service, T, ()>,
    notifier: Notifier<ipc::Service>,
    seq: u64,
}

impl<T: Debug + Copy + ZeroCopySend + Stamped + 'static> TopicPublisher<T> {
    /// Publishes `msg` with the next sequence number and the current host time written into its
    /// header (the caller sets `vessel_time_s`). Returns the header as sent.
    pub fn publish(&mut self, mut msg: T) -> Result<MessageHeader, IpcError> {
        self.seq += 1;
        let header = msg.header_mut();
        header.seq = self.seq;
        header.host_time_ns = monotonic_ns();
        if header.source_time_ns == 0 {
            header.source_time_ns = header.host_time_ns;
        }
        let sent = *header;
        let sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| IpcError::new("loan sample", self.name, e))?;
        sample
            .write_payload(msg)
            .send()
            .map_err(|e| IpcError::new("send", self.name, e))?;
        self.notifier
            .notify()
            .map_err(|e| IpcError::new("notify", self.name, e))?;
        Ok(sent)
    }

    /// Sequence number of the last published message (0 before the first).
    pub fn last_seq(&self) -> u64 {
        self.seq
    }
}

pub struct TopicSubscriber<T: Debug + ZeroCopySend + 'static> {
    name: &'static str,
    subscriber: Subscriber<ipc::Service, T, ()>,
    listener: Listener<ipc::Service>,
    last_seq: u64,
    received: u64,
    gaps: u64,
}

impl<T: Debug + Copy + ZeroCopySend + Stamped + 'static> TopicSubscriber<T> {
    /// Hands every queued message to `f`, oldest first. Returns how many there were.
    pub fn drain(&mut self, mut f: impl FnMut(&T)) -> Result<usize, IpcError> {
        let mut n = 0;
        while let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|e| IpcError::new("receive", self.name, e))?
        {
            let msg: &T = sample.payload();
            let seq = msg.header().seq;
            // A new publisher (restart) starts again at 1: that is not a gap.
            if self.last_seq != 0 && seq > self.last_seq + 1 {
                self.gaps += seq - self.last_seq - 1;
            }
            self.last_seq = seq;
            self.received += 1;
            n += 1;
            f(msg);
        }
        Ok(n)
    }

    /// The newest queued message, if any arrived since the last call.
    pub fn latest(&mut self) -> Result<Option<T>, IpcError> {
        let mut newest = None;
        self.drain(|m| newest = Some(*m))?;
        Ok(newest)
    }

    /// Sleeps until a publisher signals a new message or `timeout` passes. Returns true when
    /// woken by a message. Pending wake-ups are consumed. A signal (SIGINT/SIGTERM) ends the
    /// wait early with false; the caller checks its stop flag. A zero timeout does not wait
    /// at all (false): a poll reads the data with [`Self::latest`].
    ///
    /// The wait is ppoll(2) on the listener's socket, then a non-blocking take of its
    /// notifications (what a WaitSet does): the listener's own timed wait uses a socket read
    /// timeout, which rounds up to kernel ticks (4 ms here), so a loop could not wake a
    /// precise time before its input.
    pub fn wait(&self, timeout: Duration) -> Result<bool, IpcError> {
        use iceoryx2::prelude::FileDescriptorBased;
        if timeout.is_zero() {
            return Ok(false);
        }
        // SAFETY: the descriptor is only polled, for the duration of this call, while the
        // listener that owns it is borrowed; it is neither kept nor closed.
        let readable = crate::time::readable_within(
            unsafe { self.listener.file_descriptor().native_handle() },
            timeout,
        );
        if !readable {
            return Ok(false);
        }
        match self.listener.try_wait(|_| {}) {
            Ok(n) => Ok(n > 0),
            Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => Ok(false),
            Err(e) => Err(IpcError::new("wait", self.name, e)),
        }
    }

    /// Messages received so far.
    pub fn received(&self) -> u64 {
        self.received
    }

    /// Messages missed according to the sequence numbers (overwritten or lost).
    pub fn sequence_gaps(&self) -> u64 {
        self.gaps
    }
}

type RpcFactory<Req, Resp> =
    iceoryx2::service::port_factory::request_response::PortFactory<ipc::Service, Req, (), Resp, ()>;

impl<Req, Resp> Rpc<Req, Resp>
where
    Req: Debug + Copy + Default + ZeroCopySend + 'static,
    Resp: Debug + Copy + Default + ZeroCopySend + 'static,
{
    fn open(&self, node: &Node<ipc::Service>) -> Result<RpcFactory<Req, Resp>, IpcError> {
        let name =
            ServiceName::new(self.name).map_err(|e| IpcError::new("name service", self.name, e))?;
        node.service_builder(&name)
            .request_response::<Req, Resp>()
            .max_clients(MAX_SUBSCRIBERS)
            .max_servers(1)
            .max_nodes(MAX_NODES)
            .max_active_requests_per_client(RPC_IN_FLIGHT)
            .open_or_create()
            .map_err(|e| IpcError::new("open service", self.name, e))
    }

    /// The one server of this service (the owning process).
    pub fn server(&self, node: &Node<ipc::Service>) -> Result<RpcServer<Req, Resp>, IpcError> {
        let server = self
            .open(node)?
            .server_builder()
            .create()
            .map_err(|e| IpcError::new("create server", self.name, e))?;
        Ok(RpcServer {
            name: self.name,
            server,
        })
    }

    pub fn client(&self, node: &Node<ipc::Service>) -> Result<RpcClient<Req, Resp>, IpcError> {
        let client = self
            .open(node)?
            .client_builder()
            .create()
            .map_err(|e| IpcError::new("create client", self.name, e))?;
        Ok(RpcClient {
            name: self.name,
            client,
        })
    }
}

/// Requests a client may have waiting for their answers at once: [`RpcClient::call_all`] keeps
/// this many in flight, so a server that answers once per cycle (the controller, at 10 Hz)
/// answers a whole parameter table in a few cycles instead of one request per cycle.
pub const RPC_IN_FLIGHT: usize = 32;

pub struct RpcServer<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    name: &'static str,
    server: iceoryx2::port::server::Server<ipc::Service, Req, (), Resp, ()>,
}

impl<Req, Resp> RpcServer<Req, Resp>
where
    Req: Debug + Copy + Default + ZeroCopySend + 'static,
    Resp: Debug + Copy + Default + ZeroCopySend + 'static,
{
    /// Answers every waiting request with `answer`. Returns how many were answered.
    pub fn serve(&self, mut answer: impl FnMut(&Req) -> Resp) -> Result<usize, IpcError> {
        let mut n = 0;
        while let Some(active) = self
            .server
            .receive()
            .map_err(|e| IpcError::new("receive request", self.name, e))?
        {
            let response = answer(active.payload());
            // A client that went away is not an error of the server.
            let _ = active.send_copy(response);
            n += 1;
        }
        Ok(n)
    }
}

pub struct RpcClient<Req: Debug + ZeroCopySend + 'static, Resp: Debug + ZeroCopySend + 'static> {
    name: &'static str,
    client: iceoryx2::port::client::Client<ipc::Service, Req, (), Resp, ()>,
}

impl<Req, Resp> RpcClient<Req, Resp>
where
    Req: Debug + Copy + Default + ZeroCopySend + 'static,
    Resp: Debug + Copy + Default + ZeroCopySend + 'static,
{
    /// Sends every request, [`RPC_IN_FLIGHT`] at a time, and gives the answers in the
    /// requests' order; waits up to `timeout` for each answer (not for real-time code).
    pub fn call_all(&self, requests: &[Req], timeout: Duration) -> Result<Vec<Resp>, IpcError> {
        let mut answers = Vec::with_capacity(requests.len());
        for batch in requests.chunks(RPC_IN_FLIGHT) {
            let pending = batch
                .iter()
                .map(|r| {
                    self.client
                        .send_copy(*r)
                        .map_err(|e| IpcError::new("send request", self.name, e))
                })
                .collect::<Result<Vec<_>, _>>()?;
            for p in &pending {
                answers.push(self.answer(p, timeout)?);
            }
        }
        Ok(answers)
    }

    fn answer(
        &self,
        pending: &iceoryx2::pending_response::PendingResponse<ipc::Service, Req, (), Resp, ()>,
        timeout: Duration,
    ) -> Result<Resp, IpcError> {
        let end = std::time::Instant::now() + timeout;
        loop {
            if let Some(r) = pending
                .receive()
                .map_err(|e| IpcError::new("receive response", self.name, e))?
            {
                return Ok(*r.payload());
            }
            if std::time::Instant::now() >= end {
                return Err(IpcError::new(
                    "wait for response",
                    self.name,
                    format!(
                        "no answer within {timeout:?}: is the process running (same --ipc-prefix)?"
                    ),
                ));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Sends `request` and waits up to `timeout` for the answer (not for real-time code).
    pub fn call(&self, request: Req, timeout: Duration) -> Result<Resp, IpcError> {
        let pending = self
            .client
            .send_copy(request)
            .map_err(|e| IpcError::new("send request", self.name, e))?;
        self.answer(&pending, timeout)
    }
}
