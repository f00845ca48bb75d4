//! The gateway's position loop: QTM TCP session + UDP frames → pose pipeline → `VESSEL_STATE`
//! (source basin). A cycle starts when a datagram is readable, with the backup deadline at 1.5
//! frame periods running the loss tiers when none is; it never waits on PLC I/O.
//!
//! Loss of the position reference, in tiers: a gap longer than `loss.stale_after_ms`
//! republishes the last pose flagged stale; longer than `loss.invalid_after_ms`, invalid; QTM
//! events 2, 4, 9, 12 and NoMoreData make it invalid at once. A broken session is reconnected
//! with a backoff from 250 ms to 5 s, publishing invalid states meanwhile.

use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use fixed_rate::{Flow, Task, Tick};
use shared_types::froude::FroudeScale;
use shared_types::ipc::{self, TopicPublisher, VESSEL_STATE};
use shared_types::time::monotonic_ns;
use shared_types::{validity, StateSource, VesselState};

use crate::config::GatewayConfig;
use crate::pose::{FrameMap, PoseTracker};
use crate::qtm::client::QtmSession;
use crate::qtm::packet::{self, Packet, REFERENCE_LOST_EVENTS};

/// Counters of the QTM path, for the summary.
#[derive(Debug, Default)]
pub struct QtmCounters {
    pub datagrams: AtomicU64,
    pub parse_errors: AtomicU64,
    pub foreign: AtomicU64,
    pub unseen: AtomicU64,
    pub published_valid: AtomicU64,
    pub published_stale: AtomicU64,
    pub published_invalid: AtomicU64,
    pub reconnects: AtomicU64,
    /// Frames whose number or QTM timestamp did not move forward (replayed, reordered), or
    /// whose timestamp jumped ahead implausibly.
    pub out_of_order: AtomicU64,
    /// Frames without the tracked body.
    pub body_missing: AtomicU64,
}

/// Accepts frames only while their number and QTM timestamp move forward; a timestamp jump
/// ahead of more than [`MAX_TIMESTAMP_JUMP_US`] is dropped too, unless [`RESYNC_FRAMES`] in a
/// row agree (QTM restarted its clock).
#[derive(Debug, Default)]
struct FrameOrder {
    last: Option<(u32, u64)>,
    jumped_in_a_row: u32,
}

const MAX_TIMESTAMP_JUMP_US: u64 = 5_000_000;
const RESYNC_FRAMES: u32 = 3;

impl FrameOrder {
    /// True when the frame is to be used.
    fn accept(&mut self, frame: u32, timestamp_us: u64) -> bool {
        let Some((f0, t0)) = self.last else {
            self.last = Some((frame, timestamp_us));
            return true;
        };
        if frame <= f0 || timestamp_us <= t0 {
            return false;
        }
        if timestamp_us - t0 > MAX_TIMESTAMP_JUMP_US {
            self.jumped_in_a_row += 1;
            if self.jumped_in_a_row < RESYNC_FRAMES {
                return false;
            }
        }
        self.jumped_in_a_row = 0;
        self.last = Some((frame, timestamp_us));
        true
    }
}

fn invalid_state(vessel_time_s: f64) -> VesselState {
    let mut s = VesselState {
        source: StateSource::Basin as u32,
        validity: 0,
        ..Default::default()
    };
    s.header.vessel_time_s = vessel_time_s;
    s
}

/// One QTM session and what the loop knows of its stream.
struct Stream {
    session: QtmSession,
    last_good: Instant,
    last_state: Option<VesselState>,
    /// A QTM event said the reference is lost.
    lost: bool,
    order: FrameOrder,
    /// The stream's source port, latched from its first frame: datagrams from the QTM host but
    /// another port are not the stream.
    stream_port: Option<u16>,
    body_missing_reported: bool,
    last_gap_publish: Instant,
    last_tcp_poll: Instant,
}

/// The position loop's ports and pipeline; the runtime calls one cycle per frame.
pub struct PositionModule {
    cfg: GatewayConfig,
    states: TopicPublisher<VesselState>,
    tracker: PoseTracker,
    counters: Arc<QtmCounters>,
    stale_after: Duration,
    invalid_after: Duration,
    backoff: Duration,
    next_connect: Instant,
    last_vessel_time_s: f64,
    stream: Option<Stream>,
    /// One datagram (the largest UDP payload), allocated at setup.
    datagram: Vec<u8>,
    tcp_packets: Vec<Packet>,
}

/// How often the QTM TCP channel is read for events (2, 4, 9, 12, NoMoreData).
const TCP_POLL: Duration = Duration::from_millis(10);

impl PositionModule {
    pub fn setup(
        cfg: GatewayConfig,
        counters: Arc<QtmCounters>,
        node: &ipc::IpcNode,
    ) -> anyhow::Result<Self> {
        let scale = FroudeScale::new(cfg.scale.lambda, cfg.scale.gamma)?;
        let map = FrameMap::new(&cfg.basin_frame)?;
        Ok(Self {
            states: VESSEL_STATE.publisher(node)?,
            tracker: PoseTracker::new(map, scale, cfg.velocity.filter_s),
            counters,
            stale_after: Duration::from_millis(cfg.loss.stale_after_ms),
            invalid_after: Duration::from_millis(cfg.loss.invalid_after_ms),
            backoff: Duration::from_millis(250),
            next_connect: Instant::now(),
            last_vessel_time_s: 0.0,
            stream: None,
            datagram: vec![0u8; 65536],
            tcp_packets: Vec::with_capacity(16),
            cfg,
        })
    }

    /// The loop's period: one frame at the rate asked of QTM.
    pub fn period(cfg: &GatewayConfig) -> Duration {
        Duration::from_secs_f64(1.0 / f64::from(cfg.qtm.rate_hz))
    }

    fn publish_invalid(&mut self) -> Result<(), ipc::IpcError> {
        self.states
            .publish(invalid_state(self.last_vessel_time_s))?;
        self.counters
            .published_invalid
            .fetch_add(1, Ordering::Relaxed);
        Ok(())
    }

    /// Opens a session when the backoff allows (blocking up to `qtm.connect_timeout_ms`: the
    /// position loop has nothing else to do without one).
    fn connect(&mut self) -> anyhow::Result<()> {
        if Instant::now() < self.next_connect {
            return Ok(());
        }
        let q = &self.cfg.qtm;
        let session = QtmSession::connect(
            &q.host,
            q.port,
            &q.body,
            q.rate_hz,
            Duration::from_millis(q.connect_timeout_ms),
        );
        let session = match session {
            Ok(s) => s,
            Err(e) => {
                eprintln!("[hw-gateway] {e}; retrying in {:?}", self.backoff);
                self.publish_invalid()?;
                self.next_connect = Instant::now() + self.backoff;
                self.backoff = (self.backoff * 2).min(Duration::from_secs(5));
                self.counters.reconnects.fetch_add(1, Ordering::Relaxed);
                return Ok(());
            }
        };
        self.backoff = Duration::from_millis(250);
        let udp_port = session.udp.local_addr().map(|a| a.port()).unwrap_or(0);
        println!(
            "[hw-gateway] QTM session with {} (body `{}` index {} of {:?}), frames on UDP port {udp_port}",
            session.addr(),
            q.body,
            session.body_index,
            session.body_names
        );
        // Non-blocking UDP, waited on with ppoll(2): each cycle drains every queued datagram,
        // so a flood of garbage cannot starve the good frames behind it.
        session.udp.set_nonblocking(true).ok();
        let now = Instant::now();
        self.stream = Some(Stream {
            session,
            last_good: now,
            last_state: None,
            lost: false,
            order: FrameOrder::default(),
            stream_port: None,
            body_missing_reported: false,
            last_gap_publish: now,
            last_tcp_poll: now - Duration::from_secs(1),
        });
        Ok(())
    }

    /// One cycle of an open session: QTM events, every queued datagram, the loss tiers. False
    /// when the session broke (reported; the reconnect publishes invalid states).
    fn follow(&mut self) -> anyhow::Result<bool> {
        let Some(st) = self.stream.as_mut() else {
            return Ok(true);
        };
        if st.last_tcp_poll.elapsed() >= TCP_POLL {
            st.last_tcp_poll = Instant::now();
            self.tcp_packets.clear();
            if let Err(e) = st.session.poll_tcp(&mut self.tcp_packets) {
                eprintln!("[hw-gateway] {e}: position reference lost, reconnecting");
                self.publish_invalid()?;
                return Ok(false);
            }
            for p in &self.tcp_packets {
                match p {
                    Packet::Event(ev) if REFERENCE_LOST_EVENTS.contains(ev) => {
                        eprintln!("[hw-gateway] QTM event {ev}: position reference lost");
                        st.lost = true;
                    }
                    Packet::NoMoreData => st.lost = true,
                    Packet::Error(e) => eprintln!("[hw-gateway] QTM error: {e}"),
                    _ => {}
                }
            }
        }
        if st.lost {
            st.lost = false;
            st.last_state = None;
            st.last_good = Instant::now() - self.invalid_after;
            self.tracker.reset_velocity();
            self.publish_invalid()?;
        }
        let Some(st) = self.stream.as_mut() else {
            return Ok(true);
        };
        loop {
            let (n, from) = match st.session.udp.recv_from(&mut self.datagram) {
                Ok(r) => r,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                Err(e) => {
                    eprintln!("[hw-gateway] UDP receive failed: {e}; reconnecting");
                    return Ok(false);
                }
            };
            // The measurement's time: when its datagram reached this host.
            let received_ns = monotonic_ns();
            let c = &self.counters;
            c.datagrams.fetch_add(1, Ordering::Relaxed);
            if from.ip() != st.session.qtm_ip || st.stream_port.is_some_and(|p| p != from.port()) {
                c.foreign.fetch_add(1, Ordering::Relaxed);
                continue;
            }
            let bytes = &self.datagram[..n];
            match packet::find_body(bytes, st.session.body_index) {
                Ok(Some(f)) if !st.order.accept(f.frame_number, f.timestamp_us) => {
                    c.out_of_order.fetch_add(1, Ordering::Relaxed);
                }
                Ok(Some(f)) => {
                    st.stream_port.get_or_insert(from.port());
                    if st.body_missing_reported {
                        eprintln!(
                            "[hw-gateway] body `{}` is back in the frames",
                            self.cfg.qtm.body
                        );
                        st.body_missing_reported = false;
                    }
                    match self.tracker.update(f.timestamp_us, &f.body) {
                        Some(mut s) => {
                            s.header.source_time_ns = received_ns;
                            self.last_vessel_time_s = s.header.vessel_time_s;
                            self.states.publish(s)?;
                            c.published_valid.fetch_add(1, Ordering::Relaxed);
                            st.last_state = Some(s);
                            st.last_good = Instant::now();
                        }
                        None => {
                            c.unseen.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                }
                Ok(None) => {
                    if packet::header(bytes).is_ok_and(|(_, k)| k == packet::packet_type::DATA) {
                        c.body_missing.fetch_add(1, Ordering::Relaxed);
                        if !st.body_missing_reported {
                            eprintln!("[hw-gateway] frames arrive without body `{}` (index {}): not tracked, or the 6D component is not streamed", self.cfg.qtm.body, st.session.body_index);
                            st.body_missing_reported = true;
                        }
                    }
                }
                Err(_) => {
                    c.parse_errors.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
        let gap = st.last_good.elapsed();
        if gap >= self.stale_after && st.last_gap_publish.elapsed() >= self.stale_after {
            st.last_gap_publish = Instant::now();
            match st.last_state {
                Some(mut s) if gap < self.invalid_after => {
                    s.validity |= validity::STALE;
                    self.states.publish(s)?;
                    self.counters
                        .published_stale
                        .fetch_add(1, Ordering::Relaxed);
                }
                _ => {
                    st.last_state = None;
                    self.tracker.reset_velocity();
                    self.publish_invalid()?;
                }
            }
        }
        Ok(true)
    }
}

impl Task for PositionModule {
    type Error = anyhow::Error;

    /// A datagram is readable (its arrival is the input's time); without a session, the time
    /// to connect again has come.
    fn wait_for_input(&mut self, timeout: Duration) -> anyhow::Result<Option<u64>> {
        match &self.stream {
            Some(st) => {
                let fd = st.session.udp.as_raw_fd();
                Ok(shared_types::time::readable_within(fd, timeout).then(monotonic_ns))
            }
            None => {
                let left = self.next_connect.saturating_duration_since(Instant::now());
                if left > timeout {
                    std::thread::sleep(timeout);
                    return Ok(None);
                }
                std::thread::sleep(left);
                Ok(Some(monotonic_ns()))
            }
        }
    }

    fn run_cycle(&mut self, _tick: &Tick) -> anyhow::Result<Flow> {
        if self.stream.is_none() {
            self.connect()?;
            return Ok(Flow::Continue);
        }
        if !self.follow()? {
            self.stream = None;
            self.counters.reconnects.fetch_add(1, Ordering::Relaxed);
        }
        Ok(Flow::Continue)
    }

    fn vessel_time_s(&self) -> f64 {
        self.last_vessel_time_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_must_move_forward() {
        let mut o = FrameOrder::default();
        assert!(o.accept(10, 1_000_000));
        assert!(o.accept(11, 1_010_000));
        assert!(!o.accept(11, 1_020_000), "same frame number again");
        assert!(!o.accept(9, 1_030_000), "an old frame replayed");
        assert!(!o.accept(12, 1_010_000), "timestamp not moving");
        assert!(o.accept(15, 1_050_000), "lost frames in between are fine");
        // A timestamp 60 s ahead: dropped, unless it persists (QTM restarted its clock).
        assert!(!o.accept(16, 61_050_000));
        assert!(!o.accept(17, 61_060_000));
        assert!(o.accept(18, 61_070_000));
        assert!(o.accept(19, 61_080_000));
    }
}
