//! Self-measurement of a loop: wake-up lateness and compute time in hdrhistograms (allocated
//! once, at start-up; recording never allocates), cycle, miss and skip counters.

use std::fmt;

use hdrhistogram::Histogram;

/// Largest value a histogram tracks (60 s in ns); larger values are clamped, not lost.
const MAX_TRACKED_NS: u64 = 60_000_000_000;

fn histogram() -> Histogram<u64> {
    let mut h = Histogram::new_with_bounds(1, MAX_TRACKED_NS, 3)
        .expect("static histogram bounds are valid");
    h.auto(false);
    h
}

pub struct LoopStats {
    pub lateness_ns: Histogram<u64>,
    pub compute_ns: Histogram<u64>,
    pub cycles: u64,
    pub deadline_misses: u64,
    pub skipped_cycles: u64,
    /// Input-triggered loops: cycles run by the backup deadline because no input came.
    pub input_timeouts: u64,
    /// Heap allocations the loop's thread made inside its cycles, and the most in one cycle
    /// (0 without the counting allocator: see `allocations_counted`).
    pub cycle_allocations: u64,
    pub max_cycle_allocations: u64,
    pub allocations_counted: bool,
}

impl Default for LoopStats {
    fn default() -> Self {
        Self {
            lateness_ns: histogram(),
            compute_ns: histogram(),
            cycles: 0,
            deadline_misses: 0,
            skipped_cycles: 0,
            input_timeouts: 0,
            cycle_allocations: 0,
            max_cycle_allocations: 0,
            allocations_counted: crate::alloc_counter::installed(),
        }
    }
}

impl LoopStats {
    /// Adds one cycle's allocations.
    pub fn record_allocations(&mut self, n: u64) {
        self.cycle_allocations += n;
        self.max_cycle_allocations = self.max_cycle_allocations.max(n);
    }

    pub fn record_lateness(&mut self, ns: u64) {
        self.lateness_ns
            .saturating_record(ns.clamp(1, MAX_TRACKED_NS));
    }

    pub fn record_compute(&mut self, ns: u64) {
        self.compute_ns
            .saturating_record(ns.clamp(1, MAX_TRACKED_NS));
    }

    pub fn summary(&self, name: &str, period_ns: u64, realtime: &str) -> LoopSummary {
        LoopSummary {
            name: name.to_string(),
            period_ns,
            cycles: self.cycles,
            deadline_misses: self.deadline_misses,
            skipped_cycles: self.skipped_cycles,
            lateness: Percentiles::of(&self.lateness_ns),
            compute: Percentiles::of(&self.compute_ns),
            allocations: self
                .allocations_counted
                .then_some((self.cycle_allocations, self.max_cycle_allocations)),
            realtime: realtime.to_string(),
        }
    }
}

/// p50 / p99 / p99.9 / max of a histogram, in ns (all 0 when empty).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Percentiles {
    pub p50_ns: u64,
    pub p99_ns: u64,
    pub p999_ns: u64,
    pub max_ns: u64,
    pub count: u64,
}

impl Percentiles {
    pub fn of(h: &Histogram<u64>) -> Self {
        if h.is_empty() {
            return Self::default();
        }
        Self {
            p50_ns: h.value_at_quantile(0.5),
            p99_ns: h.value_at_quantile(0.99),
            p999_ns: h.value_at_quantile(0.999),
            max_ns: h.max(),
            count: h.len(),
        }
    }
}

impl fmt::Display for Percentiles {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let us = |ns: u64| ns as f64 / 1e3;
        write!(
            f,
            "p50 {:>8.1}  p99 {:>8.1}  p99.9 {:>8.1}  max {:>9.1}",
            us(self.p50_ns),
            us(self.p99_ns),
            us(self.p999_ns),
            us(self.max_ns)
        )
    }
}

/// What a loop prints when it ends.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSummary {
    pub name: String,
    pub period_ns: u64,
    pub cycles: u64,
    pub deadline_misses: u64,
    pub skipped_cycles: u64,
    pub lateness: Percentiles,
    pub compute: Percentiles,
    /// Heap allocations inside cycles (total, most in one), when counted.
    pub allocations: Option<(u64, u64)>,
    pub realtime: String,
}

impl fmt::Display for LoopSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let hz = if self.period_ns > 0 {
            1e9 / self.period_ns as f64
        } else {
            0.0
        };
        writeln!(
            f,
            "[{}] loop summary: {} cycles at {:.1} Hz, {} deadline misses, {} cycles skipped",
            self.name, self.cycles, hz, self.deadline_misses, self.skipped_cycles
        )?;
        writeln!(
            f,
            "[{}]   wake-up lateness µs: {}",
            self.name, self.lateness
        )?;
        writeln!(f, "[{}]   compute time     µs: {}", self.name, self.compute)?;
        match self.allocations {
            Some((n, most)) => writeln!(
                f,
                "[{}]   heap allocations in cycles: {n} (most in one cycle: {most})",
                self.name
            )?,
            None => writeln!(
                f,
                "[{}]   heap allocations in cycles: not counted (no counting allocator)",
                self.name
            )?,
        }
        write!(f, "[{}]   real-time: {}", self.name, self.realtime)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_allocations_add_up_and_keep_the_most() {
        let mut s = LoopStats::default();
        for n in [0, 3, 1, 0] {
            s.record_allocations(n);
        }
        assert_eq!((s.cycle_allocations, s.max_cycle_allocations), (4, 3));
        // The test binary has no counting allocator: the summary says so instead of "0".
        let text = s.summary("x", 1_000_000, "").to_string();
        assert!(text.contains("not counted"), "{text}");
    }

    #[test]
    fn percentiles_and_clamping() {
        let mut s = LoopStats::default();
        for v in 1..=1000u64 {
            s.record_lateness(v * 1000);
        }
        s.record_compute(0); // clamped to 1, not lost
        s.record_compute(u64::MAX); // clamped to the top, not lost
        let p = Percentiles::of(&s.lateness_ns);
        assert!((p.p50_ns as f64 - 500_000.0).abs() < 1000.0, "{p:?}");
        assert!((p.p99_ns as f64 - 990_000.0).abs() < 2000.0);
        assert!(p.max_ns >= 999_000 && p.max_ns <= 1_001_000);
        assert_eq!(s.compute_ns.len(), 2);
        let text = s.summary("x", 1_000_000, "SCHED_OTHER").to_string();
        assert!(
            text.contains("1000.0 Hz") && text.contains("wake-up lateness"),
            "{text}"
        );
    }
}
