//! Host time. Every message carries the monotonic host time (CLOCK_MONOTONIC, ns) at which it
//! was produced; the clock is system-wide on Linux, so any reader can compute age and latency.
//! This is *wall* time, not vessel time: vessel time travels in `MessageHeader::vessel_time_s`.

/// Wall-clock nanoseconds since the Unix epoch (0 if the clock is before 1970): log times of
/// live recordings and of the live console.
pub fn unix_time_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

/// Nanoseconds on CLOCK_MONOTONIC.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: ts is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Age in seconds of something stamped at `stamp_ns`, seen at `now_ns` (0 if from the future).
pub fn age_s(stamp_ns: u64, now_ns: u64) -> f64 {
    now_ns.saturating_sub(stamp_ns) as f64 * 1e-9
}

/// Waits until `fd` is readable or `timeout` has passed; true when readable. ppoll(2) keeps
/// the timeout to the microsecond, where a socket read timeout (SO_RCVTIMEO) rounds up to
/// kernel ticks: on this project's machines a 1 ms read timeout blocks 5–12 ms.
pub fn readable_within(fd: std::os::fd::RawFd, timeout: std::time::Duration) -> bool {
    let mut pfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    let ts = libc::timespec {
        tv_sec: timeout.as_secs() as libc::time_t,
        tv_nsec: timeout.subsec_nanos() as libc::c_long,
    };
    // SAFETY: one valid pollfd and a valid timespec for the duration of the call; a null
    // signal mask leaves the thread's mask as it is.
    let n = unsafe { libc::ppoll(&mut pfd, 1, &ts, std::ptr::null()) };
    n > 0 && pfd.revents & (libc::POLLIN | libc::POLLHUP | libc::POLLERR) != 0
}

/// Watches whether a peer's output still *changes*: a frozen peer can keep publishing (fresh
/// host times, new sequence numbers) the same content. `key` is what must move — the vessel
/// time of a state, the controller cycle of a command.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ChangeWatch {
    last_key: Option<u64>,
    changed_at_ns: u64,
}

impl ChangeWatch {
    /// Records `key` seen at `now_ns`; returns how long (s) it has not changed.
    pub fn observe(&mut self, key: u64, now_ns: u64) -> f64 {
        if self.last_key != Some(key) {
            self.last_key = Some(key);
            self.changed_at_ns = now_ns;
        }
        age_s(self.changed_at_ns, now_ns)
    }

    /// Forgets the key (after a restart of the peer, say).
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use std::io::Write;
    use std::os::fd::AsRawFd;
    use std::time::Duration;

    use super::*;

    #[test]
    fn readable_within_says_whether_data_or_a_hangup_is_waiting() {
        let (mut a, b) = std::os::unix::net::UnixStream::pair().unwrap();
        let fd = b.as_raw_fd();
        assert!(!readable_within(fd, Duration::from_micros(200)));
        a.write_all(b"x").unwrap();
        assert!(readable_within(fd, Duration::from_millis(100)));
        drop(a);
        // Still readable after the peer hung up (the byte, then end of stream).
        assert!(readable_within(fd, Duration::ZERO));
    }

    #[test]
    fn a_key_that_stops_changing_ages() {
        let mut w = ChangeWatch::default();
        assert_eq!(w.observe(1, 1_000), 0.0);
        assert_eq!(w.observe(2, 2_000_000_000), 0.0);
        assert!((w.observe(2, 3_000_000_000) - 1.0).abs() < 1e-12);
        assert_eq!(w.observe(3, 4_000_000_000), 0.0);
    }

    #[test]
    fn monotonic_advances() {
        let a = monotonic_ns();
        std::thread::sleep(std::time::Duration::from_millis(2));
        let b = monotonic_ns();
        assert!(b >= a + 1_000_000, "{a} {b}");
        assert!((age_s(a, b) - (b - a) as f64 * 1e-9).abs() < 1e-12);
        assert_eq!(age_s(b, a), 0.0);
    }
}
