//! Publishing a loop's self-measurement ([`LoopHealth`]) about once a second, so that
//! `bench live` and the console can watch a running set. The runtime ([`crate::run`],
//! [`crate::LockStepLoop`]) does it for every loop.

use shared_types::ipc::{IpcError, TopicPublisher};
use shared_types::LoopHealth;

use crate::FixedRateLoop;

pub(crate) struct HealthReporter {
    publisher: TopicPublisher<LoopHealth>,
    every_cycles: u64,
    next_cycle: u64,
}

impl HealthReporter {
    /// Publishes every `interval_s` of loop time (at least every cycle).
    pub(crate) fn new(
        publisher: TopicPublisher<LoopHealth>,
        period_ns: u64,
        interval_s: f64,
    ) -> Self {
        let every = ((interval_s * 1e9) / period_ns as f64).round().max(1.0) as u64;
        Self {
            publisher,
            every_cycles: every,
            next_cycle: every,
        }
    }

    /// Call once per cycle; publishes when due.
    pub(crate) fn cycle(&mut self, l: &FixedRateLoop, vessel_time_s: f64) -> Result<(), IpcError> {
        if l.stats().cycles < self.next_cycle {
            return Ok(());
        }
        self.next_cycle = l.stats().cycles + self.every_cycles;
        let mut h = stats_health(l.name(), l.period_ns(), l.stats());
        h.header.vessel_time_s = vessel_time_s;
        self.publisher.publish(h).map(|_| ())
    }
}

/// The same for any loop's statistics (a lock-step loop has no period: 0).
pub(crate) fn stats_health(name: &str, period_ns: u64, s: &crate::LoopStats) -> LoopHealth {
    let lat = crate::Percentiles::of(&s.lateness_ns);
    let comp = crate::Percentiles::of(&s.compute_ns);
    let mut h = LoopHealth {
        period_ns,
        cycles: s.cycles,
        deadline_misses: s.deadline_misses,
        skipped_cycles: s.skipped_cycles,
        lateness_p50_ns: lat.p50_ns,
        lateness_p99_ns: lat.p99_ns,
        lateness_max_ns: lat.max_ns,
        compute_p50_ns: comp.p50_ns,
        compute_p99_ns: comp.p99_ns,
        compute_max_ns: comp.max_ns,
        cycle_allocations: if s.allocations_counted {
            s.cycle_allocations
        } else {
            u64::MAX
        },
        ..Default::default()
    };
    h.set_name(name);
    h
}
