//! The hw-gateway process: the basin side of the platform.
//!
//! Threads, each with its own iceoryx2 node, sharing only atomics:
//! - QTM: TCP session + UDP frames → pose pipeline → publishes `VESSEL_STATE` (source basin).
//!   It never waits on PLC I/O.
//! - PLC: subscribes `THRUST_COMMAND`, runs the Modbus link at its rate, publishes
//!   `THRUSTER_FEEDBACK`.
//! - main: the fixed-rate loop that serves `THRUSTER_CONTROL` (operator enable / disable /
//!   reset) and publishes `LOOP_HEALTH`.
//!
//! Loss of the position reference, in tiers: a gap longer than `loss.stale_after_ms` republishes
//! the last pose flagged stale; longer than `loss.invalid_after_ms`, invalid; QTM events 2, 4,
//! 9, 12 and NoMoreData make it invalid at once.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use fixed_rate::health::HealthReporter;
use fixed_rate::{signals, FixedRateLoop, LoopArgs, LoopOptions, StopToken};
use shared_types::config::{Trigger, VesselConfig};
use shared_types::froude::FroudeScale;
use shared_types::ipc::{
    self, LOOP_HEALTH, THRUSTER_CONTROL, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE,
};
use shared_types::time::{age_s, monotonic_ns};
use shared_types::{
    feedback_flags, thruster_op, validity, write_fixed_str, StateSource, ThrusterControlResponse,
    ThrusterFeedback, VesselState,
};

use crate::config::GatewayConfig;
use crate::plc::link::{DropReason, OperatorState, PlcLink, PlcScaling, PlcSettings};
use crate::pose::{FrameMap, PoseTracker};
use crate::qtm::client::QtmSession;
use crate::qtm::packet::{self, Packet, REFERENCE_LOST_EVENTS};

pub const DEFAULT_RATE_HZ: f64 = 20.0;

#[derive(Debug, Clone, Args)]
pub struct GatewayArgs {
    #[command(flatten)]
    pub loop_args: LoopArgs,
    /// Vessel file.
    #[arg(long)]
    pub vessel: PathBuf,
    /// Gateway file (QTM, basin frame, scale, PLC).
    #[arg(long)]
    pub gateway_config: PathBuf,
    /// Override the QTM host:port of the gateway file (e.g. an emulator).
    #[arg(long)]
    pub qtm_addr: Option<SocketAddr>,
    /// Override the PLC host:port of the gateway file.
    #[arg(long)]
    pub plc_addr: Option<SocketAddr>,
}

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
pub struct FrameOrder {
    last: Option<(u32, u64)>,
    jumped_in_a_row: u32,
}

pub const MAX_TIMESTAMP_JUMP_US: u64 = 5_000_000;
pub const RESYNC_FRAMES: u32 = 3;

impl FrameOrder {
    /// True when the frame is to be used.
    pub fn accept(&mut self, frame: u32, timestamp_us: u64) -> bool {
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

fn qtm_thread(
    cfg: GatewayConfig,
    counters: Arc<QtmCounters>,
    stop: StopToken,
) -> anyhow::Result<()> {
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node("hw-gateway-qtm", &ipc_config)?;
    let mut states = VESSEL_STATE.publisher(&node)?;
    let scale = FroudeScale::new(cfg.scale.lambda, cfg.scale.gamma)?;
    let map = FrameMap::new(&cfg.basin_frame)?;
    let mut tracker = PoseTracker::new(map, scale, cfg.velocity.filter_s);
    let stale_after = Duration::from_millis(cfg.loss.stale_after_ms);
    let invalid_after = Duration::from_millis(cfg.loss.invalid_after_ms);
    let mut backoff = Duration::from_millis(250);
    let mut last_vessel_time = 0.0;
    while !stop.is_stopped() {
        let session = QtmSession::connect(
            &cfg.qtm.host,
            cfg.qtm.port,
            &cfg.qtm.body,
            cfg.qtm.rate_hz,
            Duration::from_millis(cfg.qtm.connect_timeout_ms),
        );
        let mut session = match session {
            Ok(s) => s,
            Err(e) => {
                eprintln!("[hw-gateway] {e}; retrying in {backoff:?}");
                states.publish(invalid_state(last_vessel_time))?;
                counters.published_invalid.fetch_add(1, Ordering::Relaxed);
                let until = Instant::now() + backoff;
                while Instant::now() < until && !stop.is_stopped() {
                    std::thread::sleep(Duration::from_millis(20));
                }
                backoff = (backoff * 2).min(Duration::from_secs(5));
                counters.reconnects.fetch_add(1, Ordering::Relaxed);
                continue;
            }
        };
        backoff = Duration::from_millis(250);
        let udp_port = session.udp.local_addr().map(|a| a.port()).unwrap_or(0);
        println!(
            "[hw-gateway] QTM session with {} (body `{}` index {} of {:?}), frames on UDP port {udp_port}",
            session.addr(),
            cfg.qtm.body,
            session.body_index,
            session.body_names
        );
        // Non-blocking UDP, woken by poll(2): each wake-up drains every queued datagram, so a
        // flood of garbage cannot starve the good frames behind it.
        session.udp.set_nonblocking(true).ok();
        let udp_fd = std::os::fd::AsRawFd::as_raw_fd(&session.udp);
        let wait_ms = stale_after.as_millis().clamp(1, 20) as i32;
        let mut buf = vec![0u8; 65536];
        let mut tcp_packets = Vec::new();
        let mut last_good = Instant::now();
        let mut last_state: Option<VesselState> = None;
        let mut lost = false;
        let mut order = FrameOrder::default();
        // The stream's source port, latched from its first frame: datagrams from the QTM host
        // but another port are not the stream.
        let mut stream_port: Option<u16> = None;
        let mut body_missing_reported = false;
        let mut last_gap_publish = Instant::now();
        let mut last_tcp_poll = Instant::now() - Duration::from_secs(1);
        'session: loop {
            if stop.is_stopped() {
                return Ok(());
            }
            if last_tcp_poll.elapsed() >= Duration::from_millis(10) {
                last_tcp_poll = Instant::now();
                tcp_packets.clear();
                if let Err(e) = session.poll_tcp(&mut tcp_packets) {
                    eprintln!("[hw-gateway] {e}: position reference lost, reconnecting");
                    states.publish(invalid_state(last_vessel_time))?;
                    counters.published_invalid.fetch_add(1, Ordering::Relaxed);
                    break;
                }
                for p in &tcp_packets {
                    match p {
                        Packet::Event(ev) if REFERENCE_LOST_EVENTS.contains(ev) => {
                            eprintln!("[hw-gateway] QTM event {ev}: position reference lost");
                            lost = true;
                        }
                        Packet::NoMoreData => lost = true,
                        Packet::Error(e) => eprintln!("[hw-gateway] QTM error: {e}"),
                        _ => {}
                    }
                }
            }
            if lost {
                states.publish(invalid_state(last_vessel_time))?;
                counters.published_invalid.fetch_add(1, Ordering::Relaxed);
                tracker.reset_velocity();
                lost = false;
                last_state = None;
                last_good = Instant::now() - invalid_after;
            }
            let mut pfd = libc::pollfd {
                fd: udp_fd,
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd for the duration of the call.
            unsafe { libc::poll(&mut pfd, 1, wait_ms) };
            loop {
                match session.udp.recv_from(&mut buf) {
                    Ok((n, from)) => {
                        // The measurement's time: when its datagram reached this host.
                        let received_ns = monotonic_ns();
                        counters.datagrams.fetch_add(1, Ordering::Relaxed);
                        if from.ip() != session.qtm_ip
                            || stream_port.is_some_and(|p| p != from.port())
                        {
                            counters.foreign.fetch_add(1, Ordering::Relaxed);
                            continue;
                        }
                        match packet::find_body(&buf[..n], session.body_index) {
                            Ok(Some(f)) if !order.accept(f.frame_number, f.timestamp_us) => {
                                counters.out_of_order.fetch_add(1, Ordering::Relaxed);
                            }
                            Ok(Some(f)) => {
                                stream_port.get_or_insert(from.port());
                                if body_missing_reported {
                                    eprintln!(
                                        "[hw-gateway] body `{}` is back in the frames",
                                        cfg.qtm.body
                                    );
                                    body_missing_reported = false;
                                }
                                match tracker.update(f.timestamp_us, &f.body) {
                                    Some(mut s) => {
                                        s.header.source_time_ns = received_ns;
                                        last_vessel_time = s.header.vessel_time_s;
                                        states.publish(s)?;
                                        counters.published_valid.fetch_add(1, Ordering::Relaxed);
                                        last_state = Some(s);
                                        last_good = Instant::now();
                                    }
                                    None => {
                                        counters.unseen.fetch_add(1, Ordering::Relaxed);
                                    }
                                }
                            }
                            Ok(None) => {
                                if packet::header(&buf[..n])
                                    .is_ok_and(|(_, k)| k == packet::packet_type::DATA)
                                {
                                    counters.body_missing.fetch_add(1, Ordering::Relaxed);
                                    if !body_missing_reported {
                                        eprintln!("[hw-gateway] frames arrive without body `{}` (index {}): not tracked, or the 6D component is not streamed", cfg.qtm.body, session.body_index);
                                        body_missing_reported = true;
                                    }
                                }
                            }
                            Err(_) => {
                                counters.parse_errors.fetch_add(1, Ordering::Relaxed);
                            }
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                    Err(e) => {
                        eprintln!("[hw-gateway] UDP receive failed: {e}; reconnecting");
                        break 'session;
                    }
                }
            }
            let gap = last_good.elapsed();
            if gap >= stale_after && last_gap_publish.elapsed() >= stale_after {
                last_gap_publish = Instant::now();
                match last_state {
                    Some(mut s) if gap < invalid_after => {
                        s.validity |= validity::STALE;
                        states.publish(s)?;
                        counters.published_stale.fetch_add(1, Ordering::Relaxed);
                    }
                    _ => {
                        states.publish(invalid_state(last_vessel_time))?;
                        counters.published_invalid.fetch_add(1, Ordering::Relaxed);
                        tracker.reset_velocity();
                        last_state = None;
                    }
                }
            }
        }
        counters.reconnects.fetch_add(1, Ordering::Relaxed);
    }
    Ok(())
}

fn plc_thread(
    cfg: GatewayConfig,
    vessel: VesselConfig,
    op: Arc<OperatorState>,
    stop: StopToken,
) -> anyhow::Result<(u64, u64, Option<String>)> {
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node("hw-gateway-plc", &ipc_config)?;
    let mut commands = THRUST_COMMAND.subscriber(&node)?;
    let mut feedback = THRUSTER_FEEDBACK.publisher(&node)?;
    let scale = FroudeScale::new(cfg.scale.lambda, cfg.scale.gamma)?;
    let mut scaling = PlcScaling::new(
        scale,
        &vessel.thrusters,
        cfg.plc.thruster.clone(),
        cfg.scale.model_water_density_kg_m3,
    )?;
    let mut link = PlcLink::new(PlcSettings {
        host: cfg.plc.host.clone(),
        port: cfg.plc.port,
        unit: cfg.plc.unit,
        timeout: Duration::from_millis(cfg.plc.timeout_ms),
        map: cfg.plc.map.clone(),
        calibration: cfg.plc.thruster.clone(),
        model_water_density: cfg.scale.model_water_density_kg_m3,
        command_timeout: Duration::from_millis(cfg.plc.command_timeout_ms),
    });
    // The registers are written when a command arrives (the loop is triggered by its input);
    // while commands stay away the loop keeps the PLC rate, so the heartbeat goes on and a
    // stopped controller becomes zero rpm (below), and a stopped gateway trips the watchdog.
    let period = Duration::from_secs_f64(1.0 / cfg.plc.rate_hz);
    let mut options = LoopOptions::plain("hw-gateway-plc", period);
    options.trigger = Trigger::State;
    options.stop = stop;
    let mut rt = FixedRateLoop::start(&options)?;
    let mut health = HealthReporter::new(LOOP_HEALTH.publisher(&node)?, rt.period_ns(), 1.0);
    let mut latest: Option<shared_types::ThrustCommand> = None;
    let mut reported = false;
    let mut cycles = shared_types::time::ChangeWatch::default();
    let mut commands_stopped = false;
    let mut last_woke_ns: Option<u64> = None;
    loop {
        let tick = rt.wait_for_input(|timeout| {
            commands.wait(timeout)?;
            Ok::<_, ipc::IpcError>(commands.latest()?.map(|c| {
                latest = Some(c);
                c.header.host_time_ns
            }))
        })?;
        let Some(tick) = tick else { break };
        // Rate limits act over the time since the last write (cycles are not evenly spaced).
        let dt = last_woke_ns
            .map(|w| (tick.woke_ns - w) as f64 * 1e-9)
            .unwrap_or(period.as_secs_f64())
            .min(2.0 * period.as_secs_f64());
        last_woke_ns = Some(tick.woke_ns);
        // Old, frozen (the controller cycle stopped moving) or malformed commands become zero
        // rpm.
        let now = monotonic_ns();
        let timeout = link.command_timeout().as_secs_f64();
        let live = latest.is_some_and(|c| {
            age_s(c.header.host_time_ns, now) <= timeout
                && cycles.observe(c.controller_cycle, now) <= timeout
        });
        if latest.is_some() && live == commands_stopped {
            commands_stopped = !live;
            if commands_stopped {
                eprintln!("[hw-gateway] ALARM: thrust commands stopped or froze (older than {} ms): zero rpm", link.command_timeout().as_millis());
            } else {
                eprintln!("[hw-gateway] thrust commands are back");
            }
        }
        let usable = latest.filter(|c| {
            let n = c.thruster_count as usize;
            live && n == vessel.thrusters.len()
                && c.thrust_n[..n]
                    .iter()
                    .chain(&c.azimuth_rad[..n])
                    .all(|v| v.is_finite())
        });
        match link.cycle(&mut scaling, usable.as_ref(), &op, dt) {
            Ok(mut f) => {
                reported = false;
                f.header.vessel_time_s = usable.map(|c| c.header.vessel_time_s).unwrap_or(0.0);
                // The write derives from the command's measurement (the QTM frame).
                f.header.source_time_ns = usable.map(|c| c.header.source_time_ns).unwrap_or(0);
                f.command_host_ns = usable.map(|c| c.header.host_time_ns).unwrap_or(0);
                if usable.is_none() {
                    f.written_ns = 0;
                }
                feedback.publish(f)?;
            }
            Err(e) => {
                op.link_up.store(false, Ordering::SeqCst);
                op.drop_enable(DropReason::LinkLost);
                op.feedback_cycles.fetch_add(1, Ordering::SeqCst);
                if !reported {
                    eprintln!("[hw-gateway] {e}");
                    reported = true;
                }
                let f = ThrusterFeedback {
                    thruster_count: vessel.thrusters.len() as u32,
                    flags: feedback_flags::LINK_LOST,
                    ..Default::default()
                };
                feedback.publish(f)?;
            }
        }
        health.cycle(&rt, latest.map(|c| c.header.vessel_time_s).unwrap_or(0.0))?;
    }
    rt.finish_cycle();
    let dt = period.as_secs_f64();
    // Orderly stop: zero rpm and no enable bit on the PLC before the gateway exits.
    match link.stop(&mut scaling, &op, 5, dt) {
        Ok(()) => println!("[hw-gateway] orderly stop: zero rpm written and every enable bit cleared on the PLC"),
        Err(e) => eprintln!("[hw-gateway] orderly stop: could not write zero rpm to the PLC ({e}); its watchdog will stop the thrusters"),
    }
    Ok((
        link.transactions,
        link.failures,
        link.last_error.as_ref().map(|e| e.to_string()),
    ))
}

pub fn run(args: &GatewayArgs) -> anyhow::Result<()> {
    let options = args.loop_args.options("hw-gateway", DEFAULT_RATE_HZ)?;
    let vessel = VesselConfig::load(&args.vessel)?;
    let mut cfg = GatewayConfig::load(&args.gateway_config)?;
    if let Some(a) = args.qtm_addr {
        (cfg.qtm.host, cfg.qtm.port) = (a.ip().to_string(), a.port());
    }
    if let Some(a) = args.plc_addr {
        (cfg.plc.host, cfg.plc.port) = (a.ip().to_string(), a.port());
    }
    // Validate the PLC side before starting anything.
    PlcScaling::new(
        FroudeScale::new(cfg.scale.lambda, cfg.scale.gamma)?,
        &vessel.thrusters,
        cfg.plc.thruster.clone(),
        cfg.scale.model_water_density_kg_m3,
    )
    .map_err(|e| anyhow::anyhow!("{}: plc.thruster: {e}", args.gateway_config.display()))?;
    signals::install_stop_handlers();
    let counters = Arc::new(QtmCounters::default());
    let op = Arc::new(OperatorState::default());
    let qtm = {
        let (cfg, counters, stop) = (cfg.clone(), counters.clone(), options.stop.clone());
        std::thread::Builder::new()
            .name("qtm".into())
            .spawn(move || qtm_thread(cfg, counters, stop))?
    };
    let plc = {
        let (cfg, vessel, op) = (cfg.clone(), vessel.clone(), op.clone());
        let stop = options.stop.clone();
        std::thread::Builder::new()
            .name("plc".into())
            .spawn(move || plc_thread(cfg, vessel, op, stop))?
    };
    println!(
        "[{}] λ = {}, γ = {}; QTM {}:{} body `{}`; PLC {}:{}; thrusters disabled: a PLC starts with its watchdog tripped, so `holdfast thrusters reset`, then `holdfast thrusters enable`",
        options.name, cfg.scale.lambda, cfg.scale.gamma, cfg.qtm.host, cfg.qtm.port, cfg.qtm.body, cfg.plc.host, cfg.plc.port
    );
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node(&options.name, &ipc_config)?;
    let control = THRUSTER_CONTROL.server(&node)?;
    let mut rt = FixedRateLoop::start(&options)?;
    let mut health = HealthReporter::new(LOOP_HEALTH.publisher(&node)?, rt.period_ns(), 1.0);
    let mut result: anyhow::Result<()> = Ok(());
    while let Some(_tick) = rt.wait() {
        let served = control.serve(|req| {
            let mut r = ThrusterControlResponse {
                status: 0,
                ..Default::default()
            };
            match req.op {
                thruster_op::ENABLE => match op.enable_refusal() {
                    Some(why) => {
                        r.status = 1;
                        write_fixed_str(&mut r.detail, why);
                    }
                    None => {
                        op.dropped.store(0, Ordering::SeqCst);
                        op.enable.store(true, Ordering::SeqCst)
                    }
                },
                thruster_op::DISABLE => op.enable.store(false, Ordering::SeqCst),
                thruster_op::RESET => op.reset_requested.store(true, Ordering::SeqCst),
                thruster_op::STATUS => {
                    if let Some(d) = DropReason::from_raw(op.dropped.load(Ordering::SeqCst)) {
                        write_fixed_str(&mut r.detail, d.text());
                    }
                }
                _ => {
                    r.status = 1;
                    write_fixed_str(&mut r.detail, "unknown operation");
                }
            }
            r.feedback_cycles = op.feedback_cycles.load(Ordering::SeqCst);
            r.enable_requested = op.enable.load(Ordering::SeqCst) as u32;
            r.link_up = op.link_up.load(Ordering::SeqCst) as u32;
            r.plc_status = op.plc_status.load(Ordering::SeqCst);
            r
        });
        if let Err(e) = served.map(|_| ()).and_then(|_| health.cycle(&rt, 0.0)) {
            result = Err(e.into());
            break;
        }
        if qtm.is_finished() || plc.is_finished() {
            break;
        }
    }
    rt.finish_cycle();
    // The gateway's three loops share one token: the QTM and PLC threads stop with this one.
    options.stop.stop();
    let qtm_result = qtm
        .join()
        .map_err(|_| anyhow::anyhow!("QTM thread panicked"))?;
    let plc_result = plc
        .join()
        .map_err(|_| anyhow::anyhow!("PLC thread panicked"))?;
    println!("{}", rt.summary());
    let c = &counters;
    println!(
        "[{}] QTM: {} datagrams, {} malformed, {} not from the QTM stream, {} out of order or replayed, {} without the body, {} frames with the body unseen; states published: {} valid, {} stale, {} invalid; {} reconnects",
        options.name,
        c.datagrams.load(Ordering::Relaxed),
        c.parse_errors.load(Ordering::Relaxed),
        c.foreign.load(Ordering::Relaxed),
        c.out_of_order.load(Ordering::Relaxed),
        c.body_missing.load(Ordering::Relaxed),
        c.unseen.load(Ordering::Relaxed),
        c.published_valid.load(Ordering::Relaxed),
        c.published_stale.load(Ordering::Relaxed),
        c.published_invalid.load(Ordering::Relaxed),
        c.reconnects.load(Ordering::Relaxed)
    );
    qtm_result.context("QTM thread")?;
    let (ok, failed, last) = plc_result.context("PLC thread")?;
    println!(
        "[{}] PLC: {ok} transactions, {failed} failures{}",
        options.name,
        last.map(|l| format!(" (last: {l})")).unwrap_or_default()
    );
    result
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
