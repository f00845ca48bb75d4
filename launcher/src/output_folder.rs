//! The output folder of a campaign or a run: one run's recordings, never mixed with another's.

use std::path::Path;

use anyhow::{bail, Context};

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
