//! A recording cut short — a full disk, a crash, a killed process — made readable again, in
//! place: everything up to the last complete record (a chunk holds its messages whole) is kept,
//! the incomplete record after it is cut off, and the file is closed as MCAP closes a file
//! (a data-end record, a footer without a summary section, the magic). Every MCAP reader then
//! reads it: without a summary, readers stream it from the start (the Python `mcap` reader,
//! Foxglove, `holdfast replay` and `export`).
//!
//! Cutting comes first, so on a full disk the blocks of the incomplete record are free again
//! for the 50 bytes that close the file.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::error::RecordingError;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
const OP_FOOTER: u8 = 0x02;
const OP_DATA_END: u8 = 0x0f;

/// What [`salvage`] kept and cut.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Salvaged {
    /// Bytes of complete records kept (the magic included).
    pub kept_bytes: u64,
    /// Bytes cut off: an incomplete record, or an unfinished summary.
    pub cut_bytes: u64,
    /// Complete records kept (header, schemas, channels, chunks, indexes, attachments, ...).
    pub records: u64,
}

/// Makes the recording `path` readable in place (see the module's description). A file that
/// does not start as MCAP is refused, untouched.
pub fn salvage(path: &Path) -> Result<Salvaged, RecordingError> {
    let io = |what: &'static str| move |e| RecordingError::io(what, path, e);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(io("opening"))?;
    let len = file.metadata().map_err(io("reading"))?.len();
    let mut magic = [0u8; 8];
    if len < 8 || file.read_exact(&mut magic).is_err() || &magic != MAGIC {
        return Err(RecordingError::io(
            "salvaging",
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                "not an MCAP recording (no MCAP magic at its start)",
            ),
        ));
    }
    // Walk the records: opcode (1 byte), length (u64 LE), content. Stop at the first that is
    // not whole, and at the data section's end (what follows is a summary being written).
    let mut at = 8u64;
    let mut records = 0;
    loop {
        let mut head = [0u8; 9];
        if at + 9 > len {
            break;
        }
        file.seek(SeekFrom::Start(at)).map_err(io("reading"))?;
        file.read_exact(&mut head).map_err(io("reading"))?;
        let opcode = head[0];
        let length = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0; 8]));
        if opcode == OP_DATA_END || opcode == OP_FOOTER {
            break;
        }
        let Some(end) = (at + 9).checked_add(length).filter(|e| *e <= len) else {
            break;
        };
        at = end;
        records += 1;
    }
    file.set_len(at).map_err(io("cutting"))?;
    file.seek(SeekFrom::Start(at)).map_err(io("closing"))?;
    let mut tail = Vec::with_capacity(50);
    // Data end: the data section's CRC, 0 = not given.
    tail.push(OP_DATA_END);
    tail.extend_from_slice(&4u64.to_le_bytes());
    tail.extend_from_slice(&0u32.to_le_bytes());
    // Footer: no summary section (start 0, offsets 0), CRC 0 = not given.
    tail.push(OP_FOOTER);
    tail.extend_from_slice(&20u64.to_le_bytes());
    tail.extend_from_slice(&0u64.to_le_bytes());
    tail.extend_from_slice(&0u64.to_le_bytes());
    tail.extend_from_slice(&0u32.to_le_bytes());
    tail.extend_from_slice(MAGIC);
    file.write_all(&tail).map_err(io("closing"))?;
    file.sync_all().map_err(io("closing"))?;
    Ok(Salvaged {
        kept_bytes: at,
        cut_bytes: len - at,
        records,
    })
}
