//! The output folder of a campaign or a run: one run's recordings, never mixed with another's.

use std::path::Path;

use anyhow::{bail, Context};

/// Makes `out/recordings` ready for a new run. An earlier run's recordings there are an error
/// (the report would mix both) unless `replace`, which removes them first.
pub fn prepare(out: &Path, replace: bool) -> anyhow::Result<()> {
    let recordings = out.join("recordings");
    let used = std::fs::read_dir(&recordings)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false);
    if used {
        if !replace {
            bail!(
                "{} already holds recordings of an earlier run: choose another --out, or add --replace to remove them",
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
        prepare(&out, false).unwrap();
        std::fs::write(out.join("recordings/towards_000.0.mcap"), b"x").unwrap();
        let e = prepare(&out, false).unwrap_err().to_string();
        assert!(
            e.contains("already holds recordings") && e.contains("--replace"),
            "{e}"
        );
        assert!(out.join("recordings/towards_000.0.mcap").exists());
        prepare(&out, true).unwrap();
        assert!(!out.join("recordings/towards_000.0.mcap").exists());
        let _ = std::fs::remove_dir_all(&out);
    }
}
