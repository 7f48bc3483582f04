//! An input file's bytes. Files up to [`MAX_READ_BYTES`] are read into memory: a file that
//! another process truncates while it is read then gives a shorter, consistent copy (reported
//! as cut short), where a memory map would kill the process with SIGBUS. Larger files are
//! mapped read-only, so that they need not fit in memory; for them that risk remains.

use std::io::Read;
use std::path::Path;

/// The largest file read into memory instead of mapped (2 GiB: a sweep of several million
/// points).
pub const MAX_READ_BYTES: u64 = 2 << 30;

/// The bytes of an input file.
pub enum Input {
    /// Read into memory.
    Read(Vec<u8>),
    /// Mapped read-only.
    Mapped(memmap2::Mmap),
}

impl std::ops::Deref for Input {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Input::Read(v) => v,
            Input::Mapped(m) => m,
        }
    }
}

impl Input {
    /// Opens `path`: read when it is at most [`MAX_READ_BYTES`], mapped otherwise.
    pub fn open(path: &Path) -> std::io::Result<Self> {
        let mut file = std::fs::File::open(path)?;
        let len = file.metadata()?.len();
        if len <= MAX_READ_BYTES {
            let mut v = Vec::with_capacity(len as usize);
            // Up to the cap: a file that grows meanwhile is read as it was.
            (&mut file).take(MAX_READ_BYTES).read_to_end(&mut v)?;
            return Ok(Input::Read(v));
        }
        #[allow(
            unsafe_code,
            reason = "read-only mapping of a file too large to read into memory; a concurrent truncation by another process faults, as with any mmap reader (README, Limits)"
        )]
        // SAFETY: mapped read-only and never written through.
        let map = unsafe { memmap2::Mmap::map(&file) }?;
        Ok(Input::Mapped(map))
    }
}
