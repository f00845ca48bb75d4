//! The fixed-rate runtime (the rules it implements: docs/realtime.md).
//!
//! - [`Task`], [`run`], [`run_lock_step`]: the shape of every process loop — the process's setup
//!   builds a module with its ports, the runtime owns the loop and calls one cycle at a time.
//! - [`FixedRateLoop`]: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep with
//!   TIMER_ABSTIME), an optional sleep-then-spin margin, wake-up lateness and compute time in
//!   hdrhistograms, deadline misses counted with catch-up skipped.
//! - [`FixedRateLoop::wait_for_input`]: the same loop started by its input, with a backup
//!   deadline; [`LockStepLoop`]: one cycle per input, no clock (lock-step runs).
//! - [`realtime`]: SCHED_FIFO, mlockall, core pinning, /dev/cpu_dma_latency — each refusal is
//!   reported once and the loop runs anyway.
//! - [`signals`]: SIGINT/SIGTERM set a flag the loop checks; nothing else happens in the handler.
//! - [`LoopArgs`]: the command-line form of a loop's options, shared by every process binary and
//!   written by the launcher from a process-set file.

pub mod alloc_counter;
mod args;
mod health;
mod lock_step;
pub mod realtime;
mod schedule;
pub mod signals;
mod stats;
mod task;

pub use args::{LoopArgs, LoopArgsError};
pub use lock_step::LockStepLoop;
pub use schedule::{FixedRateLoop, InputWait, LoopError, LoopOptions, Tick};
pub use signals::StopToken;
pub use stats::{LoopStats, LoopSummary, Percentiles};
pub use task::{run, run_lock_step, Finished, Flow, Task};
