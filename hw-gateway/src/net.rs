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
