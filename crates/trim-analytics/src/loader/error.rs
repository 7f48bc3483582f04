//! Why a load failed outright.

use polars::prelude::PolarsError;

/// Why loading failed outright (not a partial read: those are [`crate::loader::FileReport::lost`]).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A file could not be opened or mapped.
    #[error("{path}: cannot {action}")]
    Open {
        /// The file.
        path: String,
        /// What failed (`read`).
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file that is not MCAP at all.
    #[error("{path}: not an MCAP file (no magic at the start)")]
    NotMcap {
        /// The file.
        path: String,
    },
    /// A message did not parse as JSON.
    #[error("{path}: topic {topic}, log_time {log_time}: message is not JSON")]
    BadMessage {
        /// The file.
        path: String,
        /// The topic.
        topic: String,
        /// Its log time.
        log_time: u64,
        /// The parser's error.
        source: serde_json::Error,
    },
    /// polars refused a frame.
    #[error("building a frame")]
    Polars(#[from] PolarsError),
    /// A loader thread panicked (a bug: please report it).
    #[error("{path}: the {stage} thread panicked")]
    Panicked {
        /// The file being read.
        path: String,
        /// `reader` or `parser`.
        stage: &'static str,
    },
}

/// Why [`crate::loader::for_each_batch`] stopped: the loader, or the caller's sink (its error kept as it is).
#[derive(Debug, thiserror::Error)]
pub enum BatchError<E> {
    /// Reading failed.
    #[error(transparent)]
    Load(LoadError),
    /// The sink returned an error.
    #[error(transparent)]
    Sink(E),
}

impl<E> From<LoadError> for BatchError<E> {
    fn from(e: LoadError) -> Self {
        BatchError::Load(e)
    }
}

// The OS or parser error of each variant is its `source`, not part of its message: printed as
// a chain (`{:#}`), it appears once.
