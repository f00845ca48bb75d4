//! Writing a recording: one MCAP file, zstd-compressed chunks, a JSON-Schema channel per topic,
//! the viewer's derived channels ([`crate::views`]: pose transforms, scene, station-keeping
//! error, alarms), a `holdfast` metadata record and the run's input files as attachments.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::RecordingError;
use crate::json::Recordable;
use crate::reader::Recording;
use crate::views::{SceneGeometry, View, ViewSink, Views};

type Result<T> = std::result::Result<T, RecordingError>;

/// 2026-01-01T00:00:00Z: log time zero of a recording in vessel time (a campaign runs faster
/// than real time, so wall time means nothing there; a fixed origin keeps its bytes the same
/// from run to run).
pub const VESSEL_TIME_ORIGIN_UNIX_NS: u64 = 1_767_225_600_000_000_000;

/// What a message's MCAP log time is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeBase {
    /// The wall clock when it was recorded: live sets (the vessel time is in the message).
    Wall,
    /// [`VESSEL_TIME_ORIGIN_UNIX_NS`] + the message's vessel time: campaigns.
    Vessel,
}

/// What a recording says about itself: the `holdfast` metadata record, and files attached
/// whole (scenario, parameters, vessel, environment) so the run can be repeated from it alone.
#[derive(Debug, Clone)]
pub struct RecordingMeta {
    pub time_base: TimeBase,
    pub entries: BTreeMap<String, String>,
    /// Files attached whole, read when the recording is created.
    pub files: Vec<PathBuf>,
    /// Texts attached under a name (e.g. the parameters in force, as a parameter file).
    pub texts: Vec<(String, String)>,
    /// The vessel the scene draws (none: no scene channels).
    pub scene: Option<SceneGeometry>,
}

impl RecordingMeta {
    pub fn new(time_base: TimeBase) -> Self {
        let mut entries = BTreeMap::new();
        entries.insert("holdfast_version".into(), env!("CARGO_PKG_VERSION").into());
        entries.insert(
            "log_time".into(),
            match time_base {
                TimeBase::Wall => "wall clock (UTC) when recorded".into(),
                TimeBase::Vessel => {
                    "vessel time after 2026-01-01T00:00:00Z (a campaign runs faster than real time)"
                        .into()
                }
            },
        );
        Self {
            time_base,
            entries,
            files: Vec::new(),
            texts: Vec::new(),
            scene: None,
        }
    }

    /// Adds `key = value` to the metadata record.
    pub fn with(mut self, key: &str, value: impl Into<String>) -> Self {
        self.entries.insert(key.into(), value.into());
        self
    }

    /// Names `file` under `key` and attaches it.
    pub fn with_file(mut self, key: &str, file: &Path) -> Self {
        self.entries.insert(key.into(), file.display().to_string());
        if !self.files.iter().any(|a| a == file) {
            self.files.push(file.to_path_buf());
        }
        self
    }

    /// Draws `vessel` in the scene.
    pub fn with_scene(mut self, vessel: &shared_types::config::VesselConfig) -> Self {
        self.scene = Some(SceneGeometry::of(vessel));
        self
    }

    /// Attaches `text` as a file called `name`.
    pub fn with_text(mut self, name: &str, text: impl Into<String>) -> Self {
        self.texts.push((name.into(), text.into()));
        self
    }
}

/// The metadata of a live set's recording: its name, and its set file and every file it names,
/// attached; its vessel in the scene. Log time is the wall clock.
pub fn set_meta(
    set: &shared_types::config::ProcessSetConfig,
    set_file: &Path,
) -> std::result::Result<RecordingMeta, shared_types::config::ConfigError> {
    let vessel = shared_types::config::VesselConfig::load(&set.vessel)?;
    let mut meta = RecordingMeta::new(TimeBase::Wall)
        .with("set", set.name.clone())
        .with_file("set_file", set_file)
        .with_file("vessel", &set.vessel)
        .with_scene(&vessel);
    // How the set's controller runs, so that a replay builds the same one.
    if let Some(c) = set
        .processes
        .iter()
        .find(|p| p.program == shared_types::config::Program::Controller)
    {
        meta = meta
            .with("controller_step_s", c.controller_step_s().to_string())
            .with(
                "controller_hold_on_start",
                (!c.args.iter().any(|a| a == "--standby")).to_string(),
            );
    }
    for (key, file) in [
        ("parameter_file", &set.controller_params),
        ("plant_config", &set.plant_config),
        ("environment", &set.environment),
        ("gateway_config", &set.gateway_config),
    ] {
        if let Some(f) = file {
            meta = meta.with_file(key, f);
        }
    }
    Ok(meta)
}

/// Where a recording lives while it is being written.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes a recording under `<name>.partial` and gives it its final name only when it is
/// complete ([`Recorder::finish`]), so an interrupted run never leaves a partial file under the
/// name of a complete one.
pub struct Recorder {
    out: Channels,
    time_base: TimeBase,
    views: Views,
    path: PathBuf,
    partial: PathBuf,
    /// Reused text buffer: one message's JSON.
    text: String,
    /// A copy of everything recorded, as [`Recording::read`] would give it back (for a caller
    /// that uses the run's data at once: a campaign's report).
    kept: Option<Box<Recording>>,
}

/// The file's writer and its channels, opened at their first message.
struct Channels {
    writer: mcap::Writer<BufWriter<std::fs::File>>,
    ids: BTreeMap<&'static str, u16>,
    sequence: BTreeMap<&'static str, u32>,
    messages: u64,
}

impl Channels {
    fn channel(
        &mut self,
        topic: &'static str,
        schema: impl FnOnce() -> (String, &'static str, Vec<u8>),
        message_encoding: &str,
    ) -> mcap::McapResult<u16> {
        if let Some(c) = self.ids.get(topic) {
            return Ok(*c);
        }
        let (name, encoding, data) = schema();
        let s = self.writer.add_schema(&name, encoding, &data)?;
        let c = self
            .writer
            .add_channel(s, topic, message_encoding, &BTreeMap::new())?;
        self.ids.insert(topic, c);
        Ok(c)
    }

    fn put(
        &mut self,
        channel: u16,
        topic: &'static str,
        log_time: u64,
        data: &[u8],
    ) -> mcap::McapResult<()> {
        let seq = self.sequence.entry(topic).or_insert(0);
        *seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: *seq,
            log_time,
            publish_time: log_time,
        };
        self.writer.write_to_known_channel(&header, data)?;
        self.messages += 1;
        Ok(())
    }
}

impl ViewSink for Channels {
    type Error = mcap::McapError;
    fn view(&mut self, view: View, log_time_ns: u64, data: &[u8]) -> mcap::McapResult<()> {
        let c = self.channel(
            view.topic(),
            || {
                let s = view.schema();
                let encoding = if s.encoding == "protobuf" {
                    "protobuf"
                } else {
                    "jsonschema"
                };
                (s.name, encoding, s.data.into_owned())
            },
            view.message_encoding(),
        )?;
        self.put(c, view.topic(), log_time_ns, data)
    }
}

impl Recorder {
    pub fn create(path: &Path, meta: &RecordingMeta) -> Result<Self> {
        let partial = partial_path(path);
        let mut r = Self::open(path, &partial, meta)?;
        r.write_meta(meta)?;
        Ok(r)
    }

    /// [`Self::create`], keeping a copy of everything recorded in memory: [`Self::finish_kept`]
    /// gives it back as the file would read back, without reading or decoding the file.
    pub fn create_kept(path: &Path, meta: &RecordingMeta) -> Result<Self> {
        let partial = partial_path(path);
        let mut r = Self::open(path, &partial, meta)?;
        let attachments = r.write_meta(meta)?;
        r.kept = Some(Box::new(Recording {
            metadata: meta.entries.clone(),
            attachments,
            ..Default::default()
        }));
        Ok(r)
    }

    fn open(path: &Path, partial: &Path, meta: &RecordingMeta) -> Result<Self> {
        let file = std::fs::File::create(partial)
            .map_err(|e| RecordingError::io("creating", partial, e))?;
        // zstd level 1: full-precision numbers barely compress better at higher levels (level
        // 19 saves ~12 % at 40× the cost). One thread: the same bytes on every machine.
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .profile("holdfast");
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|e| RecordingError::mcap("writing", partial, e))?;
        Ok(Self {
            out: Channels {
                writer,
                ids: BTreeMap::new(),
                sequence: BTreeMap::new(),
                messages: 0,
            },
            time_base: meta.time_base,
            views: Views::new(meta.scene.clone()),
            path: path.to_path_buf(),
            partial: partial.to_path_buf(),
            text: String::with_capacity(4096),
            kept: None,
        })
    }

    /// Writes the metadata record and the attachments; returns the attachments (name, bytes).
    fn write_meta(&mut self, meta: &RecordingMeta) -> Result<Vec<(String, Vec<u8>)>> {
        self.out
            .writer
            .write_metadata(&mcap::records::Metadata {
                name: "holdfast".into(),
                metadata: meta.entries.clone(),
            })
            .map_err(|e| RecordingError::mcap("writing", &self.partial, e))?;
        let at = match self.time_base {
            TimeBase::Wall => shared_types::time::unix_time_ns(),
            TimeBase::Vessel => VESSEL_TIME_ORIGIN_UNIX_NS,
        };
        let mut attached = Vec::new();
        for file in &meta.files {
            let data = std::fs::read(file).map_err(|e| RecordingError::io("attaching", file, e))?;
            attached.push((file.display().to_string(), data));
        }
        for (name, text) in &meta.texts {
            attached.push((name.clone(), text.as_bytes().to_vec()));
        }
        for (name, data) in &attached {
            self.attach(at, name, data.clone())?;
        }
        Ok(attached)
    }

    fn attach(&mut self, at: u64, name: &str, data: Vec<u8>) -> Result<()> {
        let media_type = if name.ends_with(".toml") {
            "application/toml"
        } else {
            "text/plain"
        };
        self.out
            .writer
            .attach(&mcap::Attachment {
                log_time: at,
                create_time: at,
                name: name.into(),
                media_type: media_type.into(),
                data: data.into(),
            })
            .map_err(|e| RecordingError::mcap("writing", &self.partial, e))
    }

    /// Records `m` (its header must already carry sequence and times).
    #[inline]
    pub fn record<T: Recordable>(&mut self, m: &T) -> Result<()> {
        self.write(m)
            .map_err(|e| RecordingError::mcap("writing", &self.partial, e))
    }

    fn log_time(&self, vessel_time_s: f64) -> u64 {
        match self.time_base {
            TimeBase::Wall => shared_types::time::unix_time_ns(),
            TimeBase::Vessel => {
                VESSEL_TIME_ORIGIN_UNIX_NS + (vessel_time_s.max(0.0) * 1e9).round() as u64
            }
        }
    }

    fn write<T: Recordable>(&mut self, m: &T) -> mcap::McapResult<()> {
        let channel = self.out.channel(
            T::TOPIC,
            || {
                (
                    T::SCHEMA.to_string(),
                    "jsonschema",
                    T::json_schema().to_string().into_bytes(),
                )
            },
            "json",
        )?;
        let log_time = self.log_time(m.header().vessel_time_s);
        self.text.clear();
        m.to_json(&mut self.text);
        self.out
            .put(channel, T::TOPIC, log_time, self.text.as_bytes())?;
        if let Some(kept) = &mut self.kept {
            kept.keep(m);
        }
        self.views.observe(m, log_time, &mut self.out)
    }

    /// The file's final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages written so far (the derived views included).
    pub fn messages(&self) -> u64 {
        self.out.messages
    }

    /// Bytes of the file on disk so far (compressed chunks; the open chunk is not counted).
    pub fn bytes_on_disk(&self) -> u64 {
        std::fs::metadata(&self.partial)
            .map(|m| m.len())
            .unwrap_or(0)
    }

    /// Writes everything recorded so far to the file, so that a full disk is found now and
    /// not at the end of a chunk minutes later.
    pub fn flush(&mut self) -> Result<()> {
        self.out
            .writer
            .flush()
            .map_err(|e| RecordingError::mcap("writing", &self.partial, e))
    }

    /// Completes the file and gives it its final name.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.out
            .writer
            .finish()
            .map_err(|e| RecordingError::mcap("finishing", &self.partial, e))?;
        std::fs::rename(&self.partial, &self.path)
            .map_err(|e| RecordingError::io("renaming to its final name", &self.partial, e))?;
        Ok(self.path.clone())
    }

    /// [`Self::finish`] of a recorder made by [`Self::create_kept`]: also gives back what was
    /// recorded (an empty recording for one that kept nothing).
    pub fn finish_kept(mut self) -> Result<(PathBuf, Recording)> {
        let mut kept = *self.kept.take().unwrap_or_default();
        kept.count_gaps();
        Ok((self.finish()?, kept))
    }

    /// Completes the file (readable, with its index) but keeps the `.partial` name: the run did
    /// not finish. Where completing fails too (a full disk), what was written up to the last
    /// complete chunk is kept, readable ([`crate::salvage`]). Returns where it is.
    pub fn finish_partial(mut self) -> Result<PathBuf> {
        let finished = self.out.writer.finish();
        let Recorder { out, partial, .. } = self;
        if finished.is_ok() {
            return Ok(partial);
        }
        // Let go of the file without another write: no summary, and not the buffered bytes.
        let (file, _unwritten) = out.writer.into_inner().into_parts();
        drop(file);
        crate::salvage::salvage(&partial)?;
        Ok(partial)
    }
}

impl crate::live::MessageSink for Recorder {
    type Error = RecordingError;
    fn message<T: Recordable>(&mut self, m: &T) -> Result<()> {
        self.record(m)
    }
}
