//! What to load, and in which batches.

/// Options of a load.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Rows per batch handed to the callback (bounds memory).
    pub batch_rows: usize,
    /// Only these topics (all JSON topics when `None`).
    pub topics: Option<Vec<String>>,
    /// Only these schema columns (flattened names; all when `None`). The others are skipped
    /// while parsing, not converted: a summary that needs a few columns reads faster.
    pub columns: Option<Vec<String>>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            batch_rows: 16_384,
            topics: None,
            columns: None,
        }
    }
}
