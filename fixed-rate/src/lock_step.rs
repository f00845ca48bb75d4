//! The lock-step loop: one cycle per input, no clock, no deadline (a plant and a controller
//! stepping each other as fast as they can, in vessel time only). Measured like every loop.

use std::time::Duration;

use shared_types::ipc::{IpcError, TopicPublisher};
use shared_types::time::monotonic_ns;
use shared_types::LoopHealth;

use crate::signals::{self, StopToken};
use crate::stats::{LoopStats, LoopSummary};
use crate::{alloc_counter, health, Tick};

/// How often the loop wakes without input to notice a stop request.
const STOP_POLL: Duration = Duration::from_millis(100);
/// Loop health is published every this many cycles.
const HEALTH_EVERY_CYCLES: u64 = 100;

pub struct LockStepLoop {
    name: String,
    what: &'static str,
    stats: LoopStats,
    /// (start ns, allocation count) of the open cycle.
    open: Option<(u64, u64)>,
    health: TopicPublisher<LoopHealth>,
    stop: StopToken,
}

impl LockStepLoop {
    /// Installs the stop handlers. `what` says what a cycle is, for the summary.
    pub fn start(name: &str, what: &'static str, health: TopicPublisher<LoopHealth>) -> Self {
        signals::install_stop_handlers();
        signals::announce_ready();
        Self {
            name: name.to_string(),
            what,
            stats: LoopStats::default(),
            open: None,
            health,
            stop: StopToken::new(),
        }
    }

    /// Stops with `stop` (shared with other loops) instead of its own token.
    pub fn with_stop(mut self, stop: StopToken) -> Self {
        self.stop = stop;
        self
    }

    pub fn stop_token(&self) -> &StopToken {
        &self.stop
    }

    /// Closes the open cycle, then waits until `input(timeout)` returns the host time an input
    /// was produced at. Returns Ok(None) when a stop was requested. There is no deadline: the
    /// tick's deadline is its wake-up, its lateness 0.
    pub fn wait<E: From<IpcError>>(
        &mut self,
        mut input: impl FnMut(Duration) -> Result<Option<u64>, E>,
    ) -> Result<Option<Tick>, E> {
        self.finish_cycle()?;
        while !self.stop.is_stopped() {
            if input(STOP_POLL)?.is_some() {
                self.stats.cycles += 1;
                let woke_ns = monotonic_ns();
                self.open = Some((woke_ns, alloc_counter::thread_allocations()));
                return Ok(Some(Tick {
                    cycle: self.stats.cycles,
                    deadline_ns: woke_ns,
                    woke_ns,
                    lateness_ns: 0,
                    skipped_before: 0,
                    on_input: true,
                    deadline_misses: 0,
                }));
            }
        }
        Ok(None)
    }

    /// Records the open cycle's compute time and allocations; publishes loop health when due.
    pub fn finish_cycle(&mut self) -> Result<(), IpcError> {
        let Some((start, allocations)) = self.open.take() else {
            return Ok(());
        };
        self.stats.record_compute(monotonic_ns() - start);
        self.stats
            .record_allocations(alloc_counter::thread_allocations() - allocations);
        if self.stats.cycles.is_multiple_of(HEALTH_EVERY_CYCLES) {
            self.health
                .publish(health::stats_health(&self.name, 0, &self.stats))?;
        }
        Ok(())
    }

    pub fn stats(&self) -> &LoopStats {
        &self.stats
    }

    pub fn summary(&self) -> LoopSummary {
        self.stats.summary(&self.name, 0, self.what)
    }
}
