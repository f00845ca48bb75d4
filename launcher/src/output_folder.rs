//! The output folder of a campaign or a run: one run's recordings, never mixed with another's,
//! and never written by two processes at once.

use std::io::Write;
use std::os::fd::AsRawFd;
use std::path::Path;

use anyhow::{bail, Context};
use campaign::shard::Shard;

/// Held while a process writes into an output folder; released when dropped (or when the
/// process dies, however it dies: the kernel releases the locks of its files).
#[derive(Debug)]
pub struct FolderLock {
    _files: Vec<std::fs::File>,
}

/// Takes `out` for `shard` of a campaign (or for a whole run, [`Shard::ALL`]): the folder
/// shared with the other shards of a sharded campaign, or alone for a whole one; and the
/// shard's own runs alone. A second process that would write the same runs (the same job
/// started twice, a requeued task) is refused, naming the one that holds them.
pub fn lock(out: &Path, shard: Shard) -> anyhow::Result<FolderLock> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut files = vec![take(
        out,
        ".holdfast-folder.lock",
        !shard.is_all(),
        &format!("{}", out.display()),
    )?];
    if !shard.is_all() {
        files.push(take(
            out,
            &format!(".holdfast-shard-{}-of-{}.lock", shard.index, shard.count),
            false,
            &format!("shard {shard} of {}", out.display()),
        )?);
    }
    Ok(FolderLock { _files: files })
}

fn take(out: &Path, name: &str, shared: bool, what: &str) -> anyhow::Result<std::fs::File> {
    let path = out.join(name);
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    let mode = if shared { libc::LOCK_SH } else { libc::LOCK_EX };
    // SAFETY: flock on a descriptor this function owns.
    if unsafe { libc::flock(file.as_raw_fd(), mode | libc::LOCK_NB) } != 0 {
        let holder = std::fs::read_to_string(&path).unwrap_or_default();
        bail!(
            "another holdfast ({}) is writing {what}: wait for it to finish, or use another --out",
            match holder.trim() {
                "" => "a process".to_string(),
                pid => format!("pid {pid}"),
            }
        );
    }
    if !shared {
        // Who holds it, for the message above.
        file.set_len(0)?;
        write!(file, "{}", std::process::id())?;
    }
    Ok(file)
}

/// What to do with an earlier run's recordings in the output folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Earlier {
    /// They are an error: the report would mix both runs.
    Refuse,
    /// Remove them first.
    Replace,
    /// Keep them: the same campaign continues (resumed, or another shard of it), and its
    /// complete recordings are not run again.
    Resume,
}

/// Makes `out/recordings` ready for a run.
pub fn prepare(out: &Path, earlier: Earlier) -> anyhow::Result<()> {
    let recordings = out.join("recordings");
    let used = std::fs::read_dir(&recordings)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false);
    if used && earlier != Earlier::Resume {
        if earlier == Earlier::Refuse {
            bail!(
                "{} already holds recordings of an earlier run: choose another --out, add --replace to remove them, or --resume to continue that run",
                recordings.display()
            );
        }
        std::fs::remove_dir_all(&recordings)
            .with_context(|| format!("removing {}", recordings.display()))?;
    }
    std::fs::create_dir_all(&recordings)
        .with_context(|| format!("creating {}", recordings.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_earlier_run_is_kept_unless_replaced() {
        let out = std::env::temp_dir().join(format!("hf_out_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        prepare(&out, Earlier::Refuse).unwrap();
        std::fs::write(out.join("recordings/towards_000.0.mcap"), b"x").unwrap();
        let e = prepare(&out, Earlier::Refuse).unwrap_err().to_string();
        assert!(
            e.contains("already holds recordings") && e.contains("--replace"),
            "{e}"
        );
        assert!(out.join("recordings/towards_000.0.mcap").exists());
        prepare(&out, Earlier::Resume).unwrap();
        assert!(out.join("recordings/towards_000.0.mcap").exists());
        prepare(&out, Earlier::Replace).unwrap();
        assert!(!out.join("recordings/towards_000.0.mcap").exists());
        let _ = std::fs::remove_dir_all(&out);
    }
}
