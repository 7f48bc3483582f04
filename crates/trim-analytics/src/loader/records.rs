//! The first layer: MCAP records of a mapped file or a decompressed chunk, found in place, and
//! chunks decompressed and CRC-checked. Errors carry their numbers ([`RecordError`],
//! [`ChunkError`]), as the `mcap` crate's own errors do.

use std::borrow::Cow;

/// A record that cannot be read: where it is and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RecordError {
    /// Fewer than the 9 bytes of a record header are left.
    #[error("a record header cut off at byte {offset}")]
    HeaderCutOff {
        /// Offset of the record in its buffer.
        offset: u64,
    },
    /// The record's length field runs past the end of its buffer.
    #[error("a record of {len} bytes at byte {offset} runs past the end ({left} bytes left)")]
    PastEnd {
        /// Offset of the record.
        offset: u64,
        /// The length the record claims.
        len: u64,
        /// Bytes left after its header.
        left: u64,
    },
    /// The `mcap` crate could not parse the record's body.
    #[error("record with opcode 0x{opcode:02x} at byte {offset}: {message}")]
    Body {
        /// Offset of the record.
        offset: u64,
        /// Its opcode.
        opcode: u8,
        /// The parser's message.
        message: String,
    },
}

/// A chunk that cannot be trusted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ChunkError {
    /// The header claims more than a chunk may hold.
    #[error("implausible uncompressed size {size} (at most {limit} bytes)")]
    ImplausibleSize {
        /// The size the header claims.
        size: u64,
        /// The most a chunk may hold.
        limit: u64,
    },
    /// A compression this reader does not know.
    #[error("unsupported chunk compression {0:?}")]
    UnsupportedCompression(String),
    /// zstd failed.
    #[error("zstd: {0}")]
    Zstd(String),
    /// The data decompressed to another size than the header says.
    #[error("decompressed to {decompressed} bytes, the header says {header}")]
    SizeMismatch {
        /// The header's uncompressed size.
        header: u64,
        /// What decompression gave.
        decompressed: u64,
    },
    /// The CRC of the decompressed data differs from the header's.
    #[error("CRC mismatch (header {saved:08x}, data {calculated:08x})")]
    BadCrc {
        /// The CRC in the chunk header.
        saved: u32,
        /// The CRC of the data.
        calculated: u32,
    },
    /// A record inside the chunk.
    #[error(transparent)]
    Record(#[from] RecordError),
}

/// The most one chunk may hold uncompressed (1 GiB): MCAP chunks are megabytes (trim-mcap
/// writes 4 MiB); a corrupt header must not make the reader allocate without bound.
pub const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// zstd's largest ratio: a block decodes to at most 128 KiB and takes at least 4 bytes.
const ZSTD_MAX_RATIO: u64 = 32 * 1024;

/// The message count of a file's Statistics record, found through the footer and read in
/// place with every length checked against the file (the `mcap` crate's `Summary::read`
/// allocates what a corrupt length field claims). `None`: no summary, or no statistics.
pub(super) fn summary_message_count(buf: &[u8]) -> Option<u64> {
    // Footer: opcode, length 20, summary_start, summary_offset_start, summary_crc; magic.
    let footer = buf.len().checked_sub(8 + 9 + 20)?;
    if buf[footer] != mcap::records::op::FOOTER || &buf[buf.len() - 8..] != mcap::MAGIC {
        return None;
    }
    let start = u64::from_le_bytes(buf[footer + 9..footer + 17].try_into().ok()?);
    if start == 0 || start >= footer as u64 {
        return None;
    }
    let mut pos = start as usize;
    while pos + 9 <= footer {
        let op = buf[pos];
        let len = u64::from_le_bytes(buf[pos + 1..pos + 9].try_into().ok()?);
        let body = buf.get(pos + 9..)?.get(..usize::try_from(len).ok()?)?;
        if op == mcap::records::op::STATISTICS {
            return Some(u64::from_le_bytes(body.get(..8)?.try_into().ok()?));
        }
        pos += 9 + body.len();
    }
    None
}

/// A chunk as found in the file: header and compressed bytes (borrowed from the mapping).
pub(super) struct RawChunk<'a> {
    pub(super) offset: usize,
    pub(super) header: mcap::records::ChunkHeader,
    pub(super) data: Cow<'a, [u8]>,
}

/// MCAP records (opcode, u64 length, body) of a buffer, parsed in place: the mcap crate's
/// `LinearReader` copies every record, chunks included, into its own buffer first. Ends at the
/// data end record (the summary section repeats what the data section had) or at the end of
/// the buffer.
pub(super) struct Records<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Records<'a> {
    /// The records of `buf` from byte `pos` on.
    pub(super) fn new(buf: &'a [u8], pos: usize) -> Self {
        Self { buf, pos }
    }

    /// The offset of the next record.
    pub(super) fn pos(&self) -> usize {
        self.pos
    }
}

impl<'a> Iterator for Records<'a> {
    type Item = Result<mcap::records::Record<'a>, RecordError>;

    fn next(&mut self) -> Option<Self::Item> {
        let rest = &self.buf[self.pos.min(self.buf.len())..];
        if rest.is_empty() {
            return None;
        }
        if rest.len() < 9 {
            let offset = self.pos as u64;
            self.pos = self.buf.len();
            return Some(Err(RecordError::HeaderCutOff { offset }));
        }
        let op = rest[0];
        let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
        if len > (rest.len() - 9) as u64 {
            let at = self.pos;
            self.pos = self.buf.len();
            return Some(Err(RecordError::PastEnd {
                offset: at as u64,
                len,
                left: (rest.len() - 9) as u64,
            }));
        }
        let body = &rest[9..9 + len as usize];
        self.pos += 9 + len as usize;
        if op == mcap::records::op::DATA_END || op == mcap::records::op::FOOTER {
            self.pos = self.buf.len();
        }
        // Messages, nearly every record, parsed by hand: channel u16, sequence u32, log and
        // publish time u64, then the data (the spec's layout).
        if op == mcap::records::op::MESSAGE && body.len() >= 22 {
            let u64_at = |i: usize| u64::from_le_bytes(body[i..i + 8].try_into().expect("8 bytes"));
            return Some(Ok(mcap::records::Record::Message {
                header: mcap::records::MessageHeader {
                    channel_id: u16::from_le_bytes([body[0], body[1]]),
                    sequence: u32::from_le_bytes(body[2..6].try_into().expect("4 bytes")),
                    log_time: u64_at(6),
                    publish_time: u64_at(14),
                },
                data: Cow::Borrowed(&body[22..]),
            }));
        }
        // Only chunks, schemas and channels are used: the rest (message indexes above all,
        // which the crate would parse into vectors) is passed on unparsed.
        use mcap::records::op;
        if !matches!(
            op,
            op::CHUNK | op::SCHEMA | op::CHANNEL | op::MESSAGE | op::METADATA
        ) {
            return Some(Ok(mcap::records::Record::Unknown {
                opcode: op,
                data: Cow::Borrowed(body),
            }));
        }
        let offset = (self.pos - 9 - len as usize) as u64;
        // The crate sizes allocations by the length fields inside a record: each is checked
        // against the record's bytes first.
        if let Err(e) = crate::lengths::check_record(op, body) {
            return Some(Err(RecordError::Body {
                offset,
                opcode: op,
                message: e.to_string(),
            }));
        }
        Some(mcap::parse_record(op, body).map_err(|e| RecordError::Body {
            offset,
            opcode: op,
            message: e.to_string(),
        }))
    }
}

/// One record of a decompressed chunk: a message located in the chunk's buffer, or any
/// other record (schemas, channels), owned.
pub(super) enum Item {
    Message(ChunkMessage),
    // Boxed: a `Record` is several times the size of a message's entry, and chunks hold
    // thousands of messages to one channel record.
    Record(usize, Box<mcap::records::Record<'static>>),
}

/// A message located in a buffer (a chunk's, or the mapped file for top-level messages).
pub(super) struct ChunkMessage {
    pub(super) channel_id: u16,
    pub(super) log_time: u64,
    pub(super) sequence: u32,
    pub(super) start: usize,
    pub(super) end: usize,
}

/// A decompressed chunk's records, on a worker thread: the per-message work that does not
/// need the channel table.
pub(super) fn split(data: &[u8]) -> Result<Vec<Item>, RecordError> {
    let base = data.as_ptr() as usize;
    // About one entry per 400 bytes of our sweeps' chunks; more just grows the vector.
    let mut items = Vec::with_capacity(data.len() / 400);
    let mut records = Records::new(data, 0);
    loop {
        // Message records, nearly all of a chunk, straight from their header bytes (the
        // general path builds and moves a whole `Record` for each).
        let rest = &data[records.pos.min(data.len())..];
        if rest.len() >= 9 + 22 && rest[0] == mcap::records::op::MESSAGE {
            let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
            if len >= 22 && len <= (rest.len() - 9) as u64 {
                let h = &rest[9..];
                let start = records.pos + 9 + 22;
                items.push(Item::Message(ChunkMessage {
                    channel_id: u16::from_le_bytes([h[0], h[1]]),
                    sequence: u32::from_le_bytes(h[2..6].try_into().expect("4 bytes")),
                    log_time: u64::from_le_bytes(h[6..14].try_into().expect("8 bytes")),
                    start,
                    end: records.pos + 9 + len as usize,
                }));
                records.pos += 9 + len as usize;
                continue;
            }
        }
        let at = records.pos();
        let Some(rec) = records.next() else { break };
        match rec? {
            mcap::records::Record::Message { header, data: d } => {
                let start = d.as_ptr() as usize - base;
                items.push(Item::Message(ChunkMessage {
                    channel_id: header.channel_id,
                    log_time: header.log_time,
                    sequence: header.sequence,
                    start,
                    end: start + d.len(),
                }));
            }
            r @ (mcap::records::Record::Schema { .. } | mcap::records::Record::Channel(_)) => {
                items.push(Item::Record(at, Box::new(r.into_owned())));
            }
            _ => {}
        }
    }
    Ok(items)
}

/// A chunk's records, decompressed into `data`, with its CRC checked when it has one.
pub(super) fn decompress(c: &RawChunk<'_>, data: &mut Vec<u8>) -> Result<(), ChunkError> {
    let size = c.header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Err(ChunkError::ImplausibleSize {
            size,
            limit: MAX_CHUNK_BYTES,
        });
    }
    data.clear();
    match c.header.compression.as_str() {
        "" => data.extend_from_slice(&c.data),
        "zstd" => {
            // Checked before allocating: what zstd can expand these bytes to at most, and
            // the size the frame itself records, when it does.
            let bound = (c.data.len() as u64).saturating_mul(ZSTD_MAX_RATIO);
            if size > bound {
                return Err(ChunkError::ImplausibleSize { size, limit: bound });
            }
            if let Ok(Some(n)) = zstd::zstd_safe::get_frame_content_size(&c.data) {
                if n != size {
                    return Err(ChunkError::SizeMismatch {
                        header: size,
                        decompressed: n,
                    });
                }
            }
            data.reserve(size as usize);
            zstd::bulk::Decompressor::new()
                .and_then(|mut d| d.decompress_to_buffer(&c.data[..], data))
                .map_err(|e| ChunkError::Zstd(e.to_string()))?;
        }
        other => return Err(ChunkError::UnsupportedCompression(other.to_string())),
    }
    if data.len() as u64 != size {
        return Err(ChunkError::SizeMismatch {
            header: size,
            decompressed: data.len() as u64,
        });
    }
    let crc = c.header.uncompressed_crc;
    if crc != 0 {
        let got = crc32fast::hash(data);
        if got != crc {
            return Err(ChunkError::BadCrc {
                saved: crc,
                calculated: got,
            });
        }
    }
    Ok(())
}
