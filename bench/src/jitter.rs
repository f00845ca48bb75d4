//! `bench jitter`: the project's own fixed-rate runtime ([`fixed_rate::FixedRateLoop`]) at a
//! given rate for each option combination, beside cyclictest (rt-tests) at the same interval in
//! the same run: wake-up lateness p50 / p99 / p99.9 / max and the ratio of each to cyclictest.

use std::process::Command;
use std::time::Duration;

use fixed_rate::{FixedRateLoop, LoopOptions};
use hdrhistogram::Histogram;
use serde::Serialize;

use crate::report::Distribution;

#[derive(Debug, Clone, Serialize)]
pub struct LoopCase {
    pub label: String,
    pub rate_hz: f64,
    pub fifo_priority: Option<i32>,
    pub pinned_core: Option<usize>,
    pub spin_margin_us: u64,
    pub cpu_dma_latency: bool,
}

#[derive(Debug, Serialize)]
pub struct JitterResult {
    pub case: LoopCase,
    pub seconds: f64,
    pub lateness_us: Distribution,
    pub compute_us: Distribution,
    pub deadline_misses: u64,
    /// What the OS granted / refused.
    pub realtime: String,
    /// Ratio to cyclictest at the same interval (p50, p99, p99.9, max); None without cyclictest.
    pub ratio_to_cyclictest: Option<[f64; 4]>,
}

#[derive(Debug, Serialize)]
pub struct CyclictestResult {
    pub interval_us: u64,
    pub seconds: f64,
    pub lateness_us: Distribution,
    pub command: String,
}

#[derive(Debug, Serialize)]
pub struct JitterReport {
    pub results: Vec<JitterResult>,
    /// cyclictest at each distinct interval, or why it is missing.
    pub cyclictest: Vec<CyclictestResult>,
    pub cyclictest_missing: Option<String>,
}

/// The default cases: plain, FIFO + pinned, + spin, + cpu_dma_latency at `rate_hz`; FIFO +
/// pinned at the basin controller rate. With `all`, every combination at `rate_hz`.
pub fn cases(rate_hz: f64, basin_rate_hz: f64, all: bool) -> Vec<LoopCase> {
    let case = |rate_hz, fifo: bool, pin: bool, spin: u64, dma: bool| {
        let mut label = String::from(if fifo { "FIFO 80" } else { "OTHER" });
        label += if pin { " pinned" } else { " unpinned" };
        if spin > 0 {
            label += &format!(" spin {spin}µs");
        }
        if dma {
            label += " dma0";
        }
        LoopCase {
            label,
            rate_hz,
            fifo_priority: fifo.then_some(80),
            pinned_core: pin.then_some(1),
            spin_margin_us: spin,
            cpu_dma_latency: dma,
        }
    };
    if all {
        let mut v = Vec::new();
        for fifo in [false, true] {
            for pin in [false, true] {
                for spin in [0, 50] {
                    for dma in [false, true] {
                        v.push(case(rate_hz, fifo, pin, spin, dma));
                    }
                }
            }
        }
        v.push(case(basin_rate_hz, true, true, 0, false));
        v
    } else {
        // cyclictest holds /dev/cpu_dma_latency at 0 by default: the dma0 rows are the
        // like-for-like comparison.
        vec![
            case(rate_hz, false, false, 0, false),
            case(rate_hz, true, true, 0, false),
            case(rate_hz, true, true, 0, true),
            case(rate_hz, true, true, 50, true),
            case(basin_rate_hz, true, true, 0, true),
        ]
    }
}

/// Runs one case for `seconds` on a fresh thread (priority and pinning are per thread).
pub fn run_case(
    case: &LoopCase,
    seconds: f64,
) -> anyhow::Result<(Distribution, Distribution, u64, String)> {
    let case = case.clone();
    std::thread::spawn(move || -> anyhow::Result<_> {
        let period = Duration::from_secs_f64(1.0 / case.rate_hz);
        let spin = Duration::from_micros(case.spin_margin_us).min(period / 2);
        let options = LoopOptions {
            name: format!("jitter {}", case.label),
            period,
            spin_margin: spin,
            core: case.pinned_core.filter(|c| *c < crate::cores()),
            priority: case.fifo_priority,
            lock_memory: case.fifo_priority.is_some(),
            cpu_dma_latency: case.cpu_dma_latency,
            trigger: shared_types::config::Trigger::Clock,
            stop: fixed_rate::StopToken::new(),
        };
        let mut l = FixedRateLoop::start(&options)?;
        let cycles = (seconds * case.rate_hz).ceil() as u64;
        while let Some(t) = l.wait() {
            if t.cycle >= cycles {
                break;
            }
        }
        l.finish_cycle();
        let summary = l.summary();
        let s = l.stats();
        Ok((
            Distribution::from_ns(&s.lateness_ns),
            Distribution::from_ns(&s.compute_ns),
            s.deadline_misses,
            summary.realtime,
        ))
    })
    .join()
    .map_err(|_| anyhow::anyhow!("jitter thread panicked"))?
}

/// Why the cyclictest reference could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum CyclictestError {
    #[error("cyclictest not runnable ({0}): install it with `apt-get install rt-tests` to see the machine's own floor beside these numbers")]
    NotRunnable(std::io::Error),
    #[error("cyclictest failed: {0}")]
    Failed(String),
    #[error("cyclictest printed no histogram")]
    NoHistogram,
}

/// Runs cyclictest at `interval_us` for `seconds`; Err says why it could not.
pub fn run_cyclictest(interval_us: u64, seconds: f64) -> Result<CyclictestResult, CyclictestError> {
    let secs = seconds.ceil().max(1.0) as u64;
    let core = 1.min(crate::cores() - 1);
    let args = [
        "-m".to_string(),
        "-p".into(),
        "80".into(),
        "-i".into(),
        interval_us.to_string(),
        "-a".into(),
        core.to_string(),
        "-h".into(),
        "20000".into(),
        "-q".into(),
        "-D".into(),
        secs.to_string(),
    ];
    let out = Command::new("cyclictest")
        .args(&args)
        .output()
        .map_err(CyclictestError::NotRunnable)?;
    if !out.status.success() {
        return Err(CyclictestError::Failed(
            String::from_utf8_lossy(&out.stderr).trim().to_string(),
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let lateness_us = parse_cyclictest_histogram(&text).ok_or(CyclictestError::NoHistogram)?;
    Ok(CyclictestResult {
        interval_us,
        seconds: secs as f64,
        lateness_us,
        command: format!("cyclictest {}", args.join(" ")),
    })
}

/// Percentiles from cyclictest's `-h` output (µs bins; overflows counted at the reported max).
pub fn parse_cyclictest_histogram(text: &str) -> Option<Distribution> {
    let mut h = Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3).ok()?;
    let mut max_us = 0u64;
    let mut overflows = 0u64;
    for line in text.lines() {
        let line = line.trim();
        if let Some(v) = line.strip_prefix("# Max Latencies:") {
            max_us = v
                .split_whitespace()
                .filter_map(|x| x.parse::<u64>().ok())
                .max()
                .unwrap_or(0);
        } else if let Some(v) = line.strip_prefix("# Histogram Overflows:") {
            overflows = v
                .split_whitespace()
                .filter_map(|x| x.parse::<u64>().ok())
                .sum();
        } else if !line.starts_with('#') {
            let mut it = line.split_whitespace();
            if let (Some(bin), Some(count)) = (it.next(), it.next()) {
                if let (Ok(bin), Ok(count)) = (bin.parse::<u64>(), count.parse::<u64>()) {
                    if count > 0 {
                        h.saturating_record_n((bin * 1000).max(1), count);
                    }
                }
            }
        }
    }
    if overflows > 0 && max_us > 0 {
        h.saturating_record_n(max_us * 1000, overflows);
    }
    if h.is_empty() {
        return None;
    }
    let mut d = Distribution::from_ns(&h);
    if max_us > 0 {
        d.max = max_us as f64;
    }
    Some(d)
}

pub fn measure(
    rate_hz: f64,
    basin_rate_hz: f64,
    seconds: f64,
    all: bool,
) -> anyhow::Result<JitterReport> {
    let cases = cases(rate_hz, basin_rate_hz, all);
    let mut cyclic = Vec::new();
    let mut missing = None;
    let mut intervals: Vec<u64> = cases
        .iter()
        .map(|c| (1e6 / c.rate_hz).round() as u64)
        .collect();
    intervals.dedup();
    for i in &intervals {
        match run_cyclictest(*i, seconds) {
            Ok(r) => cyclic.push(r),
            Err(why) => {
                missing = Some(why.to_string());
                break;
            }
        }
    }
    let mut results = Vec::new();
    for case in cases {
        let (lateness, compute, misses, realtime) = run_case(&case, seconds)?;
        let interval = (1e6 / case.rate_hz).round() as u64;
        let ratio = cyclic.iter().find(|c| c.interval_us == interval).map(|c| {
            let r = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
            [
                r(lateness.p50, c.lateness_us.p50),
                r(lateness.p99, c.lateness_us.p99),
                r(lateness.p999, c.lateness_us.p999),
                r(lateness.max, c.lateness_us.max),
            ]
        });
        results.push(JitterResult {
            case,
            seconds,
            lateness_us: lateness,
            compute_us: compute,
            deadline_misses: misses,
            realtime,
            ratio_to_cyclictest: ratio,
        });
    }
    Ok(JitterReport {
        results,
        cyclictest: cyclic,
        cyclictest_missing: missing,
    })
}

pub fn table(r: &JitterReport) -> String {
    let mut s =
        String::from("loop wake-up lateness, µs (ratio to cyclictest at the same interval)\n");
    s += &format!(
        "{:<38} {:>8} {:>16} {:>16} {:>16} {:>18} {:>7}\n",
        "loop", "rate Hz", "p50", "p99", "p99.9", "max", "misses"
    );
    for c in &r.cyclictest {
        s += &format!(
            "{:<38} {:>8.1} {:>16.1} {:>16.1} {:>16.1} {:>18.1} {:>7}\n",
            format!("cyclictest -m -p 80 -i {}", c.interval_us),
            1e6 / c.interval_us as f64,
            c.lateness_us.p50,
            c.lateness_us.p99,
            c.lateness_us.p999,
            c.lateness_us.max,
            "-"
        );
    }
    for j in &r.results {
        let cell = |v: f64, k: usize| match j.ratio_to_cyclictest {
            Some(q) => format!("{v:.1} ({:.2}×)", q[k]),
            None => format!("{v:.1}"),
        };
        s += &format!(
            "{:<38} {:>8.1} {:>16} {:>16} {:>16} {:>18} {:>7}\n",
            format!("holdfast {}", j.case.label),
            j.case.rate_hz,
            cell(j.lateness_us.p50, 0),
            cell(j.lateness_us.p99, 1),
            cell(j.lateness_us.p999, 2),
            cell(j.lateness_us.max, 3),
            j.deadline_misses
        );
    }
    if !r.cyclictest.is_empty() {
        s += "cyclictest holds /dev/cpu_dma_latency at 0 (as the dma0 rows do); samples: cyclictest 1 per interval, holdfast 1 per cycle\n";
    }
    if let Some(why) = &r.cyclictest_missing {
        s += &format!("no reference: {why}\n");
    }
    let refused: Vec<_> = r
        .results
        .iter()
        .filter(|j| j.realtime.contains("refused"))
        .map(|j| format!("{}: {}", j.case.label, j.realtime))
        .collect();
    for line in refused {
        s += &format!("note: {line}\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_cyclictest_histogram_with_overflows() {
        let text = "# Histogram\n000010 000090\n000020 000009\n000030 000000\n# Total: 000000100\n# Min Latencies: 00010\n# Max Latencies: 04000\n# Histogram Overflows: 00001\n";
        let d = parse_cyclictest_histogram(text).unwrap();
        assert_eq!(d.count, 100);
        assert!((d.p50 - 10.0).abs() < 0.1, "{d:?}");
        assert!((d.p99 - 20.0).abs() < 0.1, "{d:?}");
        assert_eq!(d.max, 4000.0);
        assert!(parse_cyclictest_histogram("# nothing\n").is_none());
    }
}
