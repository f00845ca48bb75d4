//! The one shape every process loop has (PX4's `Run()`, a copper-rs task's lifecycle): a
//! process's setup builds a module that holds its ports; the runtime here owns the loop — the
//! clock or the input, the deadline, the self-measurement, loop health, the stop — and calls
//! the module once per cycle, then lets it tear down.

use std::time::Duration;

use shared_types::config::Trigger;
use shared_types::ipc::{IpcError, TopicPublisher};
use shared_types::LoopHealth;

use crate::health::HealthReporter;
use crate::{FixedRateLoop, InputWait, LockStepLoop, LoopError, LoopOptions, LoopSummary, Tick};

/// What a cycle asks of the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    Continue,
    /// End the loop after this cycle (the module's work is over, or its peer went away).
    Stop,
}

/// A module run by [`run`] or [`run_lock_step`]. Loop code: after setup nothing here
/// allocates, blocks (beyond [`Task::wait_for_input`]'s timeout) or locks.
pub trait Task {
    /// A failed cycle ends the loop with this error; loop health publishing fails as
    /// [`IpcError`].
    type Error: From<IpcError>;

    /// Input-triggered and lock-step loops: waits at most `timeout` for the input that starts
    /// the next cycle and returns the host time (CLOCK_MONOTONIC ns) it was produced at, or
    /// None. A clock-triggered loop never calls it; a module without an input of its own keeps
    /// this default, so a `trigger = "state"` in its set file runs it on the backup clock.
    fn wait_for_input(&mut self, timeout: Duration) -> Result<Option<u64>, Self::Error> {
        std::thread::sleep(timeout);
        Ok(None)
    }

    /// One cycle.
    fn run_cycle(&mut self, tick: &Tick) -> Result<Flow, Self::Error>;

    /// Input-triggered loops with a spin margin: called once per cycle when the spin window
    /// before the input opens, to rehearse the cycle so that its code and data are in cache
    /// when the input comes (after a period asleep they are not: a cycle then costs several
    /// times what it costs back to back). Must not change what the next cycle computes, and
    /// like a cycle it must not allocate, block or lock.
    fn warm_up(&mut self) {}

    /// The vessel time the module has reached, for its loop health (0 where it has none).
    fn vessel_time_s(&self) -> f64 {
        0.0
    }

    /// After the last cycle, whether the loop stopped or failed: the orderly stop (zero rpm to
    /// the PLC, a recording closed).
    fn teardown(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// How a loop ended: its summary, and the first error of its cycles or its teardown.
#[must_use]
pub struct Finished<E> {
    pub summary: LoopSummary,
    pub outcome: Result<(), E>,
}

impl<E> Finished<E> {
    /// Prints the loop summary (also after a failure, when it matters most), then gives the
    /// outcome.
    pub fn report(self) -> Result<(), E> {
        println!("{}", self.summary);
        self.outcome
    }
}

/// Runs `task` on the clock or on its input, as `options.trigger` says, publishing its loop
/// health on `health` about once a second, until its stop token trips, a cycle says
/// [`Flow::Stop`] or fails; then tears it down.
pub fn run<T: Task>(
    options: &LoopOptions,
    task: &mut T,
    health: TopicPublisher<LoopHealth>,
) -> Result<Finished<T::Error>, LoopError> {
    let mut rt = FixedRateLoop::start(options)?;
    let mut reporter = HealthReporter::new(health, rt.period_ns(), 1.0);
    let outcome = (|| loop {
        let tick = match options.trigger {
            Trigger::Clock => rt.wait(),
            Trigger::State => loop {
                match rt.wait_for_input_or_warm_up(|timeout| task.wait_for_input(timeout))? {
                    InputWait::Tick(t) => break Some(t),
                    InputWait::Stopped => break None,
                    InputWait::WarmUp => task.warm_up(),
                }
            },
        };
        let Some(tick) = tick else { return Ok(()) };
        let flow = task.run_cycle(&tick)?;
        reporter.cycle(&rt, task.vessel_time_s())?;
        if flow == Flow::Stop {
            return Ok(());
        }
    })();
    rt.finish_cycle();
    let teardown = task.teardown();
    Ok(Finished {
        summary: rt.summary(),
        outcome: outcome.and(teardown),
    })
}

/// Runs `task` one cycle per input, no clock (lock-step runs), until the loop's stop token
/// trips, a cycle says [`Flow::Stop`] or fails; then tears it down.
pub fn run_lock_step<T: Task>(mut rt: LockStepLoop, task: &mut T) -> Finished<T::Error> {
    let outcome = (|| loop {
        let Some(tick) = rt.wait(|timeout| task.wait_for_input(timeout))? else {
            return Ok(());
        };
        if task.run_cycle(&tick)? == Flow::Stop {
            return Ok(());
        }
    })();
    let closed = rt.finish_cycle().map_err(T::Error::from);
    let teardown = task.teardown();
    Finished {
        summary: rt.summary(),
        outcome: outcome.and(closed).and(teardown),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::ipc;
    use shared_types::time::monotonic_ns;

    /// Counts what the runtime asks of it; its input comes every other call.
    #[derive(Default)]
    struct Probe {
        waits: u64,
        cycles: Vec<Tick>,
        stop_after: usize,
        fail_at: Option<usize>,
        torn_down: bool,
    }

    impl Task for Probe {
        type Error = IpcError;
        fn wait_for_input(&mut self, _timeout: Duration) -> Result<Option<u64>, IpcError> {
            self.waits += 1;
            Ok(self.waits.is_multiple_of(2).then(monotonic_ns))
        }
        fn run_cycle(&mut self, tick: &Tick) -> Result<Flow, IpcError> {
            self.cycles.push(*tick);
            if self.fail_at == Some(self.cycles.len()) {
                return Err(IpcError {
                    action: "probe",
                    target: "cycle".into(),
                    reason: "failed on purpose".into(),
                });
            }
            Ok(if self.cycles.len() >= self.stop_after {
                Flow::Stop
            } else {
                Flow::Continue
            })
        }
        fn teardown(&mut self) -> Result<(), IpcError> {
            self.torn_down = true;
            Ok(())
        }
    }

    fn health_publisher(name: &str) -> TopicPublisher<LoopHealth> {
        let config =
            ipc::config_for_prefix(&format!("hf_task_{name}_{}_", std::process::id())).unwrap();
        let node = ipc::create_node(name, &config).unwrap();
        ipc::LOOP_HEALTH.publisher(&node).unwrap()
    }

    #[test]
    fn the_runtime_runs_cycles_on_the_input_until_the_task_stops_then_tears_it_down() {
        let mut options = LoopOptions::plain("probe", Duration::from_millis(5));
        options.trigger = Trigger::State;
        let mut probe = Probe {
            stop_after: 4,
            ..Default::default()
        };
        let finished = run(&options, &mut probe, health_publisher("input")).unwrap();
        assert!(finished.outcome.is_ok());
        assert_eq!(probe.cycles.len(), 4);
        assert!(
            probe.cycles.iter().all(|t| t.on_input),
            "{:?}",
            probe.cycles
        );
        assert_eq!(probe.waits, 8, "every other wait brought the input");
        assert!(probe.torn_down);
        assert_eq!(finished.summary.cycles, 4);
    }

    #[test]
    fn a_failed_cycle_ends_the_loop_with_its_error_and_still_tears_down() {
        let options = LoopOptions::plain("probe", Duration::from_millis(2));
        let mut probe = Probe {
            stop_after: 100,
            fail_at: Some(3),
            ..Default::default()
        };
        let finished = run(&options, &mut probe, health_publisher("fail")).unwrap();
        assert_eq!(finished.outcome.unwrap_err().reason, "failed on purpose");
        assert_eq!(probe.cycles.len(), 3);
        assert_eq!(probe.waits, 0, "a clock loop never waits for input");
        assert!(probe.torn_down);
    }

    #[test]
    fn lock_step_runs_one_cycle_per_input_and_a_stop_token_ends_it() {
        let rt = LockStepLoop::start("probe", "one cycle per input", health_publisher("lock"));
        let token = rt.stop_token().clone();
        let mut probe = Probe {
            stop_after: usize::MAX,
            ..Default::default()
        };
        struct StopAt<'a>(&'a mut Probe, crate::StopToken);
        impl Task for StopAt<'_> {
            type Error = IpcError;
            fn wait_for_input(&mut self, t: Duration) -> Result<Option<u64>, IpcError> {
                self.0.wait_for_input(t)
            }
            fn run_cycle(&mut self, tick: &Tick) -> Result<Flow, IpcError> {
                if self.0.cycles.len() == 4 {
                    self.1.stop();
                }
                self.0.run_cycle(tick)
            }
        }
        let finished = run_lock_step(rt, &mut StopAt(&mut probe, token));
        assert!(finished.outcome.is_ok());
        assert_eq!(probe.cycles.len(), 5);
        assert_eq!(probe.waits, 10);
        let cycles: Vec<u64> = probe.cycles.iter().map(|t| t.cycle).collect();
        assert_eq!(cycles, [1, 2, 3, 4, 5]);
    }
}
