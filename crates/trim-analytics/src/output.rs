//! Outputs written under a temporary name in their own folder and renamed over the final name
//! only once complete: a crash, a full disk or a bad input never leaves a half-written file
//! under the name a user asked for.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary name of an output: hidden, in the same folder (so the rename is atomic),
/// marked with the process id.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// An output in the making: its temporary file is removed on drop unless [`commit`] renamed it.
///
/// [`commit`]: TempOutput::commit
#[derive(Debug)]
pub struct TempOutput {
    tmp: PathBuf,
    path: PathBuf,
    committed: bool,
}

impl TempOutput {
    /// An output that will be `path`. A symlink is followed: the file it points to is
    /// replaced and the link stays (renaming over the link would turn it into a file).
    pub fn new(path: &Path) -> Self {
        let target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => {
                std::fs::canonicalize(path).unwrap_or_else(|_| {
                    let link = std::fs::read_link(path).unwrap_or_default();
                    path.parent().unwrap_or(Path::new(".")).join(link)
                })
            }
            _ => path.to_path_buf(),
        };
        Self {
            tmp: temp_path(&target),
            path: target,
            committed: false,
        }
    }

    /// Creates (or truncates) the temporary file.
    pub fn create(&self) -> std::io::Result<File> {
        File::create(&self.tmp)
    }

    /// The temporary file's path.
    pub fn temp(&self) -> &Path {
        &self.tmp
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the temporary file to the final name.
    pub fn commit(mut self) -> std::io::Result<()> {
        std::fs::rename(&self.tmp, &self.path)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for TempOutput {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `path` through a temporary file, synced before the rename.
pub fn write_file(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let out = TempOutput::new(path);
    let mut f = out.create()?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_appears_only_when_committed() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.json");
        std::fs::write(&p, b"old").unwrap();
        {
            let out = TempOutput::new(&p);
            std::fs::write(out.temp(), b"half").unwrap();
            // Dropped without commit: the old file stays, the temporary goes.
        }
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        write_file(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // Through a symlink: the target is replaced, the link stays a link.
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&p, &link).unwrap();
        write_file(&link, b"newer").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&p).unwrap(), b"newer");
    }
}
