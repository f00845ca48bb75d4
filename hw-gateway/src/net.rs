//! Connecting to a basin peer (QTM, PLC) by host name or address, with a deadline.

use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Resolves `host:port` and connects within `timeout`, with TCP_NODELAY and the same timeout
/// on reads and writes. Err says which step failed.
pub fn connect(
    host: &str,
    port: u16,
    timeout: Duration,
) -> Result<TcpStream, (&'static str, std::io::Error)> {
    let addr = format!("{host}:{port}");
    let sock: SocketAddr = addr
        .to_socket_addrs()
        .map_err(|e| ("resolving", e))?
        .next()
        .ok_or((
            "resolving",
            std::io::Error::new(std::io::ErrorKind::NotFound, "no address"),
        ))?;
    let tcp = TcpStream::connect_timeout(&sock, timeout).map_err(|e| ("connecting", e))?;
    tcp.set_nodelay(true).ok();
    tcp.set_read_timeout(Some(timeout)).ok();
    tcp.set_write_timeout(Some(timeout)).ok();
    Ok(tcp)
}

/// Waits until `fd` is readable or `timeout` has passed; true when readable. ppoll(2) keeps
/// the timeout to the microsecond, where a socket read timeout (SO_RCVTIMEO) rounds up to
/// kernel ticks: on this project's machines a 1 ms read timeout blocks 5–12 ms.
pub fn readable_within(fd: std::os::fd::RawFd, timeout: Duration) -> bool {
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

#[cfg(test)]
mod tests {
    use std::io::Write;
    use std::os::fd::AsRawFd;
    use std::time::Duration;

    #[test]
    fn readable_within_says_whether_data_or_a_hangup_is_waiting() {
        let (mut a, b) = std::os::unix::net::UnixStream::pair().unwrap();
        let fd = b.as_raw_fd();
        assert!(!super::readable_within(fd, Duration::from_micros(200)));
        a.write_all(b"x").unwrap();
        assert!(super::readable_within(fd, Duration::from_millis(100)));
        drop(a);
        // Still readable after the peer hung up (the byte, then end of stream).
        assert!(super::readable_within(fd, Duration::ZERO));
    }
}
