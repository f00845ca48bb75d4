//! `bench ipc`: round trips between two processes with a message the size of `VesselState`,
//! over iceoryx2 (event wake-up, and busy-poll), UDP loopback and TCP loopback (TCP_NODELAY),
//! in one run; p50 / p99 / p99.9 / max and the ratio of each to iceoryx2 with events. The
//! transports take turns in short passes, so the ratio is also taken per pass and given as a
//! median and spread over the passes.
//!
//! The parent spawns this same binary as the echo peer (`ipc-echo`), one per transport.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use serde::Serialize;
use shared_types::ipc::{self, BENCH_PING, BENCH_PONG};
use shared_types::time::monotonic_ns;
use shared_types::VesselState;

use crate::report::{ratios, Distribution, OverRounds, STABILITY_GOAL_PCT};

pub const PAYLOAD_BYTES: usize = std::mem::size_of::<VesselState>();

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Transport {
    Iceoryx2Event,
    Iceoryx2Poll,
    Udp,
    Tcp,
}

impl Transport {
    pub const ALL: [Transport; 4] = [
        Self::Iceoryx2Event,
        Self::Iceoryx2Poll,
        Self::Udp,
        Self::Tcp,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            Self::Iceoryx2Event => "iceoryx2-event",
            Self::Iceoryx2Poll => "iceoryx2-poll",
            Self::Udp => "udp",
            Self::Tcp => "tcp",
        }
    }
}

#[derive(Debug, Serialize)]
pub struct IpcResult {
    pub transport: Transport,
    pub payload_bytes: usize,
    pub round_trips: u64,
    pub pinned: bool,
    /// One round per this many µs; null: back to back.
    pub pace_us: Option<f64>,
    pub round_trip_us: Distribution,
    /// Ratio of the pooled distribution to iceoryx2-event's (p50, p99, p99.9, max).
    pub ratio_to_iceoryx2_event: [f64; 4],
    /// Each pass's round trips and ratio to that pass's iceoryx2-event.
    pub passes: Vec<IpcPass>,
    /// The per-pass ratios over the passes: median, quartiles, range, spread.
    pub ratio_over_passes: OverRounds,
}

/// How to start this binary's echo peer: `holdfast bench ipc-echo …` or `bench ipc-echo …`.
fn echo_command() -> anyhow::Result<Command> {
    bench_command("ipc-echo")
}

/// This executable's bench subcommand `sub` (`holdfast bench SUB`, or `bench SUB`).
pub(crate) fn bench_command(sub: &str) -> anyhow::Result<Command> {
    let exe = std::env::current_exe()?;
    let mut cmd = Command::new(&exe);
    if exe
        .file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with("holdfast"))
    {
        cmd.arg("bench");
    }
    cmd.arg(sub);
    Ok(cmd)
}

/// Where one side of a round trip runs: its core and SCHED_FIFO priority (None: the OS's
/// choice, SCHED_OTHER).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Placement {
    pub core: Option<usize>,
    pub priority: Option<i32>,
}

impl Placement {
    /// Applies to the calling thread and gives back what took effect; what the OS refuses (no
    /// root, no such core) is said on stderr and the measurement goes on without it.
    fn apply(&self, side: &str) -> Placement {
        let mut placed = Placement::default();
        if let Some(core) = self.core {
            match fixed_rate::realtime::pin_to_core(core) {
                Ok(()) => placed.core = Some(core),
                Err(e) => eprintln!("[bench] {side}: not pinned to core {core}: {e}"),
            }
        }
        if let Some(p) = self.priority {
            match fixed_rate::realtime::set_fifo(p) {
                Ok(()) => placed.priority = Some(p),
                Err(e) => eprintln!("[bench] {side}: no SCHED_FIFO {p}: {e}"),
            }
        }
        placed
    }

    /// `core=N|- priority=P|-`: how the echo peer tells its parent where it runs.
    fn to_words(self) -> String {
        let or_dash = |v: Option<String>| v.unwrap_or_else(|| "-".into());
        format!(
            "core={} priority={}",
            or_dash(self.core.map(|c| c.to_string())),
            or_dash(self.priority.map(|p| p.to_string()))
        )
    }

    fn from_words(line: &str) -> Placement {
        let field = |key: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(key))
                .and_then(|v| v.parse::<i64>().ok())
        };
        Placement {
            core: field("core=").and_then(|c| usize::try_from(c).ok()),
            priority: field("priority=").and_then(|p| i32::try_from(p).ok()),
        }
    }

    fn args(&self) -> Vec<String> {
        let mut a = Vec::new();
        if let Some(c) = self.core {
            a.extend(["--core".to_string(), c.to_string()]);
        }
        if let Some(p) = self.priority {
            a.extend(["--priority".to_string(), p.to_string()]);
        }
        a
    }
}

/// "core 1, FIFO 69", "any core".
impl std::fmt::Display for Placement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.core {
            Some(c) => write!(f, "core {c}")?,
            None => write!(f, "any core")?,
        }
        match self.priority {
            Some(p) => write!(f, ", FIFO {p}"),
            None => Ok(()),
        }
    }
}

/// A set of round trips: how many, how far apart (None: back to back), and where each side
/// runs.
#[derive(Debug, Clone, Copy)]
pub struct RoundTrips {
    pub transport: Transport,
    pub rounds: u64,
    /// One round trip per this period, as a loop of that rate would see its input: after a
    /// sleep, with caches and the wake-up path gone cold.
    pub pace: Option<Duration>,
    pub ping: Placement,
    pub echo: Placement,
}

struct Peer {
    child: Child,
    line: String,
    /// Where the peer runs, as it said.
    placed: Placement,
}

impl Drop for Peer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start_peer(t: Transport, prefix: &str, echo: Placement) -> anyhow::Result<Peer> {
    let mut cmd = echo_command()?;
    cmd.arg("--transport")
        .arg(t.name())
        .args(echo.args())
        .env(ipc::PREFIX_ENV, prefix)
        .stdout(Stdio::piped())
        .stdin(Stdio::null());
    let mut child = cmd.spawn()?;
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("piped")).read_line(&mut line)?;
    if !line.starts_with("ready") {
        anyhow::bail!(
            "echo peer for {} did not start: `{}`",
            t.name(),
            line.trim()
        );
    }
    let placed = Placement::from_words(&line);
    Ok(Peer {
        child,
        line,
        placed,
    })
}

/// The echo side (runs in the child process until its parent stops it).
pub fn echo(t: Transport, placement: Placement) -> anyhow::Result<()> {
    let placed = placement.apply("echo peer").to_words();
    match t {
        Transport::Iceoryx2Event | Transport::Iceoryx2Poll => {
            let config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
            let node = ipc::create_node("bench-echo", &config)?;
            let mut sub = BENCH_PING.subscriber(&node)?;
            let mut publ = BENCH_PONG.publisher(&node)?;
            println!("ready 0 {placed}");
            loop {
                if t == Transport::Iceoryx2Event {
                    sub.wait(Duration::from_secs(1))?;
                }
                if let Some(m) = sub.latest()? {
                    publ.publish(m)?;
                }
            }
        }
        Transport::Udp => {
            let sock = UdpSocket::bind("127.0.0.1:0")?;
            println!("ready {} {placed}", sock.local_addr()?.port());
            let mut buf = [0u8; PAYLOAD_BYTES];
            loop {
                let (n, from) = sock.recv_from(&mut buf)?;
                sock.send_to(&buf[..n], from)?;
            }
        }
        Transport::Tcp => {
            let l = TcpListener::bind("127.0.0.1:0")?;
            println!("ready {} {placed}", l.local_addr()?.port());
            let (mut s, _) = l.accept()?;
            s.set_nodelay(true)?;
            let mut buf = [0u8; PAYLOAD_BYTES];
            loop {
                match s.read_exact(&mut buf) {
                    // The parent has closed its side: the measurement is over.
                    Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(()),
                    r => r?,
                }
                s.write_all(&buf)?;
            }
        }
    }
}

fn port_of(peer: &Peer) -> anyhow::Result<u16> {
    Ok(peer
        .line
        .split_whitespace()
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("no port from peer"))?
        .parse()?)
}

/// One measured set of round trips, and where its two sides ran (what took effect, not what
/// was asked).
pub struct RoundTripRun {
    pub histogram: Histogram<u64>,
    pub ping: Placement,
    pub echo: Placement,
}

/// Runs `plan` from the calling thread (placed as `plan.ping` says) against an echo peer
/// process.
pub fn measure_one(plan: &RoundTrips) -> anyhow::Result<RoundTripRun> {
    let (t, rounds) = (plan.transport, plan.rounds);
    let prefix = format!("hfbench_{}_{}_", std::process::id(), t.name());
    let config = ipc::config_for_prefix(&prefix)?;
    let mut h = Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3)?;
    let warmup = if plan.pace.is_some() {
        2
    } else {
        (rounds / 10).max(10)
    };
    // The parent's ports exist before the peer starts, so no message is lost at start-up.
    let node = ipc::create_node("bench-ping", &config)?;
    let mut publ = BENCH_PING.publisher(&node)?;
    let mut sub = BENCH_PONG.subscriber(&node)?;
    let peer = start_peer(t, &prefix, plan.echo)?;
    let echo_placed = peer.placed;
    // Pinned only now: a child inherits its parent's one-core mask, and the OS then offers it
    // no other core to pin itself to.
    let ping_placed = plan.ping.apply("ping side");
    let mut msg = VesselState::default();
    let mut next_round = Instant::now();
    let mut pace = || {
        if let Some(p) = plan.pace {
            next_round += p;
            std::thread::sleep(next_round.saturating_duration_since(Instant::now()));
        }
    };
    match t {
        Transport::Iceoryx2Event | Transport::Iceoryx2Poll => {
            // Let the peer's subscriber connect.
            std::thread::sleep(Duration::from_millis(100));
            for k in 0..rounds + warmup {
                msg.header.vessel_time_s = k as f64;
                pace();
                let start = monotonic_ns();
                publ.publish(msg)?;
                let deadline = Instant::now() + Duration::from_secs(2);
                loop {
                    if t == Transport::Iceoryx2Event {
                        sub.wait(Duration::from_millis(100))?;
                    }
                    if let Some(back) = sub.latest()? {
                        if back.header.vessel_time_s == k as f64 {
                            break;
                        }
                    }
                    if Instant::now() > deadline {
                        anyhow::bail!("{}: no echo for message {k}", t.name());
                    }
                }
                if k >= warmup {
                    h.saturating_record((monotonic_ns() - start).max(1));
                }
            }
        }
        Transport::Udp => {
            let sock = UdpSocket::bind("127.0.0.1:0")?;
            sock.connect(("127.0.0.1", port_of(&peer)?))?;
            sock.set_read_timeout(Some(Duration::from_secs(2)))?;
            let mut buf = [0u8; PAYLOAD_BYTES];
            for k in 0..rounds + warmup {
                pace();
                let start = monotonic_ns();
                sock.send(&buf)?;
                sock.recv(&mut buf)?;
                if k >= warmup {
                    h.saturating_record((monotonic_ns() - start).max(1));
                }
            }
        }
        Transport::Tcp => {
            let mut s = TcpStream::connect(("127.0.0.1", port_of(&peer)?))?;
            s.set_nodelay(true)?;
            s.set_read_timeout(Some(Duration::from_secs(2)))?;
            let mut buf = [0u8; PAYLOAD_BYTES];
            for k in 0..rounds + warmup {
                pace();
                let start = monotonic_ns();
                s.write_all(&buf)?;
                s.read_exact(&mut buf)?;
                if k >= warmup {
                    h.saturating_record((monotonic_ns() - start).max(1));
                }
            }
        }
    }
    drop(peer);
    drop((publ, sub, node));
    let _ = ipc::remove_run_leftovers(&config);
    Ok(RoundTripRun {
        histogram: h,
        ping: ping_placed,
        echo: echo_placed,
    })
}

/// One pass of one transport.
#[derive(Debug, Serialize)]
pub struct IpcPass {
    pub round_trip_us: Distribution,
    /// Ratio to this pass's iceoryx2-event (p50, p99, p99.9, max).
    pub ratio_to_iceoryx2_event: [f64; 4],
}

/// `bench ipc`: every transport, back to back or one round per `pace`, in `passes` interleaved
/// passes (each pass: every transport in turn, its share of `rounds`); `pinned` puts this side
/// on core 0 and the echo on core 1.
pub fn measure(
    rounds: u64,
    passes: u64,
    pinned: bool,
    pace: Option<Duration>,
) -> anyhow::Result<Vec<IpcResult>> {
    let (ping, echo) = if pinned {
        (
            Placement {
                core: Some(0),
                priority: None,
            },
            Placement {
                core: Some(1),
                priority: None,
            },
        )
    } else {
        (Placement::default(), Placement::default())
    };
    let passes = passes.clamp(1, rounds.max(1));
    // Per transport: each pass's histogram.
    let mut hists: Vec<Vec<Histogram<u64>>> = Transport::ALL.iter().map(|_| Vec::new()).collect();
    for p in 0..passes {
        // The first `rounds % passes` passes take one more.
        let n = rounds / passes + u64::from(p < rounds % passes);
        for (k, t) in Transport::ALL.into_iter().enumerate() {
            hists[k].push(
                measure_one(&RoundTrips {
                    transport: t,
                    rounds: n,
                    pace,
                    ping,
                    echo,
                })?
                .histogram,
            );
        }
    }
    let pass_dists: Vec<Vec<Distribution>> = hists
        .iter()
        .map(|hs| hs.iter().map(Distribution::from_ns).collect())
        .collect();
    let pooled: Vec<Distribution> = hists
        .iter()
        .map(|hs| {
            let mut h = hs[0].clone();
            for x in &hs[1..] {
                h.add(x).expect("same bounds");
            }
            Distribution::from_ns(&h)
        })
        .collect();
    let mut out = Vec::new();
    for (k, t) in Transport::ALL.into_iter().enumerate() {
        let per_pass: Vec<IpcPass> = pass_dists[k]
            .iter()
            .zip(&pass_dists[0])
            .map(|(d, base)| IpcPass {
                round_trip_us: *d,
                ratio_to_iceoryx2_event: ratios(d, base),
            })
            .collect();
        let rows: Vec<[f64; 4]> = per_pass.iter().map(|p| p.ratio_to_iceoryx2_event).collect();
        out.push(IpcResult {
            transport: t,
            payload_bytes: PAYLOAD_BYTES,
            round_trips: pooled[k].count,
            pinned,
            pace_us: pace.map(|p| p.as_secs_f64() * 1e6),
            round_trip_us: pooled[k],
            ratio_to_iceoryx2_event: ratios(&pooled[k], &pooled[0]),
            ratio_over_passes: OverRounds::of(&rows).expect("at least one pass"),
            passes: per_pass,
        });
    }
    Ok(out)
}

pub fn table(r: &[IpcResult]) -> String {
    let mut s = format!(
        "round trip between two processes, {} B payload{}{}, {} interleaved passes (each pass: every transport in turn), µs (ratio to iceoryx2-event)\n",
        PAYLOAD_BYTES,
        if r.first().is_some_and(|x| x.pinned) {
            ", pinned to cores 0/1"
        } else {
            ""
        },
        match r.first().and_then(|x| x.pace_us) {
            Some(p) => format!(", one round per {p:.0} µs"),
            None => ", back to back".into(),
        },
        r.first().map_or(0, |x| x.passes.len()),
    );
    s += &format!(
        "pooled over the passes\n{:<16} {:>8} {:>16} {:>16} {:>16} {:>18}\n",
        "transport", "rounds", "p50", "p99", "p99.9", "max"
    );
    for x in r {
        let d = x.round_trip_us;
        let q = x.ratio_to_iceoryx2_event;
        s += &format!(
            "{:<16} {:>8} {:>16} {:>16} {:>16} {:>18}\n",
            x.transport.name(),
            x.round_trips,
            format!("{:.1} ({:.2}×)", d.p50, q[0]),
            format!("{:.1} ({:.2}×)", d.p99, q[1]),
            format!("{:.1} ({:.2}×)", d.p999, q[2]),
            format!("{:.1} ({:.2}×)", d.max, q[3]),
        );
    }
    s += &format!(
        "per-pass ratio to that pass's iceoryx2-event: median ±spread (half the interquartile range over the median), min–max\ngoal: a ratio stable from run to run, spread within ±{STABILITY_GOAL_PCT:.0} % of the median (p50, p99)\n"
    );
    s += &format!(
        "{:<16} {:>6} {:>17} {:>17} {:>17} {:>17}\n",
        "transport", "", "p50", "p99", "p99.9", "max"
    );
    for x in r.iter().skip(1) {
        let o = &x.ratio_over_passes;
        let goal = if o.stable(&[0, 1]) { "met" } else { "not met" };
        s += &format!(
            "{:<16} {:>6} {:>17} {:>17} {:>17} {:>17}  goal ±{STABILITY_GOAL_PCT:.0} % (p50, p99): {goal}\n",
            x.transport.name(),
            "median",
            format!("{:.2}× {}", o.median[0], o.spread_cell(0)),
            format!("{:.2}× {}", o.median[1], o.spread_cell(1)),
            format!("{:.2}× {}", o.median[2], o.spread_cell(2)),
            format!("{:.2}× {}", o.median[3], o.spread_cell(3)),
        );
        s += &format!(
            "{:<16} {:>6} {:>17} {:>17} {:>17} {:>17}\n",
            x.transport.name(),
            "range",
            o.range_cell(0),
            o.range_cell(1),
            o.range_cell(2),
            o.range_cell(3),
        );
    }
    s
}
