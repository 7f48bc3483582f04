//! Output paths checked before any work starts: an output never destroys an input of the run,
//! a folder or a device, and a folder that cannot be written is said before a sweep is
//! solved, not after.

use std::path::{Path, PathBuf};

use anyhow::anyhow;

use crate::exit::CliError;

/// The file to write for the output `out` (given as `flag`), checked against the run's
/// `inputs`. A symlink is followed: the file it points to is replaced, the link stays.
///
/// Refused (exit 2): an output that is an input of the run, a folder, or not a regular file (a
/// device, a pipe). Refused (exit 1): a folder that does not exist or cannot be written in.
pub fn check_output(out: &Path, flag: &str, inputs: &[&Path]) -> Result<PathBuf, CliError> {
    let shown = out.display();
    let target = match std::fs::symlink_metadata(out) {
        Ok(m) if m.file_type().is_symlink() => match std::fs::canonicalize(out) {
            Ok(t) => t,
            // A dangling link: the file it names is created.
            Err(_) => {
                let link = std::fs::read_link(out).map_err(|e| {
                    CliError::error(anyhow!("{flag} {shown}: cannot read the symlink: {e}"))
                })?;
                out.parent().unwrap_or(Path::new(".")).join(link)
            }
        },
        _ => out.to_path_buf(),
    };
    if let Ok(m) = std::fs::metadata(&target) {
        if m.is_dir() {
            return Err(CliError::usage(anyhow!(
                "{flag} {shown}: is a folder; expected a file name"
            )));
        }
        if !m.is_file() {
            return Err(CliError::usage(anyhow!(
                "{flag} {shown}: is not a regular file (a device or a pipe); refusing to replace it"
            )));
        }
        let canon = std::fs::canonicalize(&target).unwrap_or_else(|_| target.clone());
        for input in inputs {
            if std::fs::canonicalize(input).is_ok_and(|i| i == canon) {
                return Err(CliError::usage(anyhow!(
                    "{flag} {shown}: is {}, an input of this run; choose another output",
                    input.display()
                )));
            }
        }
    }
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(CliError::error(anyhow!(
            "{flag} {shown}: the folder {} does not exist",
            dir.display()
        )));
    }
    // A probe file, so that a read-only folder is found before the work, not after.
    let probe = dir.join(format!(".trim-mcap-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
        }
        Err(e) => {
            return Err(CliError::error(anyhow!(
                "{flag} {shown}: cannot write in the folder {}: {e}",
                dir.display()
            )))
        }
    }
    Ok(target)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_folders_and_devices_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("sweep.toml");
        std::fs::write(&input, "x").unwrap();
        let code = |out: &Path| check_output(out, "-o", &[&input]).err().map(|e| e.code);
        assert_eq!(code(&input), Some(2));
        assert_eq!(code(dir.path()), Some(2));
        assert_eq!(code(Path::new("/dev/null")), Some(2));
        assert_eq!(code(&dir.path().join("missing/a.mcap")), Some(1));
        // Through a symlink: the input is still recognised; a link to a new name is followed.
        let link = dir.path().join("link.mcap");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        assert_eq!(code(&link), Some(2));
        let other = dir.path().join("other.mcap");
        std::fs::write(&other, "old").unwrap();
        let link2 = dir.path().join("link2.mcap");
        std::os::unix::fs::symlink(&other, &link2).unwrap();
        assert_eq!(
            check_output(&link2, "-o", &[&input]).unwrap(),
            std::fs::canonicalize(&other).unwrap()
        );
        assert_eq!(
            check_output(&dir.path().join("new.mcap"), "-o", &[&input]).unwrap(),
            dir.path().join("new.mcap")
        );
        // Nothing left behind by the probe.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(
            names.iter().all(|n| !n.to_string_lossy().contains("probe")),
            "{names:?}"
        );
    }
}
