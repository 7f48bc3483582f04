//! What a load says of each file: what was read, what was lost and why (typed, with the
//! numbers), and which channels could not be loaded.

use super::records::{ChunkError, RecordError};

/// Why a file was read only in part: everything before the damage was read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Loss {
    /// The record structure breaks off: a record cut short, or one that cannot be parsed.
    #[error("the file is damaged after byte {after_byte}: {error}")]
    Damaged {
        /// End of the last record read in full.
        after_byte: u64,
        /// What is wrong with the next one.
        error: RecordError,
    },
    /// A chunk cannot be trusted (its CRC, its size, its compression, its records).
    #[error("stopped after {messages_before} messages: chunk at byte {offset}: {error}")]
    Chunk {
        /// Offset of the chunk's data in the file.
        offset: u64,
        /// Messages read before it.
        messages_before: u64,
        /// What is wrong with it.
        error: ChunkError,
    },
    /// A message names a channel the file has not defined.
    #[error("{}record at byte {at}: {error}", chunk.map(|c| format!("chunk at byte {c}: ")).unwrap_or_default())]
    Message {
        /// The chunk it is in (`None`: a top-level record).
        chunk: Option<u64>,
        /// The record's offset: in the file, or in the chunk's decompressed records.
        at: u64,
        /// What it names that is missing.
        error: UnknownChannel,
    },
    /// The data section's CRC (in its data end record) differs from the bytes': a record
    /// outside the chunks (a schema, a channel, a chunk header) was changed.
    #[error("data section CRC mismatch (data end record {saved:08x}, file {calculated:08x})")]
    DataSectionCrc {
        /// The CRC in the data end record.
        saved: u32,
        /// The CRC of the data section's bytes.
        calculated: u32,
    },
    /// The file ends at a record boundary without its data end record and footer: cut short.
    #[error("the file ends at byte {size} without its data end record and footer (cut short?)")]
    NoEnd {
        /// The file's size.
        size: u64,
    },
    /// The file reads to its end, but its summary lists more (or fewer) messages.
    #[error("the summary lists {listed} messages, {read} were read")]
    CountMismatch {
        /// Messages in the summary's statistics.
        listed: u64,
        /// Messages read.
        read: u64,
    },
}

/// A JSON channel that could not be loaded, and why (its messages are counted as skipped).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnusableChannel {
    /// The channel's topic.
    pub topic: String,
    /// Why: its schema does not parse, say.
    pub reason: String,
}

/// What was read from one file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FileReport {
    /// The file.
    pub path: String,
    /// Messages read into frames.
    pub messages: u64,
    /// Messages on topics that are not JSON + JSON Schema (not loaded).
    pub skipped: u64,
    /// Messages the summary section says the file holds, when it has one.
    pub expected: Option<u64>,
    /// Why reading stopped early, if it did: everything before that point was read.
    pub lost: Option<Loss>,
    /// JSON channels that could not be loaded (their messages are in `skipped`).
    pub unusable_channels: Vec<UnusableChannel>,
    /// Messages dropped because a value had another JSON type than their schema says (in the
    /// columns read): counted among `messages`, never in a frame.
    pub schema_violations: u64,
    /// The first of them: topic, log time and field.
    pub first_violation: Option<String>,
    /// Messages per topic, as routed (read or skipped).
    pub messages_by_topic: std::collections::BTreeMap<String, u64>,
    /// The metadata records of the data section, by name.
    pub metadata: std::collections::BTreeMap<String, std::collections::BTreeMap<String, String>>,
}

/// A record that names another the file has not defined (before it, or at all).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum UnknownChannel {
    /// A message on an undefined channel.
    #[error("a message on channel {channel_id}, which no channel record before it defines")]
    Channel {
        /// The channel id the message names.
        channel_id: u16,
    },
    /// A channel naming an undefined schema.
    #[error(
        "channel {channel_id} names schema {schema_id}, which no schema record before it defines"
    )]
    Schema {
        /// The channel.
        channel_id: u16,
        /// The schema id it names.
        schema_id: u16,
    },
}
