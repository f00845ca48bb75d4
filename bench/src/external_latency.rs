//! `bench external`: the external-stage round trip as the controller does it
//! ([`controller::stage::external::IpcLink::exchange`]: request out, exact wait for the reply
//! to its cycle), against a Rust server process and the Python example server, beside the raw
//! iceoryx2 round trip (`bench ipc`'s event ping-pong) measured in the same run.
//! Goals (issue "Your algorithm in any language"): Rust ≤ 2× raw; Python p99 ≤ 1 ms.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use controller::stage::external::{Exchange, ExternalLink, IpcLink, Waiting};
use hdrhistogram::Histogram;
use serde::Serialize;
use shared_types::ipc;
use shared_types::{external_stage, StageReply, StageRequest};

use crate::ipc_latency::{bench_command, measure_one, Placement, RoundTrips, Transport};

#[derive(Debug, Clone, Serialize)]
pub struct ExternalResult {
    pub what: String,
    pub rounds: u64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    /// Exchanges that did not get their reply within the budget.
    pub failed: u64,
}

fn result(what: &str, h: &Histogram<u64>, failed: u64) -> ExternalResult {
    ExternalResult {
        what: what.into(),
        rounds: h.len(),
        p50_us: h.value_at_quantile(0.5) as f64 / 1e3,
        p99_us: h.value_at_quantile(0.99) as f64 / 1e3,
        max_us: h.max() as f64 / 1e3,
        failed,
    }
}

struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The Rust stage server (runs in the child process until stopped): a PD on the pose error.
pub fn serve() -> anyhow::Result<()> {
    let config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node("bench-stage-server", &config)?;
    let mut requests = ipc::MOTION_STAGE_REQUEST.subscriber(&node)?;
    let mut replies = ipc::MOTION_STAGE_REPLY.publisher(&node)?;
    replies.publish(StageReply {
        stage: external_stage::MOTION_CONTROLLER,
        ..Default::default()
    })?;
    println!("ready");
    loop {
        requests.wait(Duration::from_millis(250))?;
        let mut asked = None;
        requests.drain(|r| asked = Some(*r))?;
        let reply = match asked {
            Some(r) => StageReply {
                cycle: r.cycle,
                stage: r.stage,
                thruster_count: r.thruster_count,
                tau: [0, 1, 2].map(|k| -1e5 * (r.pose[k] - r.reference_position[k])),
                ..Default::default()
            },
            None => StageReply {
                stage: external_stage::MOTION_CONTROLLER,
                ..Default::default()
            },
        };
        replies.publish(reply)?;
    }
}

fn wait_ready(child: &mut Child, link: &mut IpcLink, what: &str) -> anyhow::Result<()> {
    let end = Instant::now() + Duration::from_secs(20);
    while !link.alive() {
        if let Some(s) = child.try_wait()? {
            anyhow::bail!("{what} exited before it was ready: {s}");
        }
        if Instant::now() > end {
            anyhow::bail!("{what}: no heartbeat within 20 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}

/// `rounds` exchanges through the controller's own link against `server`, one per `pace`.
fn exchanges(
    mut server: Child,
    prefix: &str,
    rounds: u64,
    pace: Duration,
    what: &str,
) -> anyhow::Result<ExternalResult> {
    let config = ipc::config_for_prefix(prefix)?;
    let node = ipc::create_node("bench-stage-client", &config)?;
    let mut link = IpcLink::open(&node, external_stage::MOTION_CONTROLLER, Waiting::Budget)?;
    wait_ready(&mut server, &mut link, what)?;
    let _server = Server(server);
    let mut h = Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3)?;
    let mut failed = 0;
    let warmup = 20;
    let mut next = Instant::now();
    for k in 1..=rounds + warmup {
        next += pace;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
        let request = StageRequest {
            cycle: k,
            stage: external_stage::MOTION_CONTROLLER,
            pose: [1.0, -2.0, 0.01],
            budget_s: 0.02,
            ..Default::default()
        };
        let start = shared_types::time::monotonic_ns();
        let ok = matches!(
            link.exchange(&request, Duration::from_millis(20)),
            Exchange::Reply(_)
        );
        let ns = shared_types::time::monotonic_ns() - start;
        if k > warmup {
            if ok {
                h.saturating_record(ns.max(1));
            } else {
                failed += 1;
            }
        }
    }
    Ok(result(what, &h, failed))
}

/// The raw round trip, the Rust server and (when `python` is given) the Python example.
pub fn measure(
    rounds: u64,
    pace: Duration,
    python: Option<&str>,
) -> anyhow::Result<Vec<ExternalResult>> {
    let mut out = Vec::new();
    let raw = measure_one(&RoundTrips {
        transport: Transport::Iceoryx2Event,
        rounds,
        pace: Some(pace),
        ping: Placement::default(),
        echo: Placement::default(),
    })?
    .histogram;
    out.push(result("raw iceoryx2 round trip (event ping-pong)", &raw, 0));

    let prefix = format!("hfbench_ext_{}_", std::process::id());
    let mut child = bench_command("stage-server")?
        .env(ipc::PREFIX_ENV, &prefix)
        .stdout(Stdio::piped())
        .stdin(Stdio::null())
        .spawn()?;
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("piped")).read_line(&mut line)?;
    out.push(exchanges(
        child,
        &prefix,
        rounds,
        pace,
        "external stage, Rust server",
    )?);

    if let Some(py) = python {
        let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../python/examples/pd_controller.py");
        let prefix = format!("hfbench_extpy_{}_", std::process::id());
        let child = Command::new(py)
            .arg(&example)
            .env(ipc::PREFIX_ENV, &prefix)
            .stdout(Stdio::null())
            .stdin(Stdio::null())
            .spawn()
            .map_err(|e| anyhow::anyhow!("starting {py} {}: {e}", example.display()))?;
        out.push(exchanges(
            child,
            &prefix,
            rounds,
            pace,
            "external stage, Python server",
        )?);
        let _ = ipc::remove_run_leftovers(&ipc::config_for_prefix(&prefix)?);
    }
    let _ = ipc::remove_run_leftovers(&ipc::config_for_prefix(&prefix)?);
    Ok(out)
}

/// The figures beside their goals.
pub fn table(r: &[ExternalResult]) -> String {
    let mut s = String::from(
        "| round trip | rounds | p50 (µs) | p99 (µs) | max (µs) | failed | goal |\n|---|---|---|---|---|---|---|\n",
    );
    let raw_p50 = r.first().map(|x| x.p50_us).unwrap_or(f64::NAN);
    for x in r {
        let goal = if x.what.contains("Rust") {
            format!("p50 ≤ 2× raw: {:.2}×", x.p50_us / raw_p50)
        } else if x.what.contains("Python") {
            format!(
                "p99 ≤ 1000 µs: {}",
                if x.p99_us <= 1000.0 { "met" } else { "not met" }
            )
        } else {
            "reference".into()
        };
        s += &format!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {} | {goal} |\n",
            x.what, x.rounds, x.p50_us, x.p99_us, x.max_us, x.failed
        );
    }
    s
}
