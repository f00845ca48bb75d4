//! Stop requests. SIGINT and SIGTERM only set an atomic flag (async-signal-safe); loops check
//! it at every wake-up. The handlers are installed without SA_RESTART, so a sleeping
//! clock_nanosleep returns EINTR and the loop notices at once.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Arc, Once};

static STOP: AtomicBool = AtomicBool::new(false);
static LAST_SIGNAL: AtomicI32 = AtomicI32::new(0);
static INSTALL: Once = Once::new();

extern "C" fn on_stop_signal(sig: libc::c_int) {
    LAST_SIGNAL.store(sig, Ordering::SeqCst);
    STOP.store(true, Ordering::SeqCst);
}

/// Installs the SIGINT/SIGTERM handlers (once per process).
pub fn install_stop_handlers() {
    INSTALL.call_once(|| {
        for sig in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: a zeroed sigaction with a plain handler and an empty mask is valid; the
            // handler only touches atomics.
            unsafe {
                let mut action: libc::sigaction = std::mem::zeroed();
                action.sa_sigaction = on_stop_signal as *const () as usize;
                libc::sigemptyset(&mut action.sa_mask);
                action.sa_flags = 0;
                libc::sigaction(sig, &action, std::ptr::null_mut());
            }
        }
        // A file-size limit (`ulimit -f`) then fails the write with EFBIG, which the writer
        // names and salvages after, as it does a full disk's ENOSPC, instead of killing the
        // process with its recording unfinished. Children inherit it.
        // SAFETY: setting a signal's disposition to ignore.
        unsafe { libc::signal(libc::SIGXFSZ, libc::SIG_IGN) };
    });
}

/// The environment variable a launcher sets to the number of a pipe's write end: the process
/// writes one byte there once its first loop has started (stop handlers installed, its ports
/// opened before), so that the launcher reports it started only then, and a Ctrl-C right after
/// is a clean stop.
pub const READY_FD_ENV: &str = "HOLDFAST_READY_FD";

static READY: Once = Once::new();

/// Tells the launcher (if one waits, see [`READY_FD_ENV`]) that this process is ready: once per
/// process, from the first loop's start.
pub fn announce_ready() {
    READY.call_once(|| {
        let Some(fd) = std::env::var(READY_FD_ENV)
            .ok()
            .and_then(|v| v.parse::<libc::c_int>().ok())
            .filter(|fd| *fd > 2)
        else {
            return;
        };
        // SAFETY: writing one byte from a valid buffer and closing a descriptor the launcher
        // gave this process for that alone.
        unsafe {
            libc::write(fd, b"R".as_ptr().cast(), 1);
            libc::close(fd);
        }
    });
}

/// True once SIGINT/SIGTERM arrived or [`request_stop`] was called.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Asks every loop in this process to stop (as a signal would).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

/// A stop request for one loop or a group of loops (a process's threads share one). Tripping
/// it stops only the loops that hold it — a test's loop, a process's own threads — never the
/// rest of the process; every token also reads as stopped once SIGINT or SIGTERM arrived, so a
/// set still stops as a whole.
#[derive(Debug, Clone, Default)]
pub struct StopToken(Arc<AtomicBool>);

/// The same token (not merely two tokens in the same state).
impl PartialEq for StopToken {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl StopToken {
    pub fn new() -> Self {
        Self::default()
    }

    /// Stops the loops holding this token at their next wake-up (at most a period away).
    pub fn stop(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::SeqCst) || stop_requested()
    }
}

/// The last stop signal received (0 if none).
pub fn last_signal() -> i32 {
    LAST_SIGNAL.load(Ordering::SeqCst)
}
