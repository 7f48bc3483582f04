//! The exit codes of `trim-mcap` (README, "Exit codes") and the error type that carries one.

/// Exit code: success.
pub const EXIT_OK: u8 = 0;
/// Exit code: an error (bad input file, I/O).
pub const EXIT_ERROR: u8 = 1;
/// Exit code: bad usage.
pub const EXIT_USAGE: u8 = 2;
/// Exit code: finished, but something was lost.
pub const EXIT_LOSSES: u8 = 3;

/// An error with the exit code it maps to.
#[derive(Debug)]
pub struct CliError {
    /// Exit code.
    pub code: u8,
    /// What went wrong, with its context chain.
    pub error: anyhow::Error,
}

impl CliError {
    /// An error (exit 1).
    pub fn error(e: impl Into<anyhow::Error>) -> Self {
        Self {
            code: EXIT_ERROR,
            error: e.into(),
        }
    }
    /// A usage error (exit 2).
    pub fn usage(e: impl Into<anyhow::Error>) -> Self {
        Self {
            code: EXIT_USAGE,
            error: e.into(),
        }
    }
}

impl<E: Into<anyhow::Error>> From<E> for CliError {
    fn from(e: E) -> Self {
        Self::error(e)
    }
}
