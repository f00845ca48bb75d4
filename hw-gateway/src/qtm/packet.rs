//! The QTM real-time protocol's packets (little-endian, protocol ≥ 1.8), parsed without trust:
//! every length is checked against the bytes actually there, unknown component types are
//! skipped by their size field, and any inconsistency is an error, never a panic.
//! Wire layouts: docs/qtm-rt-protocol.md.

use thiserror::Error;

pub const HEADER_LEN: usize = 8;
/// Largest packet accepted (QTM frames with many bodies stay far below this).
pub const MAX_PACKET_LEN: usize = 1 << 20;

pub mod packet_type {
    pub const ERROR: u32 = 0;
    pub const COMMAND: u32 = 1;
    pub const XML: u32 = 2;
    pub const DATA: u32 = 3;
    pub const NO_MORE_DATA: u32 = 4;
    pub const EVENT: u32 = 6;
}

pub mod component_type {
    pub const SIX_D: u32 = 5;
    pub const SIX_D_EULER: u32 = 6;
    pub const SIX_D_RESIDUAL: u32 = 11;
    pub const SIX_D_EULER_RESIDUAL: u32 = 12;
}

/// Events after which the position reference is gone.
pub const REFERENCE_LOST_EVENTS: [u8; 4] = [2, 4, 9, 12];

#[derive(Debug, Error, PartialEq, Eq)]
pub enum ParseError {
    #[error("packet shorter than its header ({0} bytes)")]
    Truncated(usize),
    #[error("packet says {said} bytes, {got} present")]
    SizeMismatch { said: usize, got: usize },
    #[error("packet size {0} outside 8..={MAX_PACKET_LEN}")]
    BadSize(usize),
    #[error("data packet body too short ({0} bytes)")]
    DataTooShort(usize),
    #[error("component {index} says {size} bytes, {left} left")]
    ComponentOverrun {
        index: usize,
        size: usize,
        left: usize,
    },
    #[error("component {index} of type {kind}: {bodies} bodies need {need} bytes, {have} present")]
    BodiesOverrun {
        index: usize,
        kind: u32,
        bodies: usize,
        need: usize,
        have: usize,
    },
    #[error("event packet without its event byte")]
    EmptyEvent,
    #[error("unknown packet type {0}")]
    UnknownType(u32),
}

/// One rigid body of a frame: position in mm and orientation, as sent (NaN = not seen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body6d {
    pub position_mm: [f32; 3],
    /// Rotation matrix, column-major as sent (r11 r21 r31 r12 …), when the component has one.
    pub rotation: Option<[f32; 9]>,
    /// Euler angles (degrees, in QTM's configured convention), when the component has them.
    pub euler_deg: Option<[f32; 3]>,
    pub residual: Option<f32>,
}

impl Body6d {
    /// Seen: every number it carries is finite.
    pub fn is_seen(&self) -> bool {
        self.position_mm.iter().all(|v| v.is_finite())
            && self
                .rotation
                .is_none_or(|r| r.iter().all(|v| v.is_finite()))
            && self
                .euler_deg
                .is_none_or(|e| e.iter().all(|v| v.is_finite()))
    }
}

/// A 6-DOF component of a data packet.
#[derive(Debug, Clone, PartialEq)]
pub struct SixDComponent {
    pub kind: u32,
    pub drop_rate_permille: u16,
    pub out_of_sync_permille: u16,
    pub bodies: Vec<Body6d>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct DataFrame {
    pub timestamp_us: u64,
    pub frame_number: u32,
    pub six_d: Vec<SixDComponent>,
    /// Components of other types, skipped: (type, size).
    pub skipped: Vec<(u32, usize)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Packet {
    Error(String),
    Command(String),
    Xml(String),
    Data(DataFrame),
    NoMoreData,
    Event(u8),
    /// A type this client has no use for (C3D, QTM file, discovery): kept as its type.
    Other(u32),
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// Size and type of a packet from its first 8 bytes (for reading a TCP stream).
pub fn header(b: &[u8]) -> Result<(usize, u32), ParseError> {
    if b.len() < HEADER_LEN {
        return Err(ParseError::Truncated(b.len()));
    }
    let size = u32_at(b, 0) as usize;
    if !(HEADER_LEN..=MAX_PACKET_LEN).contains(&size) {
        return Err(ParseError::BadSize(size));
    }
    Ok((size, u32_at(b, 4)))
}

fn text(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).into_owned()
}

/// Parses one whole packet (a UDP datagram, or a packet cut from the TCP stream).
pub fn parse(b: &[u8]) -> Result<Packet, ParseError> {
    let (size, kind) = header(b)?;
    if size != b.len() {
        return Err(ParseError::SizeMismatch {
            said: size,
            got: b.len(),
        });
    }
    let body = &b[HEADER_LEN..];
    Ok(match kind {
        packet_type::ERROR => Packet::Error(text(body)),
        packet_type::COMMAND => Packet::Command(text(body)),
        packet_type::XML => Packet::Xml(text(body)),
        packet_type::DATA => Packet::Data(parse_data(body)?),
        packet_type::NO_MORE_DATA => Packet::NoMoreData,
        packet_type::EVENT => Packet::Event(*body.first().ok_or(ParseError::EmptyEvent)?),
        5 | 7 | 8 => Packet::Other(kind),
        other => return Err(ParseError::UnknownType(other)),
    })
}

/// Checks a data packet's body and hands each component (index, type, bytes) to `f`, in order.
fn walk_components(
    b: &[u8],
    mut f: impl FnMut(usize, u32, &[u8]) -> Result<(), ParseError>,
) -> Result<(u64, u32), ParseError> {
    if b.len() < 16 {
        return Err(ParseError::DataTooShort(b.len()));
    }
    let timestamp_us = u64::from_le_bytes(b[0..8].try_into().expect("8 bytes"));
    let frame_number = u32_at(b, 8);
    let count = u32_at(b, 12) as usize;
    let mut at = 16;
    for index in 0..count {
        let left = b.len() - at;
        if left < 8 {
            return Err(ParseError::ComponentOverrun {
                index,
                size: 8,
                left,
            });
        }
        let size = u32_at(b, at) as usize;
        let kind = u32_at(b, at + 4);
        if size < 8 || size > left {
            return Err(ParseError::ComponentOverrun { index, size, left });
        }
        f(index, kind, &b[at..at + size])?;
        at += size;
    }
    Ok((timestamp_us, frame_number))
}

fn stride(kind: u32) -> Option<usize> {
    match kind {
        component_type::SIX_D => Some(48),
        component_type::SIX_D_RESIDUAL => Some(52),
        component_type::SIX_D_EULER => Some(24),
        component_type::SIX_D_EULER_RESIDUAL => Some(28),
        _ => None,
    }
}

/// Body count of a 6-DOF component, checked against its size.
fn six_d_bodies(c: &[u8], kind: u32, stride: usize, index: usize) -> Result<usize, ParseError> {
    if c.len() < 16 {
        return Err(ParseError::BodiesOverrun {
            index,
            kind,
            bodies: 0,
            need: 16,
            have: c.len(),
        });
    }
    let bodies = u32_at(c, 8) as usize;
    let need = bodies
        .checked_mul(stride)
        .and_then(|n| n.checked_add(16))
        .unwrap_or(usize::MAX);
    if need > c.len() {
        return Err(ParseError::BodiesOverrun {
            index,
            kind,
            bodies,
            need,
            have: c.len(),
        });
    }
    Ok(bodies)
}

fn body_at(c: &[u8], kind: u32, stride: usize, k: usize) -> Body6d {
    let at = 16 + k * stride;
    let f = |i: usize| f32_at(c, at + 4 * i);
    let position_mm = [f(0), f(1), f(2)];
    let (rotation, euler_deg, residual) = match kind {
        component_type::SIX_D => (Some(std::array::from_fn(|i| f(3 + i))), None, None),
        component_type::SIX_D_RESIDUAL => {
            (Some(std::array::from_fn(|i| f(3 + i))), None, Some(f(12)))
        }
        component_type::SIX_D_EULER => (None, Some([f(3), f(4), f(5)]), None),
        _ => (None, Some([f(3), f(4), f(5)]), Some(f(6))),
    };
    Body6d {
        position_mm,
        rotation,
        euler_deg,
        residual,
    }
}

fn parse_data(b: &[u8]) -> Result<DataFrame, ParseError> {
    let mut six_d = Vec::new();
    let mut skipped = Vec::new();
    let (timestamp_us, frame_number) = walk_components(b, |index, kind, c| {
        match stride(kind) {
            Some(st) => {
                let n = six_d_bodies(c, kind, st, index)?;
                six_d.push(SixDComponent {
                    kind,
                    drop_rate_permille: u16::from_le_bytes([c[12], c[13]]),
                    out_of_sync_permille: u16::from_le_bytes([c[14], c[15]]),
                    bodies: (0..n).map(|k| body_at(c, kind, st, k)).collect(),
                });
            }
            None => skipped.push((kind, c.len())),
        }
        Ok(())
    })?;
    Ok(DataFrame {
        timestamp_us,
        frame_number,
        six_d,
        skipped,
    })
}

/// One body's pose from a data frame, with the frame's QTM timestamp and number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameBody {
    pub timestamp_us: u64,
    pub frame_number: u32,
    pub body: Body6d,
}

/// Preference among the 6-DOF component types when a frame carries several: the rotation
/// matrix forms first (the pose pipeline uses the matrix), plain before residual.
fn preference(kind: u32) -> usize {
    match kind {
        component_type::SIX_D => 0,
        component_type::SIX_D_RESIDUAL => 1,
        component_type::SIX_D_EULER => 2,
        _ => 3,
    }
}

/// The receive path's parse: body `index` of a data datagram, without allocating, taken from
/// the 6-DOF component of the most preferred type (see [`preference`]) whatever their order.
/// Ok(None) for other packet types or when no 6-DOF component holds that body; the same checks
/// as [`parse`] otherwise.
pub fn find_body(b: &[u8], index: usize) -> Result<Option<FrameBody>, ParseError> {
    let (size, kind) = header(b)?;
    if size != b.len() {
        return Err(ParseError::SizeMismatch {
            said: size,
            got: b.len(),
        });
    }
    if kind != packet_type::DATA {
        return Ok(None);
    }
    let mut found: Option<(usize, Body6d)> = None;
    let (timestamp_us, frame_number) = walk_components(&b[HEADER_LEN..], |i, kind, c| {
        if let Some(st) = stride(kind) {
            let n = six_d_bodies(c, kind, st, i)?;
            let better = found.is_none_or(|(p, _)| preference(kind) < p);
            if better && index < n {
                found = Some((preference(kind), body_at(c, kind, st, index)));
            }
        }
        Ok(())
    })?;
    Ok(found.map(|(_, body)| FrameBody {
        timestamp_us,
        frame_number,
        body,
    }))
}

/// Encoders, for the emulator and for clients' commands.
pub mod encode {
    use super::*;

    pub fn packet(kind: u32, body: &[u8]) -> Vec<u8> {
        let mut v = Vec::with_capacity(HEADER_LEN + body.len());
        v.extend(((HEADER_LEN + body.len()) as u32).to_le_bytes());
        v.extend(kind.to_le_bytes());
        v.extend(body);
        v
    }

    /// A NUL-terminated text packet (command, error, XML).
    pub fn text(kind: u32, s: &str) -> Vec<u8> {
        let mut body = s.as_bytes().to_vec();
        body.push(0);
        packet(kind, &body)
    }

    /// A data packet with one 6D component (rotation matrices column-major).
    pub fn six_d_frame(timestamp_us: u64, frame: u32, bodies: &[([f32; 3], [f32; 9])]) -> Vec<u8> {
        let mut comp = Vec::new();
        comp.extend(((16 + 48 * bodies.len()) as u32).to_le_bytes());
        comp.extend(component_type::SIX_D.to_le_bytes());
        comp.extend((bodies.len() as u32).to_le_bytes());
        comp.extend(0u16.to_le_bytes());
        comp.extend(0u16.to_le_bytes());
        for (p, r) in bodies {
            for v in p.iter().chain(r) {
                comp.extend(v.to_le_bytes());
            }
        }
        let mut body = Vec::new();
        body.extend(timestamp_us.to_le_bytes());
        body.extend(frame.to_le_bytes());
        body.extend(1u32.to_le_bytes());
        body.extend(comp);
        packet(packet_type::DATA, &body)
    }
}
