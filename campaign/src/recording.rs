//! Recordings: every message of a run in an MCAP file (so existing robotics tools can open
//! it), one channel per topic, each message the exact bytes of the `#[repr(C)]` struct that
//! crossed the process boundary (schema encoding `holdfast-repr-c`, named by type and size).
//! Reading back checks each channel's sequence numbers and counts gaps.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::Path;

use anyhow::{bail, Context};
use shared_types::ipc::Stamped;
use shared_types::{
    ControllerTelemetry, EnvironmentTruth, Setpoint, StateEstimate, ThrustCommand,
    ThrusterFeedback, VesselState,
};

/// A message type that can be recorded: plain numbers only, no padding (checked in tests), so
/// every byte is initialised and every bit pattern read back is a valid value.
pub trait Recordable: Stamped + Copy + Default {
    const TOPIC: &'static str;
    const TYPE: &'static str;
}

macro_rules! recordable {
    ($($t:ty => $topic:literal),*) => {$(
        impl Recordable for $t {
            const TOPIC: &'static str = $topic;
            const TYPE: &'static str = stringify!($t);
        }
    )*};
}
recordable!(
    VesselState => "vessel_state",
    ThrustCommand => "thrust_command",
    ThrusterFeedback => "thruster_feedback",
    Setpoint => "setpoint",
    ControllerTelemetry => "controller_telemetry",
    StateEstimate => "state_estimate",
    EnvironmentTruth => "environment_truth"
);

fn bytes_of<T: Recordable>(m: &T) -> &[u8] {
    // SAFETY: Recordable types are #[repr(C)] structs of f64/u64/u32 fields without padding
    // (see the tests), so all size_of::<T>() bytes are initialised.
    unsafe { std::slice::from_raw_parts(m as *const T as *const u8, std::mem::size_of::<T>()) }
}

fn from_bytes<T: Recordable>(b: &[u8]) -> Option<T> {
    if b.len() != std::mem::size_of::<T>() {
        return None;
    }
    // SAFETY: the length matches and every bit pattern is a valid T (plain numbers).
    Some(unsafe { std::ptr::read_unaligned(b.as_ptr() as *const T) })
}

/// Writes a recording under `<name>.partial` and gives it its final name only when it is
/// complete ([`Recorder::finish`]), so an interrupted run never leaves a partial file under the
/// name of a complete one.
pub struct Recorder {
    writer: mcap::Writer<BufWriter<std::fs::File>>,
    channels: BTreeMap<&'static str, u16>,
    sequence: BTreeMap<&'static str, u32>,
    path: std::path::PathBuf,
    partial: std::path::PathBuf,
}

/// Where a recording lives while it is being written.
pub fn partial_path(path: &Path) -> std::path::PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

impl Recorder {
    pub fn create(path: &Path) -> anyhow::Result<Self> {
        let partial = partial_path(path);
        let file = std::fs::File::create(&partial)
            .with_context(|| format!("creating {}", partial.display()))?;
        let writer = mcap::Writer::new(BufWriter::new(file))
            .with_context(|| format!("writing {}", partial.display()))?;
        Ok(Self {
            writer,
            channels: BTreeMap::new(),
            sequence: BTreeMap::new(),
            path: path.to_path_buf(),
            partial,
        })
    }

    /// Records `m` (its header must already carry sequence and times).
    pub fn record<T: Recordable>(&mut self, m: &T) -> anyhow::Result<()> {
        self.write(m)
            .with_context(|| format!("writing {}", self.partial.display()))
    }

    fn write<T: Recordable>(&mut self, m: &T) -> anyhow::Result<()> {
        let channel = match self.channels.get(T::TOPIC) {
            Some(c) => *c,
            None => {
                let schema = format!(
                    "{} ({} bytes, #[repr(C)], little-endian)",
                    T::TYPE,
                    std::mem::size_of::<T>()
                );
                let s = self
                    .writer
                    .add_schema(T::TYPE, "holdfast-repr-c", schema.as_bytes())?;
                let c =
                    self.writer
                        .add_channel(s, T::TOPIC, "holdfast-repr-c", &BTreeMap::new())?;
                self.channels.insert(T::TOPIC, c);
                c
            }
        };
        let seq = self.sequence.entry(T::TOPIC).or_insert(0);
        *seq += 1;
        let h = m.header();
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: *seq,
            log_time: (h.vessel_time_s.max(0.0) * 1e9) as u64,
            publish_time: h.host_time_ns,
        };
        self.writer.write_to_known_channel(&header, bytes_of(m))?;
        Ok(())
    }

    /// Writes everything recorded so far to the file, so that a full disk is found now and
    /// not at the end of a chunk minutes later.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        self.writer
            .flush()
            .with_context(|| format!("writing {}", self.partial.display()))
    }

    /// Completes the file and gives it its final name.
    pub fn finish(mut self) -> anyhow::Result<()> {
        self.writer
            .finish()
            .with_context(|| format!("finishing {}", self.partial.display()))?;
        std::fs::rename(&self.partial, &self.path).with_context(|| {
            format!(
                "renaming {} to {}",
                self.partial.display(),
                self.path.display()
            )
        })?;
        Ok(())
    }

    /// Completes the file (readable, with its index) but keeps the `.partial` name: the run did
    /// not finish. Returns where it is.
    pub fn finish_partial(mut self) -> anyhow::Result<std::path::PathBuf> {
        self.writer
            .finish()
            .with_context(|| format!("finishing {}", self.partial.display()))?;
        Ok(self.partial.clone())
    }
}

/// A recording read back, by topic.
#[derive(Debug, Default)]
pub struct Recording {
    pub states: Vec<VesselState>,
    pub commands: Vec<ThrustCommand>,
    pub feedback: Vec<ThrusterFeedback>,
    pub setpoints: Vec<Setpoint>,
    pub telemetry: Vec<ControllerTelemetry>,
    pub estimates: Vec<StateEstimate>,
    pub environment: Vec<EnvironmentTruth>,
    /// Missing sequence numbers, by topic (message headers' own numbering).
    pub sequence_gaps: BTreeMap<String, u64>,
}

fn push<T: Recordable>(v: &mut Vec<T>, data: &[u8], topic: &str) -> anyhow::Result<()> {
    match from_bytes::<T>(data) {
        Some(m) => {
            v.push(m);
            Ok(())
        }
        None => bail!(
            "{topic}: message of {} bytes, {} expected",
            data.len(),
            std::mem::size_of::<T>()
        ),
    }
}

fn gaps<T: Recordable>(v: &[T]) -> u64 {
    v.windows(2)
        .map(|w| w[1].header().seq.saturating_sub(w[0].header().seq + 1))
        .sum()
}

impl Recording {
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let mut r = Recording::default();
        for m in mcap::MessageStream::new(&bytes)? {
            let m = m.with_context(|| format!("{}: corrupt MCAP", path.display()))?;
            let topic = m.channel.topic.as_str();
            match topic {
                "vessel_state" => push(&mut r.states, &m.data, topic)?,
                "thrust_command" => push(&mut r.commands, &m.data, topic)?,
                "thruster_feedback" => push(&mut r.feedback, &m.data, topic)?,
                "setpoint" => push(&mut r.setpoints, &m.data, topic)?,
                "controller_telemetry" => push(&mut r.telemetry, &m.data, topic)?,
                "state_estimate" => push(&mut r.estimates, &m.data, topic)?,
                "environment_truth" => push(&mut r.environment, &m.data, topic)?,
                other => bail!("{}: unknown topic `{other}`", path.display()),
            }
        }
        r.sequence_gaps
            .insert("vessel_state".into(), gaps(&r.states));
        r.sequence_gaps
            .insert("thrust_command".into(), gaps(&r.commands));
        r.sequence_gaps
            .insert("controller_telemetry".into(), gaps(&r.telemetry));
        r.sequence_gaps
            .insert("thruster_feedback".into(), gaps(&r.feedback));
        if !r.estimates.is_empty() {
            r.sequence_gaps
                .insert("state_estimate".into(), gaps(&r.estimates));
        }
        r.sequence_gaps
            .insert("environment_truth".into(), gaps(&r.environment));
        Ok(r)
    }

    pub fn total_gaps(&self) -> u64 {
        self.sequence_gaps.values().sum()
    }

    /// The newest state at or before vessel time `t` (states are in time order). States and
    /// telemetry come at different rates in a real-time run, so they are joined by time, never
    /// by index.
    pub fn state_at(&self, t: f64) -> Option<&VesselState> {
        let i = self
            .states
            .partition_point(|s| s.header.vessel_time_s <= t + 1e-9);
        i.checked_sub(1).map(|i| &self.states[i])
    }

    /// Each telemetry sample with the state of its vessel time.
    pub fn telemetry_with_states(
        &self,
    ) -> impl Iterator<Item = (&ControllerTelemetry, &VesselState)> {
        self.telemetry
            .iter()
            .filter_map(|t| self.state_at(t.header.vessel_time_s).map(|s| (t, s)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recordable_types_have_no_padding() {
        // Sizes are the sums of their fields: no padding bytes, so recording them is sound.
        assert_eq!(std::mem::size_of::<VesselState>(), 24 + 48 + 48 + 8);
        assert_eq!(std::mem::size_of::<ThrustCommand>(), 24 + 8 + 8 + 2 * 64);
        assert_eq!(std::mem::size_of::<ThrusterFeedback>(), 24 + 8 + 5 * 64);
        assert_eq!(std::mem::size_of::<Setpoint>(), 24 + 24 + 8);
        assert_eq!(std::mem::size_of::<EnvironmentTruth>(), 24 + 7 * 8 + 4 * 48);
        assert_eq!(
            std::mem::size_of::<ControllerTelemetry>(),
            24 + 8 + 5 * 24 + 8 + 3 * 8 + 16 + 8 + 24 + 8 + 8 + 8 + 8 + 64
        );
        assert_eq!(
            std::mem::size_of::<StateEstimate>(),
            24 + 8 + 5 * 24 + 8 + 24 + 8
        );
    }

    #[test]
    fn telemetry_is_joined_with_the_state_of_its_vessel_time() {
        // A real-time run: states at 20 Hz, telemetry at 10 Hz.
        let mut r = Recording::default();
        for k in 0..40 {
            let mut s = VesselState::default();
            s.header.vessel_time_s = k as f64 * 0.05;
            s.eta[0] = k as f64;
            r.states.push(s);
        }
        for k in 0..20 {
            let mut t = ControllerTelemetry::default();
            t.header.vessel_time_s = k as f64 * 0.1;
            r.telemetry.push(t);
        }
        let pairs: Vec<_> = r.telemetry_with_states().collect();
        assert_eq!(pairs.len(), 20);
        for (t, s) in pairs {
            assert_eq!(
                s.header.vessel_time_s, t.header.vessel_time_s,
                "joined by time, not index"
            );
        }
        assert!(r.state_at(-1.0).is_none());
        assert_eq!(r.state_at(0.07).unwrap().eta[0], 1.0);
    }

    #[test]
    fn a_recording_gets_its_final_name_only_when_finished() {
        let dir = std::env::temp_dir().join(format!("hf_partial_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("r.mcap");
        let mut rec = Recorder::create(&path).unwrap();
        rec.record(&VesselState::default()).unwrap();
        assert!(!path.exists() && partial_path(&path).exists());
        let kept = rec.finish_partial().unwrap();
        assert!(!path.exists(), "an unfinished run never has the final name");
        assert_eq!(
            Recording::read(&kept).unwrap().states.len(),
            1,
            "but is readable"
        );
        let mut rec = Recorder::create(&path).unwrap();
        rec.record(&VesselState::default()).unwrap();
        rec.finish().unwrap();
        assert!(path.exists() && !partial_path(&path).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_full_disk_is_an_error_naming_the_file_by_the_next_flush() {
        let dir = std::env::temp_dir().join(format!("hf_full_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("r.mcap");
        // /dev/full answers every write with ENOSPC, like a full disk.
        let _ = std::fs::remove_file(partial_path(&path));
        std::os::unix::fs::symlink("/dev/full", partial_path(&path)).unwrap();
        let e = match Recorder::create(&path) {
            Err(e) => e,
            Ok(mut rec) => rec
                .record(&VesselState::default())
                .and_then(|_| rec.flush())
                .expect_err("the disk is full"),
        };
        let text = format!("{e:#}");
        assert!(
            text.contains("r.mcap.partial") && text.contains("No space left"),
            "{text}"
        );
        assert!(!path.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn round_trip_and_gap_count() {
        let dir = std::env::temp_dir().join(format!("hf_rec_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("r.mcap");
        let mut rec = Recorder::create(&path).unwrap();
        for seq in [1u64, 2, 3, 5, 6] {
            let mut s = VesselState {
                eta: [seq as f64; 6],
                ..Default::default()
            };
            s.header.seq = seq;
            s.header.vessel_time_s = seq as f64 * 0.1;
            rec.record(&s).unwrap();
        }
        rec.finish().unwrap();
        let r = Recording::read(&path).unwrap();
        assert_eq!(r.states.len(), 5);
        assert_eq!(r.states[3].eta[0], 5.0);
        assert_eq!(r.sequence_gaps["vessel_state"], 1);
    }
}
