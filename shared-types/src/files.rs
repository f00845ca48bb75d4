//! Files written whole or not at all: under a temporary name in the same folder, flushed to
//! disk, then renamed to their name. A reader never sees half a file, and a write that fails
//! (a full disk: its error says "No space left on device") leaves the earlier file, or none —
//! never a truncated file under the final name.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file being written; [`AtomicFile::commit`] gives it its name, dropping it uncommitted
/// removes what was written.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut name = path.file_name().unwrap_or_default().to_os_string();
        name.push(format!(".{}.tmp", std::process::id()));
        let tmp = path.with_file_name(name);
        let file = std::fs::File::create(&tmp)?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            out: Some(std::io::BufWriter::new(file)),
        })
    }

    /// Flushes, syncs and renames the file to its name.
    pub fn commit(mut self) -> std::io::Result<()> {
        let out = self.out.take().expect("committed once");
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&self.tmp, &self.path)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.as_mut().expect("not committed").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.out.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// [`std::fs::write`], whole or not at all.
pub fn write_atomically(path: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path.as_ref())?;
    f.write_all(contents.as_ref())?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_appears_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("hf_atomic_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.txt");
        write_atomically(&path, "first").unwrap();
        // An uncommitted write leaves the earlier file and no temporary behind.
        {
            let mut f = AtomicFile::create(&path).unwrap();
            f.write_all(b"half of the sec").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "first");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        write_atomically(&path, "second").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        // A full disk: the error names the cause, the earlier file stays.
        if Path::new("/dev/full").exists() {
            let full = dir.join("full.txt");
            write_atomically(&full, "kept").unwrap();
            let tmp = dir.join(format!("full.txt.{}.tmp", std::process::id()));
            std::os::unix::fs::symlink("/dev/full", &tmp).unwrap();
            let e = write_atomically(&full, vec![b'x'; 1 << 16]).unwrap_err();
            assert!(e.to_string().contains("No space left on device"), "{e}");
            assert_eq!(std::fs::read_to_string(&full).unwrap(), "kept");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
