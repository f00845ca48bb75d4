//! A QTM real-time server: the little-endian TCP command port, 6D parameters, and a rigid body
//! streamed on a known trajectory (UDP when asked for a port, else on TCP), with optional
//! dropouts (the body reported unseen, as QTM does with NaN). The body either follows a script
//! or is wherever a driver (a plant moved by the PLC emulator's drives) last put it.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::qtm::packet::{encode, packet_type};

#[derive(Debug, Clone)]
pub struct QtmEmulatorConfig {
    pub body: String,
    /// Frames per second streamed for `AllFrames` (and the cap for `Frequency:n`).
    pub camera_rate_hz: u32,
    /// Every this many seconds the body goes unseen for `dropout_ms` (0 = never).
    pub dropout_every_s: f64,
    pub dropout_ms: f64,
    pub motion: BodyMotion,
    /// SCHED_FIFO priority of the streaming thread, where the OS allows it: the QTM computer is
    /// another machine in the basin, whose frames this machine's load does not delay. None:
    /// the default scheduler.
    pub stream_priority: Option<i32>,
}

/// Where the emulated rigid body is.
#[derive(Debug, Clone, Default)]
pub enum BodyMotion {
    /// The scripted figure of [`trajectory`]: thrust changes nothing.
    #[default]
    Scripted,
    /// Wherever its driver last put it: `None` until the first pose, or when the driver has
    /// lost it (streamed as unseen).
    Driven(Arc<Mutex<Option<QtmPose>>>),
}

/// A rigid body as QTM streams it: global position (mm) and column-major rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QtmPose {
    pub position_mm: [f32; 3],
    pub rotation: [f32; 9],
}

/// The body's model-scale trajectory in QTM's global frame (mm, z up): a slow figure in the
/// basin with a yaw swing, so positions, heading and velocities are all exercised.
pub fn trajectory(t_s: f64) -> ([f64; 3], f64) {
    use std::f64::consts::TAU;
    let x = 1500.0 + 400.0 * (TAU * t_s / 20.0).sin();
    let y = -800.0 + 250.0 * (TAU * t_s / 13.0).sin();
    let yaw_deg = 8.0 * (TAU * t_s / 17.0).sin();
    ([x, y, 50.0], yaw_deg)
}

fn rotation_about_z(deg: f64) -> [f32; 9] {
    let (s, c) = deg.to_radians().sin_cos();
    [
        c as f32, s as f32, 0.0, -s as f32, c as f32, 0.0, 0.0, 0.0, 1.0,
    ]
}

fn parameters_xml(body: &str) -> String {
    format!(
        "<QTM_Parameters_Ver_1.25><The_6D><Bodies>3</Bodies>\
         <Body><Name>wand</Name><Color R=\"255\" G=\"0\" B=\"0\"/><Points></Points></Body>\
         <Body><Name>{body}</Name><Color R=\"0\" G=\"255\" B=\"0\"/><Points></Points></Body>\
         <Body><Name>calibration frame</Name><Points></Points></Body>\
         <Euler><First>Roll</First><Second>Pitch</Second><Third>Yaw</Third></Euler></The_6D></QTM_Parameters_Ver_1.25>"
    )
}

enum Stream {
    Off,
    Udp { to: SocketAddr, period: Duration },
    Tcp { period: Duration },
}

fn period_of(args: &str, cfg: &QtmEmulatorConfig) -> Duration {
    let rate = args
        .split_whitespace()
        .find_map(|a| {
            a.to_ascii_lowercase()
                .strip_prefix("frequency:")
                .and_then(|v| v.parse::<u32>().ok())
        })
        .unwrap_or(cfg.camera_rate_hz)
        .clamp(1, cfg.camera_rate_hz.max(1));
    Duration::from_secs_f64(1.0 / rate as f64)
}

fn serve_client(mut tcp: TcpStream, cfg: QtmEmulatorConfig, stop: Arc<AtomicBool>) {
    let peer = match tcp.peer_addr() {
        Ok(p) => p,
        Err(_) => return,
    };
    tcp.set_nodelay(true).ok();
    if let Some(p) = cfg.stream_priority {
        // Refused without privileges: the stream then runs as before, only less regularly.
        let _ = fixed_rate::realtime::set_fifo(p);
        fixed_rate::realtime::minimise_timer_slack();
    }
    if tcp
        .write_all(&encode::text(
            packet_type::COMMAND,
            "QTM RT Interface connected",
        ))
        .is_err()
    {
        return;
    }
    let udp = match UdpSocket::bind("127.0.0.1:0").or_else(|_| UdpSocket::bind("0.0.0.0:0")) {
        Ok(u) => u,
        Err(_) => return,
    };
    let mut buf = Vec::new();
    let mut chunk = [0u8; 2048];
    let mut stream = Stream::Off;
    let start = Instant::now();
    let mut next = Instant::now();
    let mut frame = 0u32;
    while !stop.load(Ordering::Relaxed) {
        // Wait for a command, at most until the next frame is due, so frames leave on time
        // (a fixed 1 ms poll would make them up to a millisecond late, and irregular).
        let wait = match stream {
            Stream::Off => Duration::from_millis(1),
            _ => next
                .saturating_duration_since(Instant::now())
                .clamp(Duration::from_micros(20), Duration::from_millis(1)),
        };
        // ppoll, not a read timeout: that rounds up to kernel ticks and would send frames
        // late and in bunches. After it says readable, a read does not block.
        if shared_types::time::readable_within(std::os::fd::AsRawFd::as_raw_fd(&tcp), wait) {
            match tcp.read(&mut chunk) {
                Ok(0) => return,
                Ok(n) => buf.extend_from_slice(&chunk[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => return,
            }
        }
        while buf.len() >= 8 {
            let size = u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as usize;
            if !(8..=65536).contains(&size) {
                return; // garbage from the client: drop it, as QTM would
            }
            if buf.len() < size {
                break;
            }
            let text: String = String::from_utf8_lossy(&buf[8..size])
                .trim_end_matches('\0')
                .to_string();
            buf.drain(..size);
            let lower = text.to_ascii_lowercase();
            let reply = if let Some(v) = lower.strip_prefix("version ") {
                // Versions compare as (major, minor): 1.25 is newer than 1.8.
                let parsed = v
                    .trim()
                    .split_once('.')
                    .and_then(|(a, b)| Some((a.parse::<u32>().ok()?, b.parse::<u32>().ok()?)));
                match parsed {
                    Some(ver) if ver >= (1, 8) => Some(encode::text(
                        packet_type::COMMAND,
                        &format!("Version set to {}", v.trim()),
                    )),
                    _ => Some(encode::text(packet_type::ERROR, "Version NOT supported")),
                }
            } else if lower == "qtmversion" {
                Some(encode::text(
                    packet_type::COMMAND,
                    "QTM Version is 2.18 (Holdfast emulator)",
                ))
            } else if lower == "byteorder" {
                Some(encode::text(
                    packet_type::COMMAND,
                    "Byte order is little endian",
                ))
            } else if lower == "getstate" {
                Some(encode::packet(packet_type::EVENT, &[3]))
            } else if lower.starts_with("getparameters") {
                Some(encode::text(packet_type::XML, &parameters_xml(&cfg.body)))
            } else if lower == "streamframes stop" {
                stream = Stream::Off;
                None
            } else if let Some(args) = lower.strip_prefix("streamframes ") {
                let period = period_of(args, &cfg);
                let udp_port = args
                    .split_whitespace()
                    .find_map(|a| a.strip_prefix("udp:").and_then(|p| p.parse::<u16>().ok()));
                stream = match udp_port {
                    Some(port) => Stream::Udp {
                        to: SocketAddr::new(peer.ip(), port),
                        period,
                    },
                    None => Stream::Tcp { period },
                };
                next = Instant::now();
                None
            } else {
                Some(encode::text(packet_type::ERROR, "Parse Error"))
            };
            if let Some(r) = reply {
                if tcp.write_all(&r).is_err() {
                    return;
                }
            }
        }
        let period = match &stream {
            Stream::Off => continue,
            Stream::Udp { period, .. } | Stream::Tcp { period } => *period,
        };
        if Instant::now() < next {
            continue;
        }
        // Stamped with the frame's capture time, as QTM's cameras do: exactly one period
        // apart, however late this thread sends it.
        let t = next.saturating_duration_since(start).as_secs_f64();
        next += period;
        frame += 1;
        let pose = match &cfg.motion {
            BodyMotion::Scripted => {
                let (p, yaw) = trajectory(t);
                Some(QtmPose {
                    position_mm: p.map(|v| v as f32),
                    rotation: rotation_about_z(yaw),
                })
            }
            // A poisoned lock means the driver panicked: the body is lost, not frozen.
            BodyMotion::Driven(slot) => slot.lock().ok().and_then(|p| *p),
        };
        let dropout = cfg.dropout_every_s > 0.0
            && (t % cfg.dropout_every_s) * 1000.0 >= cfg.dropout_every_s * 1000.0 - cfg.dropout_ms;
        let nan = [f32::NAN; 3];
        let target = match pose {
            Some(p) if !dropout => (p.position_mm, p.rotation),
            _ => (nan, [f32::NAN; 9]),
        };
        let bodies = [(nan, [f32::NAN; 9]), target, (nan, [f32::NAN; 9])];
        let packet = encode::six_d_frame((t * 1e6) as u64, frame, &bodies);
        let ok = match &stream {
            Stream::Udp { to, .. } => udp.send_to(&packet, to).is_ok(),
            Stream::Tcp { .. } => tcp.write_all(&packet).is_ok(),
            Stream::Off => true,
        };
        if !ok {
            return;
        }
    }
}

/// Serves QTM clients on `listener` until `stop` is set.
pub fn run(
    listener: TcpListener,
    cfg: QtmEmulatorConfig,
    stop: Arc<AtomicBool>,
) -> std::io::Result<()> {
    listener.set_nonblocking(true)?;
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((tcp, _)) => {
                tcp.set_nonblocking(false)?;
                let (cfg, stop) = (cfg.clone(), stop.clone());
                std::thread::spawn(move || serve_client(tcp, cfg, stop));
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
