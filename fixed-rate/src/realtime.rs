//! Real-time process setup. Each step either works or is refused by the OS; refusals are
//! collected and reported once, and the loop runs anyway (docs/realtime.md).

use std::fs::File;
use std::io::Write;

/// What was asked for and what the OS granted.
#[derive(Debug, Default)]
pub struct RealtimeReport {
    pub granted: Vec<String>,
    pub refused: Vec<String>,
    /// Held open for as long as the loop lives: closing it releases the latency request.
    pub cpu_dma_latency: Option<File>,
}

impl RealtimeReport {
    pub fn describe(&self) -> String {
        let mut s = String::new();
        if !self.granted.is_empty() {
            s += &self.granted.join(", ");
        } else {
            s += "SCHED_OTHER, not pinned";
        }
        if !self.refused.is_empty() {
            s += "; refused: ";
            s += &self.refused.join("; ");
        }
        s
    }
}

/// A real-time setting the OS refused (the message keeps the OS's reason).
#[derive(Debug, thiserror::Error)]
pub enum RealtimeError {
    #[error("cannot list CPU cores")]
    NoCoreList,
    #[error("core {core} does not exist (cores: {cores})")]
    NoSuchCore { core: usize, cores: usize },
    #[error("pinning to core {0} failed")]
    Pin(usize),
    #[error("{0}")]
    Os(#[from] std::io::Error),
}

/// Pins the calling thread to `core`.
pub fn pin_to_core(core: usize) -> Result<(), RealtimeError> {
    let ids = core_affinity::get_core_ids().ok_or(RealtimeError::NoCoreList)?;
    let id = ids
        .iter()
        .find(|c| c.id == core)
        .ok_or(RealtimeError::NoSuchCore {
            core,
            cores: ids.len(),
        })?;
    if core_affinity::set_for_current(*id) {
        Ok(())
    } else {
        Err(RealtimeError::Pin(core))
    }
}

/// SCHED_FIFO at `priority` for the calling thread.
pub fn set_fifo(priority: i32) -> Result<(), RealtimeError> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: param is a valid sched_param; pid 0 is the calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error().into())
    }
}

/// mlockall(MCL_CURRENT | MCL_FUTURE).
pub fn lock_memory() -> Result<(), RealtimeError> {
    // SAFETY: plain syscall.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error().into())
    }
}

/// Holds /dev/cpu_dma_latency at 0 µs (what cyclictest does) while the file stays open.
pub fn hold_cpu_dma_latency() -> Result<File, RealtimeError> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/cpu_dma_latency")?;
    f.write_all(&0i32.to_ne_bytes())?;
    Ok(f)
}

/// Lowers the timer slack (50 µs by default for SCHED_OTHER) to 1 ns, so absolute sleeps are
/// not rounded late on purpose.
pub fn minimise_timer_slack() {
    // SAFETY: plain prctl; failure only leaves the default slack.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) };
}

/// Applies every requested setting, in the order that matters: pin first (so the FIFO thread
/// starts on its core), then FIFO, then lock memory.
pub fn apply(
    core: Option<usize>,
    priority: Option<i32>,
    lock: bool,
    dma_latency: bool,
) -> RealtimeReport {
    let mut r = RealtimeReport::default();
    minimise_timer_slack();
    if let Some(core) = core {
        match pin_to_core(core) {
            Ok(()) => r.granted.push(format!("pinned to core {core}")),
            Err(e) => r.refused.push(format!("pin to core {core}: {e}")),
        }
    }
    if let Some(p) = priority {
        match set_fifo(p) {
            Ok(()) => r.granted.push(format!("SCHED_FIFO {p}")),
            Err(e) => r
                .refused
                .push(format!("SCHED_FIFO {p}: {e} (running SCHED_OTHER)")),
        }
    }
    if lock {
        match lock_memory() {
            Ok(()) => r.granted.push("memory locked".into()),
            Err(e) => r.refused.push(format!("mlockall: {e}")),
        }
    }
    if dma_latency {
        match hold_cpu_dma_latency() {
            Ok(f) => {
                r.granted.push("cpu_dma_latency 0".into());
                r.cpu_dma_latency = Some(f);
            }
            Err(e) => r.refused.push(format!("/dev/cpu_dma_latency: {e}")),
        }
    }
    r
}
