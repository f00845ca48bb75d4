//! The loop clock: absolute deadlines, never `sleep(period)`.

use std::time::Duration;

use shared_types::config::Trigger;
use shared_types::time::monotonic_ns;
use thiserror::Error;

use crate::realtime::{self, RealtimeReport};
use crate::signals::{self, StopToken};
use crate::stats::{LoopStats, LoopSummary};

#[derive(Debug, Clone, PartialEq)]
pub struct LoopOptions {
    pub name: String,
    pub period: Duration,
    /// Clock-triggered: sleep until `spin_margin` before the deadline, then busy-wait the rest.
    /// Input-triggered: poll the input, without sleeping, from `spin_margin` before it is due
    /// (one period after the last) to `spin_margin` after.
    pub spin_margin: Duration,
    pub core: Option<usize>,
    /// SCHED_FIFO priority; None = SCHED_OTHER.
    pub priority: Option<i32>,
    pub lock_memory: bool,
    pub cpu_dma_latency: bool,
    /// The clock, or the loop's input ([`FixedRateLoop::wait_for_input`]).
    pub trigger: Trigger,
    /// What stops the loop (its own token unless the caller shares one).
    pub stop: StopToken,
}

/// With [`Trigger::State`], the cycle runs anyway this many periods after the last one when no
/// input came (PX4's poll timeout): late enough not to pre-empt an input that is merely
/// jittery, early enough that a lost input is acted on within the period after it was due.
pub const INPUT_BACKUP_PERIODS: f64 = 1.5;

impl LoopOptions {
    /// A plain loop: SCHED_OTHER, unpinned, no spin, memory not locked.
    pub fn plain(name: &str, period: Duration) -> Self {
        Self {
            name: name.to_string(),
            period,
            spin_margin: Duration::ZERO,
            core: None,
            priority: None,
            lock_memory: false,
            cpu_dma_latency: false,
            trigger: Trigger::Clock,
            stop: StopToken::new(),
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum LoopError {
    #[error("loop `{0}`: period must be > 0")]
    ZeroPeriod(String),
    #[error("loop `{name}`: spin margin {margin:?} must be shorter than the period {period:?}")]
    SpinTooLong {
        name: String,
        margin: Duration,
        period: Duration,
    },
}

/// One wake-up of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Cycles started so far, this one included (1 on the first wake-up).
    pub cycle: u64,
    /// The absolute deadline this cycle was scheduled for (CLOCK_MONOTONIC ns).
    pub deadline_ns: u64,
    /// When the loop actually woke.
    pub woke_ns: u64,
    pub lateness_ns: u64,
    /// Cycles skipped before this one because the previous cycle overran.
    pub skipped_before: u64,
    /// Started by its input ([`FixedRateLoop::wait_for_input`]); false on the clock and when the
    /// input's backup deadline ran the cycle.
    pub on_input: bool,
    /// Deadline misses the loop counted so far (a backup cycle's own included).
    pub deadline_misses: u64,
}

/// What [`FixedRateLoop::wait_for_input_or_warm_up`] came back with.
#[derive(Debug)]
pub enum InputWait {
    /// The cycle's input came (or its backup deadline passed): run the cycle.
    Tick(Tick),
    /// The spin window before the input opened: warm up, then wait again.
    WarmUp,
    /// A stop was requested.
    Stopped,
}

pub struct FixedRateLoop {
    name: String,
    period_ns: u64,
    spin_margin_ns: u64,
    next_deadline_ns: u64,
    /// Input-triggered: when the next input is due (the last one's production time plus a
    /// period; 0 before the first). With a spin margin the loop polls around it.
    next_input_due_ns: u64,
    /// The input due time the caller last warmed up for ([`InputWait::WarmUp`]).
    warmed_up_for_ns: u64,
    trigger: Trigger,
    current: Option<Tick>,
    pending_skips: u64,
    /// This thread's allocation count when the current cycle woke.
    allocations_at_wake: u64,
    stats: LoopStats,
    realtime: RealtimeReport,
    stop: StopToken,
}

fn sleep_until(deadline_ns: u64) -> bool {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: ts is valid; a null remainder is allowed with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc == 0 {
            return true;
        }
        if rc == libc::EINTR && signals::stop_requested() {
            return false;
        }
        if rc != libc::EINTR {
            // EINVAL cannot happen with a normalised timespec; treat anything else as woken.
            return true;
        }
    }
}

impl FixedRateLoop {
    /// Applies the real-time settings (reporting refusals once, on stderr), installs the stop
    /// handlers and schedules the first deadline one period from now.
    pub fn start(options: &LoopOptions) -> Result<Self, LoopError> {
        let period_ns = options.period.as_nanos() as u64;
        if period_ns == 0 {
            return Err(LoopError::ZeroPeriod(options.name.clone()));
        }
        if options.spin_margin >= options.period {
            return Err(LoopError::SpinTooLong {
                name: options.name.clone(),
                margin: options.spin_margin,
                period: options.period,
            });
        }
        signals::install_stop_handlers();
        let realtime = realtime::apply(
            options.core,
            options.priority,
            options.lock_memory,
            options.cpu_dma_latency,
        );
        if !realtime.refused.is_empty() {
            eprintln!(
                "[{}] warning: the OS refused part of the real-time setup, running anyway: {}",
                options.name,
                realtime.refused.join("; ")
            );
        }
        signals::announce_ready();
        Ok(Self {
            name: options.name.clone(),
            period_ns,
            spin_margin_ns: options.spin_margin.as_nanos() as u64,
            next_deadline_ns: monotonic_ns() + period_ns,
            next_input_due_ns: 0,
            warmed_up_for_ns: 0,
            trigger: options.trigger,
            current: None,
            pending_skips: 0,
            allocations_at_wake: 0,
            stats: LoopStats::default(),
            realtime,
            stop: options.stop.clone(),
        })
    }

    /// What stops this loop; clone it to stop it from another thread (or to stop other loops
    /// with it).
    pub fn stop_token(&self) -> &StopToken {
        &self.stop
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Sleeps until the next absolute deadline. Returns None when a stop was requested (the
    /// caller then leaves its loop). A cycle still open is closed first.
    pub fn wait(&mut self) -> Option<Tick> {
        if self.current.is_some() {
            self.finish_cycle();
        }
        if self.stop.is_stopped() {
            return None;
        }
        let deadline = self.next_deadline_ns;
        if !sleep_until(deadline.saturating_sub(self.spin_margin_ns)) {
            return None;
        }
        let mut now = monotonic_ns();
        while now < deadline {
            if self.stop.is_stopped() {
                return None;
            }
            std::hint::spin_loop();
            now = monotonic_ns();
        }
        let skipped = std::mem::take(&mut self.pending_skips);
        Some(self.open_cycle(deadline, now, now - deadline, skipped, false))
    }

    /// Starts a cycle: counts it, records its lateness, notes the allocation count.
    fn open_cycle(
        &mut self,
        deadline_ns: u64,
        woke_ns: u64,
        lateness_ns: u64,
        skipped_before: u64,
        on_input: bool,
    ) -> Tick {
        self.stats.record_lateness(lateness_ns);
        self.stats.cycles += 1;
        let tick = Tick {
            cycle: self.stats.cycles,
            deadline_ns,
            woke_ns,
            lateness_ns,
            skipped_before,
            on_input,
            deadline_misses: self.stats.deadline_misses,
        };
        self.current = Some(tick);
        self.allocations_at_wake = crate::alloc_counter::thread_allocations();
        tick
    }

    /// The cycle of an input-triggered loop ([`Trigger::State`]): waits until `input` says the
    /// cycle's input is ready, or until [`INPUT_BACKUP_PERIODS`] after the last cycle an input
    /// started (then every period while no input comes).
    ///
    /// `input(timeout)` waits at most `timeout` and returns the host time (CLOCK_MONOTONIC ns)
    /// at which the ready input was produced, or None. Lateness is then input → wake-up; a
    /// backup cycle counts as a deadline miss (and in `input_timeouts`), its lateness measured
    /// from the backup deadline. Returns Ok(None) when a stop was requested.
    pub fn wait_for_input<E>(
        &mut self,
        mut input: impl FnMut(Duration) -> Result<Option<u64>, E>,
    ) -> Result<Option<Tick>, E> {
        loop {
            match self.wait_for_input_or_warm_up(&mut input)? {
                InputWait::Tick(t) => return Ok(Some(t)),
                InputWait::Stopped => return Ok(None),
                InputWait::WarmUp => {}
            }
        }
    }

    /// [`Self::wait_for_input`], returning [`InputWait::WarmUp`] once per input when the spin
    /// window before it opens (only with a spin margin, after a first input): the caller then
    /// rehearses its cycle, so that its code and data are in cache when the input comes, and
    /// calls this again. An input that comes before the window starts its cycle at once.
    pub fn wait_for_input_or_warm_up<E>(
        &mut self,
        mut input: impl FnMut(Duration) -> Result<Option<u64>, E>,
    ) -> Result<InputWait, E> {
        if self.current.is_some() {
            self.finish_cycle();
        }
        // A stop request interrupts the wait (EINTR); the cap is for a missed signal.
        const STOP_POLL: Duration = Duration::from_millis(50);
        let deadline = self.next_deadline_ns;
        let (woke, lateness, on_input) = loop {
            if self.stop.is_stopped() {
                return Ok(InputWait::Stopped);
            }
            let now = monotonic_ns();
            if now >= deadline {
                self.stats.deadline_misses += 1;
                self.stats.input_timeouts += 1;
                break (now, now - deadline, false);
            }
            let mut left = Duration::from_nanos(deadline - now).min(STOP_POLL);
            // With a spin margin, the input is polled (timeout zero, no sleep) from a margin
            // before it is due to a margin after: a sleeping thread's wake-up costs tens of µs
            // on a VM, a poll a few hundred ns. Outside that window the loop sleeps as usual.
            let due = self.next_input_due_ns;
            if self.spin_margin_ns > 0 && due > 0 {
                let spin_from = due.saturating_sub(self.spin_margin_ns);
                if now < spin_from {
                    left = left.min(Duration::from_nanos(spin_from - now));
                } else if now < due + self.spin_margin_ns {
                    if self.warmed_up_for_ns != due {
                        self.warmed_up_for_ns = due;
                        return Ok(InputWait::WarmUp);
                    }
                    left = Duration::ZERO;
                }
            }
            if let Some(produced_ns) = input(left)? {
                let now = monotonic_ns();
                break (now, now.saturating_sub(produced_ns), true);
            }
            if left.is_zero() {
                std::hint::spin_loop();
            }
        };
        Ok(InputWait::Tick(
            self.open_cycle(deadline, woke, lateness, 0, on_input),
        ))
    }

    /// Closes the current cycle: records its compute time and schedules the next deadline.
    /// An overrun (work still running at the next deadline) counts one miss and skips the
    /// deadlines already past, so the loop never runs a burst of late cycles.
    pub fn finish_cycle(&mut self) {
        let Some(tick) = self.current.take() else {
            return;
        };
        let now = monotonic_ns();
        self.stats.record_compute(now - tick.woke_ns);
        self.stats.record_allocations(
            crate::alloc_counter::thread_allocations() - self.allocations_at_wake,
        );
        if self.trigger == Trigger::State {
            if now - tick.woke_ns >= self.period_ns {
                self.stats.deadline_misses += 1;
            }
            // After an input the next is due one period on, and the backup waits 1.5 periods;
            // while the input stays away the clock takes over at the period, so a policy that
            // counts cycles (the controller's stale hold and ramp) runs at its usual pace.
            if tick.on_input {
                self.next_input_due_ns = tick.woke_ns - tick.lateness_ns + self.period_ns;
            }
            self.next_deadline_ns = if tick.on_input {
                tick.woke_ns + (self.period_ns as f64 * INPUT_BACKUP_PERIODS) as u64
            } else {
                tick.deadline_ns + self.period_ns
            };
            return;
        }
        let mut next = tick.deadline_ns + self.period_ns;
        if now >= next {
            self.stats.deadline_misses += 1;
            let behind = (now - next) / self.period_ns + 1;
            next += behind * self.period_ns;
            self.stats.skipped_cycles += behind;
            self.pending_skips = behind;
        }
        self.next_deadline_ns = next;
    }

    pub fn stats(&self) -> &LoopStats {
        &self.stats
    }

    pub fn summary(&self) -> LoopSummary {
        let mut how = self.realtime.describe();
        if self.trigger == Trigger::State {
            how += &format!(
                "; cycles start on their input (lateness = input → wake-up), backup after {INPUT_BACKUP_PERIODS} periods ran {} cycles",
                self.stats.input_timeouts
            );
        }
        self.stats.summary(&self.name, self.period_ns, &how)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_absolute_deadlines() {
        let mut l =
            FixedRateLoop::start(&LoopOptions::plain("t", Duration::from_millis(2))).unwrap();
        let first = l.wait().unwrap();
        let mut last = first;
        for _ in 0..20 {
            last = l.wait().unwrap();
        }
        // Deadlines are an exact grid, whatever the lateness of each wake-up.
        assert_eq!(
            last.deadline_ns - first.deadline_ns,
            20 * 2_000_000 + last_skips(&l) * 2_000_000
        );
        assert_eq!(l.stats().cycles, 21);
    }

    /// Two loops in one process (a test's, a process's threads): stopping one's token ends it
    /// at its next wake-up; the other, with its own token, runs on.
    #[test]
    fn a_stop_token_stops_only_the_loops_that_hold_it() {
        let a = LoopOptions::plain("a", Duration::from_millis(2));
        let token = a.stop.clone();
        let other = std::thread::spawn(|| {
            let mut l =
                FixedRateLoop::start(&LoopOptions::plain("b", Duration::from_millis(2))).unwrap();
            (0..50).filter(|_| l.wait().is_some()).count()
        });
        let mut l = FixedRateLoop::start(&a).unwrap();
        assert!(l.wait().is_some());
        assert_eq!(l.stop_token(), &token, "the loop holds the options' token");
        token.stop();
        assert!(l.wait().is_none(), "stopped at the next wake-up");
        assert!(l.wait().is_none(), "and stays stopped");
        assert_eq!(other.join().unwrap(), 50, "the other loop ran every cycle");
    }

    fn last_skips(l: &FixedRateLoop) -> u64 {
        l.stats().skipped_cycles
    }

    #[test]
    fn overrun_counts_a_miss_and_skips_catch_up() {
        let mut l =
            FixedRateLoop::start(&LoopOptions::plain("t", Duration::from_millis(2))).unwrap();
        let a = l.wait().unwrap();
        std::thread::sleep(Duration::from_millis(7)); // overrun by ~3 periods
        let b = l.wait().unwrap();
        assert!(l.stats().deadline_misses >= 1);
        assert!(b.skipped_before >= 2, "{b:?}");
        // The next cycle is on the grid, after the overrun, not a burst of late ones. (How late
        // the OS then wakes the thread is the OS's: under load it can exceed a period.)
        assert_eq!((b.deadline_ns - a.deadline_ns) % 2_000_000, 0);
        assert!(
            b.deadline_ns >= a.deadline_ns + 3 * 2_000_000,
            "{a:?} {b:?}"
        );
    }

    fn input_loop(period_ms: u64) -> FixedRateLoop {
        let mut o = LoopOptions::plain("i", Duration::from_millis(period_ms));
        o.trigger = Trigger::State;
        FixedRateLoop::start(&o).unwrap()
    }

    #[test]
    fn an_input_starts_the_cycle_and_its_age_is_the_lateness() {
        let mut l = input_loop(10);
        let produced = monotonic_ns();
        let t = l
            .wait_for_input(|_| Ok::<_, ()>(Some(produced)))
            .unwrap()
            .unwrap();
        assert!(t.on_input);
        assert_eq!(t.lateness_ns, t.woke_ns - produced);
        assert_eq!(l.stats().deadline_misses, 0);
        // The second input comes 3 ms later, well before the backup: no miss.
        let t2 = l
            .wait_for_input(|timeout| {
                assert!(timeout <= Duration::from_millis(50));
                std::thread::sleep(Duration::from_millis(3));
                Ok::<_, ()>(Some(monotonic_ns()))
            })
            .unwrap()
            .unwrap();
        assert!(t2.on_input && t2.woke_ns - t.woke_ns < 10_000_000);
        assert_eq!(
            (l.stats().deadline_misses, l.stats().input_timeouts),
            (0, 0)
        );
    }

    #[test]
    fn without_input_the_backup_runs_the_cycle_one_and_a_half_periods_on() {
        let mut l = input_loop(10);
        let first = l
            .wait_for_input(|_| Ok::<_, ()>(Some(monotonic_ns())))
            .unwrap()
            .unwrap();
        let mut asked = 0;
        let backup = l
            .wait_for_input(|timeout| {
                asked += 1;
                std::thread::sleep(timeout);
                Ok::<_, ()>(None)
            })
            .unwrap()
            .unwrap();
        assert!(!backup.on_input);
        assert!(asked >= 1);
        assert_eq!(backup.deadline_ns, first.woke_ns + 15_000_000);
        assert!(backup.woke_ns >= backup.deadline_ns);
        assert_eq!(
            (l.stats().deadline_misses, l.stats().input_timeouts),
            (1, 1)
        );
        // While no input comes, the clock runs the cycles at the period.
        let next = l
            .wait_for_input(|timeout| {
                std::thread::sleep(timeout);
                Ok::<_, ()>(None)
            })
            .unwrap()
            .unwrap();
        assert_eq!(next.deadline_ns, backup.deadline_ns + 10_000_000);
        assert_eq!(l.stats().input_timeouts, 2);
        // An error from the input ends the wait with that error.
        assert_eq!(
            l.wait_for_input(|_| Err::<Option<u64>, _>("gone")),
            Err("gone")
        );
    }

    /// An input source one period apart, waited on as a subscriber would be: sleeps for the
    /// timeout or until the next input is produced, whichever is first. Records when the
    /// loop polled (timeout zero).
    fn periodic_source(
        l: &mut FixedRateLoop,
        first_ns: u64,
        period_ns: u64,
        cycles: u64,
    ) -> (Vec<Tick>, Vec<(u64, u64)>) {
        let mut next = first_ns;
        let (mut ticks, mut polls) = (Vec::new(), Vec::new());
        for _ in 0..cycles {
            let t = l
                .wait_for_input(|timeout| {
                    let now = monotonic_ns();
                    if timeout.is_zero() {
                        // (when, when the input it waits for is due)
                        polls.push((now, next));
                    } else if now < next {
                        let until = (now + timeout.as_nanos() as u64).min(next);
                        std::thread::sleep(Duration::from_nanos(until - now));
                    }
                    if monotonic_ns() >= next {
                        let produced = next;
                        next += period_ns;
                        return Ok::<_, ()>(Some(produced));
                    }
                    Ok(None)
                })
                .unwrap()
                .unwrap();
            ticks.push(t);
        }
        (ticks, polls)
    }

    #[test]
    fn a_warm_up_comes_once_per_input_when_its_spin_window_opens() {
        let (period, margin) = (20_000_000u64, 2_000_000u64);
        let mut o = LoopOptions::plain("warm", Duration::from_nanos(period));
        o.trigger = Trigger::State;
        o.spin_margin = Duration::from_nanos(margin);
        let mut l = FixedRateLoop::start(&o).unwrap();
        let first = monotonic_ns() + 5_000_000;
        let mut next = first;
        let (mut warm_ups, mut cycles) = (Vec::new(), 0);
        while cycles < 5 {
            let got = l
                .wait_for_input_or_warm_up(|timeout| {
                    let now = monotonic_ns();
                    if !timeout.is_zero() && now < next {
                        let until = (now + timeout.as_nanos() as u64).min(next);
                        std::thread::sleep(Duration::from_nanos(until - now));
                    }
                    if monotonic_ns() >= next {
                        let produced = next;
                        next += period;
                        return Ok::<_, ()>(Some(produced));
                    }
                    Ok(None)
                })
                .unwrap();
            match got {
                InputWait::WarmUp => warm_ups.push((cycles, monotonic_ns(), next)),
                InputWait::Tick(t) => {
                    assert!(t.on_input, "{t:?}");
                    cycles += 1;
                }
                InputWait::Stopped => panic!("not stopped"),
            }
        }
        // None before the first input (its time is unknown), then at most one before each
        // input, in the window and before the input was produced. A thread the OS wakes only
        // after the input was produced (2.6 ms late under stress -c 2) goes straight to the
        // input: the warm-up is then skipped, never late or repeated.
        let inputs: Vec<usize> = warm_ups.iter().map(|w| w.0).collect();
        assert!(
            !inputs.is_empty()
                && inputs.windows(2).all(|w| w[0] < w[1])
                && inputs.iter().all(|c| (1..=4).contains(c)),
            "{warm_ups:?}"
        );
        for (_, at, due) in &warm_ups {
            assert!(
                *at + margin >= *due && at < due,
                "warm-up {} µs before its input",
                due.saturating_sub(*at) / 1000
            );
        }
    }

    #[test]
    fn with_a_spin_margin_the_input_is_polled_only_around_the_time_it_is_due() {
        let (period, margin) = (20_000_000u64, 2_000_000u64);
        let mut o = LoopOptions::plain("spin", Duration::from_nanos(period));
        o.trigger = Trigger::State;
        o.spin_margin = Duration::from_nanos(margin);
        let mut l = FixedRateLoop::start(&o).unwrap();
        let first = monotonic_ns() + 5_000_000;
        let (ticks, polls) = periodic_source(&mut l, first, period, 5);
        assert!(ticks.iter().all(|t| t.on_input), "{ticks:?}");
        assert_eq!(l.stats().deadline_misses, 0);
        // Polling starts with the second input, the first one whose time is known. The loop
        // sleeps until an input's spin window opens (`margin` before it is due) and polls
        // from then until it takes the input: never earlier. (A poll may come late, when the
        // OS runs the loop late; the one that takes the input is the only one after its due
        // time.)
        assert!(!polls.is_empty(), "the loop never polled");
        for &(p, due) in &polls {
            assert!(
                due > first && p + margin >= due,
                "a poll {} µs before its input was due (window: {} µs)",
                due.saturating_sub(p) / 1000,
                margin / 1000
            );
        }
        for due in polls.iter().map(|&(_, d)| d) {
            let after = polls.iter().filter(|&&(p, d)| d == due && p >= due).count();
            assert!(after <= 1, "{after} polls after the input was due");
        }
        // Without a margin the loop always sleeps.
        let mut l = input_loop(20);
        let (_, polls) = periodic_source(&mut l, monotonic_ns() + 5_000_000, period, 3);
        assert!(polls.is_empty());
    }

    #[test]
    fn rejects_bad_options() {
        assert!(matches!(
            FixedRateLoop::start(&LoopOptions::plain("z", Duration::ZERO)),
            Err(LoopError::ZeroPeriod(_))
        ));
        let mut o = LoopOptions::plain("s", Duration::from_millis(1));
        o.spin_margin = Duration::from_millis(1);
        assert!(matches!(
            FixedRateLoop::start(&o),
            Err(LoopError::SpinTooLong { .. })
        ));
    }
}
