//! The recorder process of a set: every topic, from shared memory to MCAP files in `--record`.
//!
//! Subscribes: every topic. Publishes: `LOOP_HEALTH`. Not a real-time loop: it runs unpinned
//! under SCHED_OTHER (the launcher refuses FIFO or a core for it), drains its subscribers each
//! cycle — their buffers hold several cycles of every topic — and may block on the disk without
//! delaying any real-time loop, which never waits for it. Files rotate by size or time; each is
//! written as `<name>.partial` and renamed when complete. A write error (a full disk) ends the
//! process at once, naming the file; the launcher then stops the set.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use fixed_rate::{Flow, LoopArgs, Task, Tick};
use shared_types::config::ProcessSetConfig;
use shared_types::ipc::{self, LOOP_HEALTH};

use crate::live::LiveTopics;
use crate::writer::Recorder;

/// Default cycle rate (Hz): every subscriber is drained 10 times a second.
pub const DEFAULT_RATE_HZ: f64 = 10.0;

#[derive(Debug, Clone, Args)]
pub struct RecorderArgs {
    #[command(flatten)]
    pub loop_args: LoopArgs,
    /// Folder for the recordings (created if missing).
    #[arg(long)]
    pub record: PathBuf,
    /// The set file: its name and files go into each recording's metadata and attachments.
    #[arg(long)]
    pub set_file: PathBuf,
    /// Start a new file when this one reaches this many MB on disk.
    #[arg(long, default_value_t = 512.0)]
    pub rotate_mb: f64,
    /// Start a new file after this many minutes.
    #[arg(long, default_value_t = 60.0)]
    pub rotate_minutes: f64,
}

/// `YYYYmmddTHHMMSSZ` of a Unix time (UTC; days to civil date after H. Hinnant).
pub fn utc_stamp(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

/// The recorder's subscribers and open file; the runtime calls one cycle per period.
struct RecorderModule {
    subs: LiveTopics,
    rec: Recorder,
    path: PathBuf,
    /// File name stem (set name and start time); files are `<stem>_<index>.mcap`.
    stem: String,
    folder: PathBuf,
    meta: crate::writer::RecordingMeta,
    index: u32,
    file_started: Instant,
    last_flush: Instant,
    max_bytes: u64,
    max_age: Duration,
    /// Files completed by rotation.
    files: Vec<PathBuf>,
}

impl RecorderModule {
    fn open(
        folder: &Path,
        stem: &str,
        index: u32,
        meta: &crate::writer::RecordingMeta,
    ) -> anyhow::Result<(Recorder, PathBuf)> {
        let path = folder.join(format!("{stem}_{index:03}.mcap"));
        Ok((Recorder::create(&path, meta)?, path))
    }
}

impl Task for RecorderModule {
    type Error = anyhow::Error;

    fn run_cycle(&mut self, _tick: &Tick) -> anyhow::Result<Flow> {
        self.subs.drain_into(&mut self.rec)?;
        if self.last_flush.elapsed() >= Duration::from_secs(1) {
            self.last_flush = Instant::now();
            self.rec.flush()?;
        }
        if self.rec.bytes_on_disk() >= self.max_bytes || self.file_started.elapsed() >= self.max_age
        {
            self.index += 1;
            let (next, next_path) = Self::open(&self.folder, &self.stem, self.index, &self.meta)?;
            let done = std::mem::replace(&mut self.rec, next);
            self.files.push(done.finish()?);
            self.path = next_path;
            self.file_started = Instant::now();
        }
        Ok(Flow::Continue)
    }

    /// What arrived since the last cycle is kept too.
    fn teardown(&mut self) -> anyhow::Result<()> {
        Ok(self.subs.drain_into(&mut self.rec)?)
    }
}

pub fn run(args: &RecorderArgs) -> anyhow::Result<()> {
    let options = args.loop_args.options("recorder", DEFAULT_RATE_HZ)?;
    if options.priority.is_some() || options.core.is_some() {
        anyhow::bail!(
            "the recorder is not a real-time loop: give it no priority and no core (it would take them from the controller)"
        );
    }
    if !(args.rotate_mb > 0.0 && args.rotate_minutes > 0.0) {
        anyhow::bail!("--rotate-mb and --rotate-minutes must be > 0");
    }
    let set = ProcessSetConfig::load(&args.set_file)?;
    let meta = crate::writer::set_meta(&set, &args.set_file)?;
    std::fs::create_dir_all(&args.record)
        .with_context(|| format!("creating {}", args.record.display()))?;
    let ipc_config = ipc::config_for_prefix(&ipc::prefix_from_env())?;
    let node = ipc::create_node(&options.name, &ipc_config)?;
    let subs = LiveTopics::open(&node)?;
    let health = LOOP_HEALTH.publisher(&node)?;
    let started_s = shared_types::time::unix_time_ns() / 1_000_000_000;
    let stem = format!("{}_{}", set.name, utc_stamp(started_s));
    let (rec, path) = RecorderModule::open(&args.record, &stem, 0, &meta)?;
    let mut module = RecorderModule {
        subs,
        rec,
        path,
        stem,
        folder: args.record.clone(),
        meta,
        index: 0,
        file_started: Instant::now(),
        last_flush: Instant::now(),
        max_bytes: (args.rotate_mb * 1e6) as u64,
        max_age: Duration::from_secs_f64(args.rotate_minutes * 60.0),
        files: Vec::new(),
    };
    println!(
        "[{}] recording every topic to {} (new file every {} MB or {} min)",
        options.name,
        args.record.display(),
        args.rotate_mb,
        args.rotate_minutes
    );
    let finished = fixed_rate::run(&options, &mut module, health)?;
    let messages = module.rec.messages();
    let RecorderModule {
        rec,
        path,
        mut files,
        ..
    } = module;
    let result = finished.outcome.context("recorder cycle");
    if result.is_ok() {
        files.push(rec.finish()?);
    } else {
        let kept = rec.finish_partial();
        eprintln!(
            "[{}] the recording stopped early; what was written is kept as {}",
            options.name,
            kept.as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|e| format!("(not even that: {e:#})"))
        );
    }
    println!("{}", finished.summary);
    println!(
        "[{}] {} file(s), last {}; {messages} messages in the last",
        options.name,
        files.len(),
        path.display()
    );
    for f in &files {
        println!("[{}] recorded {}", options.name, f.display());
    }
    result
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_stamps_match_known_dates() {
        assert_eq!(super::utc_stamp(0), "19700101T000000Z");
        assert_eq!(super::utc_stamp(1_767_225_600), "20260101T000000Z");
        // 2024-02-29T12:34:56Z, a leap day.
        assert_eq!(super::utc_stamp(1_709_210_096), "20240229T123456Z");
    }
}
