//! `bench jitter`: the project's own fixed-rate runtime ([`fixed_rate::FixedRateLoop`]) at a
//! given rate for each option combination, beside cyclictest (rt-tests) at the same interval in
//! the same run: wake-up lateness p50 / p99 / p99.9 / max and the ratio of each to cyclictest.
//!
//! The run is cut into short interleaved rounds (each round: cyclictest at every interval, then
//! every case), so noise from the rest of the host falls on the reference and the cases alike.
//! Each case's ratio is taken per round, to that round's cyclictest, and summed up over the
//! rounds as a median and a spread; the pooled distributions are given too.

use std::process::Command;
use std::time::Duration;

use fixed_rate::{FixedRateLoop, LoopOptions};
use hdrhistogram::Histogram;
use serde::Serialize;

use crate::report::{ratios, Distribution, OverRounds, STABILITY_GOAL_PCT};

/// What `bench jitter` aims for, printed with its figures.
pub const GOAL: &str = "a ratio to cyclictest that is stable from run to run: the spread of the per-round p99 and p99.9 ratios (half their interquartile range) within ±25 % of their median";

/// The columns the goal is about: p99 and p99.9.
const GOAL_COLUMNS: [usize; 2] = [1, 2];

#[derive(Debug, Clone, Serialize)]
pub struct LoopCase {
    pub label: String,
    pub rate_hz: f64,
    pub fifo_priority: Option<i32>,
    pub pinned_core: Option<usize>,
    pub spin_margin_us: u64,
    pub cpu_dma_latency: bool,
}

impl LoopCase {
    /// "holdfast FIFO 80 pinned @ 1000.0 Hz": the label alone repeats across rates.
    pub fn name(&self) -> String {
        format!("holdfast {} @ {:.1} Hz", self.label, self.rate_hz)
    }

    fn interval_us(&self) -> u64 {
        (1e6 / self.rate_hz).round() as u64
    }
}

/// One round of one case.
#[derive(Debug, Serialize)]
pub struct CaseRound {
    pub lateness_us: Distribution,
    pub deadline_misses: u64,
    /// Ratio to this round's cyclictest at the same interval (p50, p99, p99.9, max); None
    /// without cyclictest.
    pub ratio_to_cyclictest: Option<[f64; 4]>,
}

#[derive(Debug, Serialize)]
pub struct JitterResult {
    pub case: LoopCase,
    /// In all, over the rounds.
    pub seconds: f64,
    /// Pooled over the rounds.
    pub lateness_us: Distribution,
    pub compute_us: Distribution,
    pub deadline_misses: u64,
    /// What the OS granted / refused.
    pub realtime: String,
    /// Ratio of the pooled distribution to cyclictest's pooled one at the same interval (p50,
    /// p99, p99.9, max); None without cyclictest.
    pub ratio_to_cyclictest: Option<[f64; 4]>,
    pub rounds: Vec<CaseRound>,
    /// The per-round ratios over the rounds: median, quartiles, range, spread; None without
    /// cyclictest.
    pub ratio_over_rounds: Option<OverRounds>,
    /// The per-round lateness percentiles (µs) over the rounds.
    pub lateness_over_rounds: OverRounds,
    /// Whether the p99 and p99.9 ratio spreads are within the goal; None without cyclictest.
    pub goal_met: Option<bool>,
}

#[derive(Debug, Serialize)]
pub struct CyclictestResult {
    pub interval_us: u64,
    /// In all, over the rounds.
    pub seconds: f64,
    /// Pooled over the rounds.
    pub lateness_us: Distribution,
    /// One round's command.
    pub command: String,
    /// Each round's.
    pub rounds: Vec<Distribution>,
}

#[derive(Debug, Serialize)]
pub struct JitterReport {
    pub rounds: u32,
    /// Each of cyclictest and the cases, per round.
    pub round_seconds: f64,
    pub goal: String,
    pub goal_spread_pct: f64,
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

/// One run of a case: its histograms (ns), deadline misses and what the OS granted.
pub struct CaseRun {
    pub lateness_ns: Histogram<u64>,
    pub compute_ns: Histogram<u64>,
    pub deadline_misses: u64,
    pub realtime: String,
}

/// Runs one case for `seconds` on a fresh thread (priority and pinning are per thread).
pub fn run_case(case: &LoopCase, seconds: f64) -> anyhow::Result<CaseRun> {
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
        let cycles = (seconds * case.rate_hz).ceil().max(1.0) as u64;
        while let Some(t) = l.wait() {
            if t.cycle >= cycles {
                break;
            }
        }
        l.finish_cycle();
        let summary = l.summary();
        let s = l.stats();
        Ok(CaseRun {
            lateness_ns: s.lateness_ns.clone(),
            compute_ns: s.compute_ns.clone(),
            deadline_misses: s.deadline_misses,
            realtime: summary.realtime,
        })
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

/// One cyclictest run: its histogram (ns) and reported maximum (µs).
pub struct CyclictestRun {
    pub lateness_ns: Histogram<u64>,
    pub max_us: f64,
    pub loops: u64,
    pub command: String,
}

impl CyclictestRun {
    pub fn distribution(&self) -> Distribution {
        distribution(&self.lateness_ns, self.max_us)
    }
}

fn distribution(h: &Histogram<u64>, max_us: f64) -> Distribution {
    let mut d = Distribution::from_ns(h);
    if max_us > 0.0 {
        // The reported max is exact; a percentile read from the µs bins may round above it.
        d.max = max_us;
        d.p50 = d.p50.min(max_us);
        d.p99 = d.p99.min(max_us);
        d.p999 = d.p999.min(max_us);
    }
    d
}

/// Runs cyclictest at `interval_us` for `seconds` (as a number of loops, so a fraction of a
/// second works too); Err says why it could not.
pub fn run_cyclictest(interval_us: u64, seconds: f64) -> Result<CyclictestRun, CyclictestError> {
    let loops = (seconds * 1e6 / interval_us.max(1) as f64).ceil().max(1.0) as u64;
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
        "-l".into(),
        loops.to_string(),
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
    let (lateness_ns, max_us) = cyclictest_histogram(&text).ok_or(CyclictestError::NoHistogram)?;
    Ok(CyclictestRun {
        lateness_ns,
        max_us,
        loops,
        command: format!("cyclictest {}", args.join(" ")),
    })
}

/// Percentiles from cyclictest's `-h` output (µs bins; overflows counted at the reported max).
pub fn parse_cyclictest_histogram(text: &str) -> Option<Distribution> {
    cyclictest_histogram(text).map(|(h, max_us)| distribution(&h, max_us))
}

/// cyclictest's `-h` output as a histogram of ns, and its reported max (µs; 0: none).
fn cyclictest_histogram(text: &str) -> Option<(Histogram<u64>, f64)> {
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
    Some((h, max_us as f64))
}

fn empty_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, 60_000_000_000, 3).expect("static histogram bounds are valid")
}

/// `rounds` interleaved rounds of `round_seconds` each: cyclictest at every distinct interval,
/// then every case.
pub fn measure(
    rate_hz: f64,
    basin_rate_hz: f64,
    rounds: u32,
    round_seconds: f64,
    all: bool,
) -> anyhow::Result<JitterReport> {
    if rounds == 0 {
        anyhow::bail!("--rounds must be at least 1");
    }
    if !(round_seconds.is_finite() && round_seconds > 0.0) {
        anyhow::bail!("--seconds must be > 0, got {round_seconds}");
    }
    let cases = cases(rate_hz, basin_rate_hz, all);
    let mut intervals: Vec<u64> = cases.iter().map(LoopCase::interval_us).collect();
    intervals.sort_unstable();
    intervals.dedup();

    // Per interval: each round's cyclictest run (empty once cyclictest is found missing).
    let mut cyclic: Vec<Vec<CyclictestRun>> = intervals.iter().map(|_| Vec::new()).collect();
    let mut missing: Option<String> = None;
    // Per case: each round's run.
    let mut runs: Vec<Vec<CaseRun>> = cases.iter().map(|_| Vec::new()).collect();
    for _ in 0..rounds {
        if missing.is_none() {
            for (k, i) in intervals.iter().enumerate() {
                match run_cyclictest(*i, round_seconds) {
                    Ok(r) => cyclic[k].push(r),
                    Err(why) => {
                        missing = Some(why.to_string());
                        break;
                    }
                }
            }
            if missing.is_some() {
                cyclic.iter_mut().for_each(Vec::clear);
            }
        }
        for (k, case) in cases.iter().enumerate() {
            runs[k].push(run_case(case, round_seconds)?);
        }
    }

    let cyclictest: Vec<CyclictestResult> = intervals
        .iter()
        .zip(&cyclic)
        .filter(|(_, r)| !r.is_empty())
        .map(|(&interval_us, r)| {
            let mut pooled = empty_histogram();
            for x in r {
                pooled.add(&x.lateness_ns).expect("same bounds");
            }
            let max_us = r.iter().map(|x| x.max_us).fold(0.0, f64::max);
            CyclictestResult {
                interval_us,
                seconds: r.iter().map(|x| x.loops).sum::<u64>() as f64 * interval_us as f64 / 1e6,
                lateness_us: distribution(&pooled, max_us),
                command: r[0].command.clone(),
                rounds: r.iter().map(CyclictestRun::distribution).collect(),
            }
        })
        .collect();

    let mut results = Vec::new();
    for (case, runs) in cases.into_iter().zip(runs) {
        let reference = cyclictest
            .iter()
            .find(|c| c.interval_us == case.interval_us());
        let mut lateness = empty_histogram();
        let mut compute = empty_histogram();
        let mut case_rounds = Vec::new();
        for (k, r) in runs.iter().enumerate() {
            lateness.add(&r.lateness_ns).expect("same bounds");
            compute.add(&r.compute_ns).expect("same bounds");
            let d = Distribution::from_ns(&r.lateness_ns);
            case_rounds.push(CaseRound {
                lateness_us: d,
                deadline_misses: r.deadline_misses,
                ratio_to_cyclictest: reference.map(|c| ratios(&d, &c.rounds[k])),
            });
        }
        let lateness = Distribution::from_ns(&lateness);
        let ratio_over_rounds = reference.and_then(|_| {
            let rows: Vec<[f64; 4]> = case_rounds
                .iter()
                .filter_map(|r| r.ratio_to_cyclictest)
                .collect();
            OverRounds::of(&rows)
        });
        let lateness_rows: Vec<[f64; 4]> = case_rounds
            .iter()
            .map(|r| r.lateness_us.columns())
            .collect();
        results.push(JitterResult {
            seconds: rounds as f64 * round_seconds,
            lateness_us: lateness,
            compute_us: Distribution::from_ns(&compute),
            deadline_misses: runs.iter().map(|r| r.deadline_misses).sum(),
            realtime: runs.last().map(|r| r.realtime.clone()).unwrap_or_default(),
            ratio_to_cyclictest: reference.map(|c| ratios(&lateness, &c.lateness_us)),
            goal_met: ratio_over_rounds.map(|s| s.stable(&GOAL_COLUMNS)),
            ratio_over_rounds,
            lateness_over_rounds: OverRounds::of(&lateness_rows).expect("at least one round"),
            rounds: case_rounds,
            case,
        });
    }
    Ok(JitterReport {
        rounds,
        round_seconds,
        goal: GOAL.into(),
        goal_spread_pct: STABILITY_GOAL_PCT,
        results,
        cyclictest,
        cyclictest_missing: missing,
    })
}

const NAME_W: usize = 52;

fn row(name: &str, round: &str, cells: [String; 4], last: &str) -> String {
    format!(
        "{name:<NAME_W$} {round:>6} {:>17} {:>17} {:>17} {:>17}  {last}\n",
        cells[0], cells[1], cells[2], cells[3]
    )
}

pub fn table(r: &JitterReport) -> String {
    let with_ratio = !r.cyclictest.is_empty();
    let mut s = format!(
        "loop wake-up lateness, {} interleaved rounds of {:.1} s (each round: cyclictest at every interval, then every case)\n",
        r.rounds, r.round_seconds
    );
    s += &format!("goal: {}\n", r.goal);
    s += if with_ratio {
        "per round, µs (ratio to that round's cyclictest at the same interval); median ratio over the rounds, spread ±% (half the interquartile range over the median) and min–max\n"
    } else {
        "per round, µs; no cyclictest, so no ratio: median lateness over the rounds (µs), spread ±% (half the interquartile range over the median) and min–max\n"
    };
    s += &row(
        "loop",
        "round",
        ["p50".into(), "p99".into(), "p99.9".into(), "max".into()],
        "misses",
    );
    let us = |d: &Distribution| d.columns().map(|v| format!("{v:.1}"));
    for c in &r.cyclictest {
        let name = format!("cyclictest -i {}", c.interval_us);
        for (k, d) in c.rounds.iter().enumerate() {
            s += &row(&name, &(k + 1).to_string(), us(d), "-");
        }
    }
    for j in &r.results {
        let name = j.case.name();
        for (k, x) in j.rounds.iter().enumerate() {
            let cells = match x.ratio_to_cyclictest {
                Some(q) => {
                    let v = x.lateness_us.columns();
                    std::array::from_fn(|i| format!("{:.1} ({:.2}×)", v[i], q[i]))
                }
                None => us(&x.lateness_us),
            };
            s += &row(
                &name,
                &(k + 1).to_string(),
                cells,
                &x.deadline_misses.to_string(),
            );
        }
        // The ratio's median and spread; without cyclictest, the lateness's own (µs).
        let (o, unit) = match &j.ratio_over_rounds {
            Some(o) => (o, "×"),
            None => (&j.lateness_over_rounds, " µs"),
        };
        let goal = match j.goal_met {
            Some(true) => format!("goal ±{STABILITY_GOAL_PCT:.0} % (p99, p99.9): met"),
            Some(false) => format!("goal ±{STABILITY_GOAL_PCT:.0} % (p99, p99.9): not met"),
            None => "goal not checked: no ratio without cyclictest".into(),
        };
        s += &row(
            &name,
            "median",
            std::array::from_fn(|i| format!("{:.2}{unit} {}", o.median[i], o.spread_cell(i))),
            &goal,
        );
        s += &row(&name, "range", std::array::from_fn(|i| o.range_cell(i)), "");
    }

    s += &format!(
        "\npooled over the {} rounds, µs (ratio of the pooled distributions)\n",
        r.rounds
    );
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
    if let Some(c) = r.cyclictest.first() {
        s += &format!("cyclictest holds /dev/cpu_dma_latency at 0 (as the dma0 rows do); samples: cyclictest 1 per interval, holdfast 1 per cycle; one round: `{}`\n", c.command);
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
