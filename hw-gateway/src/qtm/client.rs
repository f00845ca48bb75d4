//! The QTM client session: TCP commands on the little-endian port, frames over UDP.
//!
//! connect → welcome → `Version 1.25` → `GetParameters 6D` (resolve the body by name) →
//! `StreamFrames Frequency:n UDP:port 6D`. The TCP socket stays open and is read throughout:
//! events, errors and NoMoreData arrive there.

use std::io::{Read, Write};
use std::net::{IpAddr, TcpStream, UdpSocket};
use std::time::Duration;

use thiserror::Error;

use super::packet::{self, encode, packet_type, Packet};

pub const PROTOCOL_VERSION: &str = "1.25";

#[derive(Debug, Error)]
pub enum QtmError {
    #[error("QTM at {addr}: {what}: {source}")]
    Io {
        addr: String,
        what: &'static str,
        source: std::io::Error,
    },
    #[error("QTM at {addr}: {0}", addr = .1)]
    Protocol(String, String),
    #[error("QTM at {addr}: malformed packet: {err}")]
    Parse {
        addr: String,
        err: packet::ParseError,
    },
}

pub struct QtmSession {
    pub tcp: TcpStream,
    pub udp: UdpSocket,
    pub qtm_ip: IpAddr,
    pub body_index: usize,
    pub body_names: Vec<String>,
    addr: String,
    buffer: Vec<u8>,
}

/// Reads one whole packet from a TCP stream (blocking, with the socket's timeout).
pub fn read_packet(tcp: &mut TcpStream, addr: &str) -> Result<Packet, QtmError> {
    let mut head = [0u8; packet::HEADER_LEN];
    tcp.read_exact(&mut head).map_err(|e| QtmError::Io {
        addr: addr.into(),
        what: "reading",
        source: e,
    })?;
    let (size, _) = packet::header(&head).map_err(|err| QtmError::Parse {
        addr: addr.into(),
        err,
    })?;
    let mut whole = head.to_vec();
    whole.resize(size, 0);
    tcp.read_exact(&mut whole[packet::HEADER_LEN..])
        .map_err(|e| QtmError::Io {
            addr: addr.into(),
            what: "reading",
            source: e,
        })?;
    packet::parse(&whole).map_err(|err| QtmError::Parse {
        addr: addr.into(),
        err,
    })
}

fn send(tcp: &mut TcpStream, addr: &str, command: &str) -> Result<(), QtmError> {
    tcp.write_all(&encode::text(packet_type::COMMAND, command))
        .map_err(|e| QtmError::Io {
            addr: addr.into(),
            what: "sending",
            source: e,
        })
}

/// The next answer to a command: a command or XML packet; an error packet is an error; events
/// and data in between are skipped.
fn answer(tcp: &mut TcpStream, addr: &str) -> Result<Packet, QtmError> {
    loop {
        match read_packet(tcp, addr)? {
            Packet::Error(e) => {
                return Err(QtmError::Protocol(format!("QTM refused: {e}"), addr.into()))
            }
            p @ (Packet::Command(_) | Packet::Xml(_)) => return Ok(p),
            _ => continue,
        }
    }
}

impl QtmSession {
    /// Opens a session and starts streaming `body` at `rate_hz` to a UDP port of ours.
    pub fn connect(
        host: &str,
        port: u16,
        body: &str,
        rate_hz: u32,
        timeout: Duration,
    ) -> Result<Self, QtmError> {
        let addr = format!("{host}:{port}");
        let mut tcp =
            crate::net::connect(host, port, timeout).map_err(|(what, source)| QtmError::Io {
                addr: addr.clone(),
                what,
                source,
            })?;
        let peer = tcp.peer_addr().map_err(|e| QtmError::Io {
            addr: addr.clone(),
            what: "connecting",
            source: e,
        })?;
        match read_packet(&mut tcp, &addr)? {
            Packet::Command(c) if c.contains("QTM RT Interface connected") => {}
            Packet::Error(e) | Packet::Command(e) => {
                return Err(QtmError::Protocol(format!("connection refused: {e}"), addr))
            }
            other => {
                return Err(QtmError::Protocol(
                    format!("unexpected welcome {other:?}"),
                    addr,
                ))
            }
        }
        send(&mut tcp, &addr, &format!("Version {PROTOCOL_VERSION}"))?;
        match answer(&mut tcp, &addr)? {
            Packet::Command(c) if c.to_ascii_lowercase().contains("version set to") => {}
            other => {
                return Err(QtmError::Protocol(
                    format!("protocol {PROTOCOL_VERSION} not accepted: {other:?}"),
                    addr,
                ))
            }
        }
        send(&mut tcp, &addr, "GetParameters 6D")?;
        let xml = match answer(&mut tcp, &addr)? {
            Packet::Xml(x) => x,
            other => {
                return Err(QtmError::Protocol(
                    format!("expected the 6D parameters, got {other:?}"),
                    addr,
                ))
            }
        };
        let names = super::six_d_body_names(&xml);
        let body_index = super::resolve_body(&names, body)
            .map_err(|e| QtmError::Protocol(e.to_string(), addr.clone()))?;
        let udp = UdpSocket::bind((
            if peer.ip().is_loopback() {
                "127.0.0.1"
            } else {
                "0.0.0.0"
            },
            0,
        ))
        .map_err(|e| QtmError::Io {
            addr: addr.clone(),
            what: "binding UDP",
            source: e,
        })?;
        let udp_port = udp
            .local_addr()
            .map_err(|e| QtmError::Io {
                addr: addr.clone(),
                what: "binding UDP",
                source: e,
            })?
            .port();
        send(
            &mut tcp,
            &addr,
            &format!("StreamFrames Frequency:{rate_hz} UDP:{udp_port} 6D"),
        )?;
        // Non-blocking reads from now on: the position loop polls TCP between datagrams, and a
        // read timeout would block it for a whole kernel tick (4 ms at HZ = 250), not 1 ms.
        tcp.set_nonblocking(true).map_err(|e| QtmError::Io {
            addr: addr.clone(),
            what: "making the TCP channel non-blocking",
            source: e,
        })?;
        Ok(Self {
            tcp,
            udp,
            qtm_ip: peer.ip(),
            body_index,
            body_names: names,
            addr,
            buffer: Vec::new(),
        })
    }

    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// Packets that have arrived on TCP so far (never blocks).
    /// Err means the connection is gone.
    pub fn poll_tcp(&mut self, out: &mut Vec<Packet>) -> Result<(), QtmError> {
        let mut chunk = [0u8; 4096];
        loop {
            match self.tcp.read(&mut chunk) {
                Ok(0) => {
                    return Err(QtmError::Protocol(
                        "connection closed by QTM".into(),
                        self.addr.clone(),
                    ))
                }
                Ok(n) => self.buffer.extend_from_slice(&chunk[..n]),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    break
                }
                Err(e) => {
                    return Err(QtmError::Io {
                        addr: self.addr.clone(),
                        what: "reading",
                        source: e,
                    })
                }
            }
        }
        while self.buffer.len() >= packet::HEADER_LEN {
            let (size, _) = packet::header(&self.buffer).map_err(|err| QtmError::Parse {
                addr: self.addr.clone(),
                err,
            })?;
            if self.buffer.len() < size {
                break;
            }
            let p = packet::parse(&self.buffer[..size]).map_err(|err| QtmError::Parse {
                addr: self.addr.clone(),
                err,
            })?;
            out.push(p);
            self.buffer.drain(..size);
        }
        Ok(())
    }
}
