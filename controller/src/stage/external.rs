//! Stages served by another process, in any language (`docs/external-stages.md`).
//!
//! Each cycle the external stage is selected, the controller publishes a [`StageRequest`] and
//! waits — at most the budget `external.budget_ms`, inside its period — for the [`StageReply`]
//! with the same cycle number. Transport: publish-subscribe with the paired `/ready` events
//! ([`shared_types::ipc::MOTION_STAGE_REQUEST`] …), not request-response: the subscriber's
//! wait is an exact ppoll on the event's descriptor (iceoryx2 0.10's request-response has no
//! wake-up, so a client would poll), a topic admits a single reply publisher (a second,
//! hostile server is refused), and the same heartbeat channel tells liveness before selection.
//!
//! Supervision, as PX4 supervises offboard control ([`Supervisor`] in `crate::dp`): a stage
//! can be selected only while alive (a heartbeat or reply within [`ALIVE_WINDOW_NS`]); a late,
//! lost, stale, wrong-sized, non-finite or absurd reply makes the built-in stage serve that
//! cycle and every later one, raises the alarm "external stage failed", and is counted; only an
//! operator's explicit re-selection returns to the external stage. The safety layer applies to
//! every external output.

use std::time::Duration;

use shared_types::ipc::{self, IpcError, TopicPublisher, TopicSubscriber};
use shared_types::time::monotonic_ns;
use shared_types::{external_stage, StageReply, StageRequest};

/// A heartbeat or reply this recent (wall ns) makes a stage alive.
pub const ALIVE_WINDOW_NS: u64 = 1_000_000_000;

/// What came back for one request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exchange {
    /// The reply to this cycle, in time.
    Reply(StageReply),
    /// No reply to this cycle within the budget, while the stage was alive (stale replies to
    /// other cycles are counted in [`ExchangeCounts::stale`]).
    Late,
    /// No reply, and nothing heard from the stage for [`ALIVE_WINDOW_NS`]: it is gone.
    Lost,
    /// Lock-step only: no reply within the lock-step timeout; the run must stop.
    Fatal,
    /// More than [`FLOOD_LIMIT`] replies to one request: a misbehaving stage.
    Flooded,
}

/// Replies to one request beyond which the stage counts as flooding.
pub const FLOOD_LIMIT: u64 = 8;

/// Replies seen per kind, since start-up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExchangeCounts {
    /// Replies whose cycle was not the one asked (older, or a guess ahead).
    pub stale: u64,
    /// Replies and heartbeats received in all.
    pub received: u64,
}

/// The controller's side of one external stage.
pub trait ExternalLink {
    /// Whether the stage is alive now (non-blocking: takes what has arrived).
    fn alive(&mut self) -> bool;
    /// Sends `request` and waits at most `budget` (wall) for the reply to its cycle.
    fn exchange(&mut self, request: &StageRequest, budget: Duration) -> Exchange;
    fn counts(&self) -> ExchangeCounts;
}

/// How long an exchange may wait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Waiting {
    /// Real time: the budget (the controller's `external.budget_ms`).
    Budget,
    /// Lock-step (campaigns, capability, windows): vessel time waits for the stage, up to this
    /// much wall time; then [`Exchange::Fatal`].
    LockStep(Duration),
}

/// Connects both stages of `dp` that another process may serve (motion controller, allocator)
/// over `node`: either is then selectable as `external` while alive.
pub fn connect(
    dp: &mut crate::dp::DpController,
    node: &ipc::IpcNode,
    waiting: Waiting,
) -> Result<(), IpcError> {
    for stage in [external_stage::MOTION_CONTROLLER, external_stage::ALLOCATOR] {
        dp.attach_external(stage, Box::new(IpcLink::open(node, stage, waiting)?));
    }
    Ok(())
}

/// An [`ExternalLink`] over iceoryx2.
pub struct IpcLink {
    requests: TopicPublisher<StageRequest>,
    replies: TopicSubscriber<StageReply>,
    stage: u32,
    waiting: Waiting,
    last_heard_ns: Option<u64>,
    counts: ExchangeCounts,
}

impl IpcLink {
    /// Opens the request and reply topics of `stage` ([`external_stage`]) on `node`.
    pub fn open(node: &ipc::IpcNode, stage: u32, waiting: Waiting) -> Result<Self, IpcError> {
        let (request, reply) = if stage == external_stage::ALLOCATOR {
            (ipc::ALLOCATOR_STAGE_REQUEST, ipc::ALLOCATOR_STAGE_REPLY)
        } else {
            (ipc::MOTION_STAGE_REQUEST, ipc::MOTION_STAGE_REPLY)
        };
        Ok(Self {
            requests: request.publisher(node)?,
            replies: reply.subscriber(node)?,
            stage,
            waiting,
            last_heard_ns: None,
            counts: ExchangeCounts::default(),
        })
    }

    /// Takes every queued reply; returns the one to `cycle`, if there, and how many replies
    /// (not heartbeats) there were.
    fn take(&mut self, cycle: u64) -> (Option<StageReply>, u64) {
        let mut found = None;
        let mut replies = 0;
        let (stage, counts, heard) = (self.stage, &mut self.counts, &mut self.last_heard_ns);
        // A receive error (a hostile peer) is treated as nothing received.
        let _ = self.replies.drain(|r| {
            counts.received += 1;
            *heard = Some(monotonic_ns());
            if r.cycle == 0 && r.stage == stage {
                return; // heartbeat
            }
            replies += 1;
            if r.cycle == cycle && found.is_none() {
                found = Some(*r);
            } else {
                counts.stale += 1;
            }
        });
        (found, replies)
    }

    fn heard_within(&self, window_ns: u64) -> bool {
        self.last_heard_ns
            .is_some_and(|t| monotonic_ns().saturating_sub(t) <= window_ns)
    }
}

impl ExternalLink for IpcLink {
    fn alive(&mut self) -> bool {
        self.take(0);
        self.heard_within(ALIVE_WINDOW_NS)
    }

    fn exchange(&mut self, request: &StageRequest, budget: Duration) -> Exchange {
        // Replies still queued belong to earlier cycles (late ones): counted as stale.
        self.take(0);
        if self.requests.publish(*request).is_err() {
            return Exchange::Lost;
        }
        let limit = match self.waiting {
            Waiting::Budget => budget,
            Waiting::LockStep(timeout) => timeout,
        };
        let deadline = monotonic_ns() + limit.as_nanos() as u64;
        let mut replies = 0;
        loop {
            let (found, n) = self.take(request.cycle);
            replies += n;
            if replies > FLOOD_LIMIT {
                return Exchange::Flooded;
            }
            if let Some(reply) = found {
                return Exchange::Reply(reply);
            }
            let now = monotonic_ns();
            if now >= deadline {
                break;
            }
            // An exact wait on the reply event (ppoll), never past the deadline.
            if self
                .replies
                .wait(Duration::from_nanos(deadline - now))
                .is_err()
            {
                break;
            }
        }
        match self.waiting {
            Waiting::LockStep(_) => Exchange::Fatal,
            Waiting::Budget if self.heard_within(ALIVE_WINDOW_NS) => Exchange::Late,
            Waiting::Budget => Exchange::Lost,
        }
    }

    fn counts(&self) -> ExchangeCounts {
        self.counts
    }
}
