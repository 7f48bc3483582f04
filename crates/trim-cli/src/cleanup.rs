//! Temporary files of interrupted runs. Every output is written to a hidden temporary name in
//! its own folder (`.NAME.tmp-PID`, spill files `.NAME.spill-PID-K`) and renamed once
//! complete. On SIGINT, SIGTERM or SIGHUP the run removes its own temporaries and exits with
//! 128 + the signal number; a run killed outright (SIGKILL) cannot, so the next run that writes
//! into the same folder removes temporaries whose process is gone, and says so.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The outputs of this run (final names); their temporaries are what a signal removes.
static OUTPUTS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Starts the thread that removes this run's temporaries on SIGINT, SIGTERM or SIGHUP, and
/// the SIGBUS handler.
pub fn install() {
    on_sigbus();
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        // Without the handler a signal kills the run as before; the next run cleans up.
        return;
    };
    let _ = std::thread::Builder::new()
        .name("trim-mcap-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let outputs = OUTPUTS.lock().map(|o| o.clone()).unwrap_or_default();
                for out in outputs {
                    for t in temporaries(&out, |pid| pid == std::process::id()) {
                        let _ = std::fs::remove_file(t);
                    }
                }
                eprintln!("interrupted: temporary files removed, no output written");
                std::process::exit(128 + sig);
            }
        });
}

/// A memory-mapped input (files over 2 GiB are mapped) truncated by another process while it
/// is read raises SIGBUS. Returning from the handler would fault again, so it says what
/// happened and exits with 1; the temporaries it leaves are removed by the next run.
fn on_sigbus() {
    const MSG: &[u8] = b"error: an input file was truncated or became unreadable while it was \
read (SIGBUS); no output was written; the next run removes the temporary files left\n";
    #[allow(
        unsafe_code,
        reason = "a SIGBUS action must be async-signal-safe: it only calls write(2) and _exit(2)"
    )]
    // SAFETY: the action calls only async-signal-safe functions (write, _exit) and touches no
    // memory but a static message.
    let _ = unsafe {
        signal_hook::low_level::register(signal_hook::consts::SIGBUS, || {
            libc::write(2, MSG.as_ptr().cast(), MSG.len());
            signal_hook::low_level::exit(1);
        })
    };
}

/// Registers an output of this run, and removes the temporaries that runs which are no longer
/// alive left beside it (returned, so that the caller can say so).
pub fn watch(out: &Path) -> Vec<PathBuf> {
    if let Ok(mut o) = OUTPUTS.lock() {
        o.push(out.to_path_buf());
    }
    let stale = temporaries(out, |pid| {
        pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists()
    });
    stale
        .into_iter()
        .filter(|t| std::fs::remove_file(t).is_ok())
        .collect()
}

/// The temporaries of `out` in its folder whose process id satisfies `whose`.
fn temporaries(out: &Path, whose: impl Fn(u32) -> bool) -> Vec<PathBuf> {
    let Some(name) = out.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Vec::new();
    };
    let dir = out
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let tmp = format!(".{name}.tmp-");
    let spill = format!(".{name}.spill-");
    entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            let pid = if let Some(rest) = n.strip_prefix(&tmp) {
                rest.parse::<u32>().ok()
            } else if let Some(rest) = n.strip_prefix(&spill) {
                rest.split_once('-')
                    .filter(|(_, k)| k.bytes().all(|b| b.is_ascii_digit()))
                    .and_then(|(pid, _)| pid.parse::<u32>().ok())
            } else {
                None
            };
            pid.is_some_and(&whose)
        })
        .map(|e| e.path())
        .collect()
}

/// Registers each output and reports on stderr the stale temporaries removed beside it.
pub fn watch_all(outputs: &[PathBuf]) {
    for out in outputs {
        for t in watch(out) {
            eprintln!(
                "note: removed {}, a temporary file left by an interrupted earlier run",
                t.display()
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stale_temporaries_are_found_by_name_and_process() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.mcap");
        // A process id that no live process has (above the kernel's default maximum).
        let dead = 4_194_304 + 7;
        let me = std::process::id();
        for n in [
            format!(".a.mcap.tmp-{dead}"),
            format!(".a.mcap.spill-{dead}-0"),
            format!(".a.mcap.tmp-{me}"),
            ".a.mcap.tmp-notapid".to_string(),
            format!(".b.mcap.tmp-{dead}"),
            "a.mcap".to_string(),
        ] {
            std::fs::write(dir.path().join(n), b"x").unwrap();
        }
        let mut removed: Vec<String> = watch(&out)
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        removed.sort();
        assert_eq!(
            removed,
            [
                format!(".a.mcap.spill-{dead}-0"),
                format!(".a.mcap.tmp-{dead}")
            ]
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
        assert_eq!(temporaries(&out, |p| p == me).len(), 1);
    }

    /// The temporary names the libraries write are the ones a signal or the next run
    /// removes (the naming is a convention between three crates; this ties them).
    #[test]
    fn the_libraries_temporaries_are_recognised() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o.mcap");
        for t in [
            trim_sweep::temp_path(&out),
            trim_analytics::output::temp_path(&out),
        ] {
            std::fs::write(&t, b"x").unwrap();
            assert_eq!(
                temporaries(&out, |p| p == std::process::id()),
                vec![t.clone()]
            );
            std::fs::remove_file(&t).unwrap();
        }
    }
}
