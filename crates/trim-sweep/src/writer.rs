//! The MCAP writer of a sweep: chunks are built and compressed on the rayon pool, then
//! appended in order by one thread.
//!
//! Why not `mcap::Writer`: it compresses every chunk on the single writer thread, message by
//! message, through zstd's streaming API. On a 10⁶-point sweep that was 60 % of the CPU time
//! (zstd in its slower external-dictionary mode, plus copying every small write into zstd's
//! window) and it bounded the wall time while the solver pool waited. Here a [`ChunkBuilder`]
//! lays out a chunk's Message records in one buffer on a worker thread, [`ChunkBuilder::finish`]
//! compresses the whole buffer in one call, and [`McapFile`] appends finished chunks with their
//! Message Index records and keeps the summary.
//!
//! Record fields are serialised by the `mcap` crate's own record types (binrw), except where
//! the crate's writer writes them by hand too: the Message record (the hot one, 22 bytes of
//! header), the Footer, and the data that follows a Schema or Attachment header. The tests
//! read the files back with the crate's reader, its indexes and CRCs included
//! (`tests/writer.rs`); CI also reads them with the Python `mcap` package, `@mcap/core` and
//! `pymcap-cli doctor`.
//!
//! Layout ([spec](https://mcap.dev/spec)): magic, Header, then in the data section Metadata
//! and Attachment records, then zstd Chunks, each preceded by the Schema and Channel records
//! (outside chunks) of the channels it is the first to use and followed by its Message Index
//! records; DataEnd with the data-section CRC; a summary section with those Schemas and
//! Channels again, Statistics, Chunk, Attachment and Metadata indexes, Summary Offsets; Footer
//! with the summary CRC; magic.
//!
//! A channel that never gets a message is never written: a sweep registers a channel for
//! every branch the solver can number (an F-16 Mach sweep has 33 of them), and a viewer
//! listing 69 empty topics buries the few that hold trims. Channel ids are the registration
//! order all the same, so they may have gaps.

use std::collections::BTreeMap;
use std::io::{self, Cursor, Write};

use binrw::BinWrite;
use mcap::records::{self, op};

/// A chunk closes after the grid point whose messages take its records past this size.
pub const CHUNK_BYTES: usize = 4 << 20;

/// Where the sequence field sits in a Message record: after opcode, record length, channel id.
const SEQUENCE_AT: usize = 1 + 8 + 2;

/// The uncompressed records of one chunk, laid out as they will be in the file.
///
/// Sequence numbers are counted from 0 per channel within the chunk; [`ChunkBuilder::finish`]
/// adds each channel's count over the earlier chunks, known only once those are laid out.
pub struct ChunkBuilder {
    buf: Vec<u8>,
    /// Message index entries per channel id (offsets into `buf`).
    entries: Vec<Vec<records::MessageIndexEntry>>,
    bounds: Option<(u64, u64)>,
}

/// Buffers handed back after use: without them a sweep faults in fresh pages for every chunk
/// (two buffers of a few MB each).
#[derive(Default)]
pub struct Spare(std::sync::Mutex<Vec<Vec<u8>>>);

impl Spare {
    /// A cleared buffer of at least `capacity` bytes.
    pub fn take(&self, capacity: usize) -> Vec<u8> {
        let got = self.0.lock().map(|mut v| v.pop()).unwrap_or(None);
        let mut buf = got.unwrap_or_default();
        buf.reserve(capacity);
        buf
    }

    /// Keeps `buf` for a later [`Spare::take`] (a bounded number of them).
    pub fn put(&self, mut buf: Vec<u8>) {
        buf.clear();
        if let Ok(mut v) = self.0.lock() {
            if v.len() < 64 {
                v.push(buf);
            }
        }
    }
}

impl ChunkBuilder {
    /// An empty chunk for channel ids below `ids`, its buffer from `spare`.
    pub fn new(ids: usize, spare: &Spare) -> Self {
        Self {
            buf: spare.take(CHUNK_BYTES + (64 << 10)),
            entries: vec![Vec::new(); ids],
            bounds: None,
        }
    }

    /// Bytes of records so far.
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// No message yet.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }

    /// Appends a Message record on `channel` (log time = publish time = `time_ns`) whose data
    /// `write` appends to the buffer it is given.
    pub fn message(&mut self, channel: u16, time_ns: u64, write: impl FnOnce(&mut Vec<u8>)) {
        let start = self.buf.len();
        let local_seq = self.entries[channel as usize].len() as u32;
        self.buf.push(op::MESSAGE);
        self.buf.extend_from_slice(&[0; 8]);
        self.buf.extend_from_slice(&channel.to_le_bytes());
        self.buf.extend_from_slice(&local_seq.to_le_bytes());
        self.buf.extend_from_slice(&time_ns.to_le_bytes());
        self.buf.extend_from_slice(&time_ns.to_le_bytes());
        write(&mut self.buf);
        let len = (self.buf.len() - start - 9) as u64;
        self.buf[start + 1..start + 9].copy_from_slice(&len.to_le_bytes());
        self.entries[channel as usize].push(records::MessageIndexEntry {
            log_time: time_ns,
            offset: start as u64,
        });
        self.bounds = Some(match self.bounds {
            None => (time_ns, time_ns),
            Some((a, b)) => (a.min(time_ns), b.max(time_ns)),
        });
    }

    /// Messages per channel id in this chunk.
    pub fn counts(&self) -> impl Iterator<Item = u32> + '_ {
        self.entries.iter().map(|e| e.len() as u32)
    }

    /// Rebases the sequence numbers (`seq_base[c]` = messages on channel `c` in all earlier
    /// chunks), takes the CRC and compresses the records with zstd at `level` into a buffer
    /// from `spare_out`; the records' buffer goes back to `spare_in`.
    pub fn finish(
        mut self,
        seq_base: &[u32],
        level: i32,
        spare_in: &Spare,
        spare_out: &Spare,
    ) -> io::Result<FinishedChunk> {
        for (entries, &base) in self.entries.iter().zip(seq_base) {
            if base == 0 {
                continue;
            }
            for (i, e) in entries.iter().enumerate() {
                let at = e.offset as usize + SEQUENCE_AT;
                let seq = base.wrapping_add(i as u32);
                self.buf[at..at + 4].copy_from_slice(&seq.to_le_bytes());
            }
        }
        let uncompressed_crc = crc32fast::hash(&self.buf);
        let mut data = spare_out.take(zstd::zstd_safe::compress_bound(self.buf.len()));
        compress(&self.buf, level, &mut data)?;
        let (start, end) = self.bounds.unwrap_or((0, 0));
        let uncompressed_size = self.buf.len() as u64;
        spare_in.put(std::mem::take(&mut self.buf));
        Ok(FinishedChunk {
            header: records::ChunkHeader {
                message_start_time: start,
                message_end_time: end,
                uncompressed_size,
                uncompressed_crc,
                compression: "zstd".into(),
                compressed_size: data.len() as u64,
            },
            data,
            indexes: self
                .entries
                .into_iter()
                .enumerate()
                .filter(|(_, e)| !e.is_empty())
                .map(|(c, records)| records::MessageIndex {
                    channel_id: c as u16,
                    records,
                })
                .collect(),
        })
    }
}

/// One zstd context per pool thread, kept across chunks (a context is a few MB to set up).
/// `out` has room for zstd's bound on the compressed size.
fn compress(data: &[u8], level: i32, out: &mut Vec<u8>) -> io::Result<()> {
    thread_local! {
        static CTX: std::cell::RefCell<Option<(i32, zstd::bulk::Compressor<'static>)>> =
            const { std::cell::RefCell::new(None) };
    }
    CTX.with(|cell| {
        let mut slot = cell.borrow_mut();
        if slot.as_ref().map(|(l, _)| *l) != Some(level) {
            *slot = Some((level, zstd::bulk::Compressor::new(level)?));
        }
        let (_, ctx) = slot.as_mut().expect("just set");
        ctx.compress_to_buffer(data, out).map(|_| ())
    })
}

/// A compressed chunk, ready to append.
pub struct FinishedChunk {
    header: records::ChunkHeader,
    data: Vec<u8>,
    indexes: Vec<records::MessageIndex>,
}

/// An MCAP file being written: the records outside chunks, finished chunks in order, and the
/// summary kept for [`McapFile::finish`].
pub struct McapFile<W: Write> {
    w: W,
    pos: u64,
    /// CRC of everything written so far (the data section's CRC until DataEnd).
    crc: crc32fast::Hasher,
    /// Every registered schema, and whether it is written yet.
    schemas: Vec<(records::SchemaHeader, Vec<u8>, bool)>,
    /// Every registered channel, and whether it is written yet.
    channels: Vec<(records::Channel, bool)>,
    stats: records::Statistics,
    chunk_indexes: Vec<records::ChunkIndex>,
    attachment_indexes: Vec<records::AttachmentIndex>,
    metadata_indexes: Vec<records::MetadataIndex>,
    scratch: Vec<u8>,
}

/// What [`McapFile::finish`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The Statistics record.
    pub stats: records::Statistics,
    /// Bytes in the file.
    pub bytes: u64,
}

impl<W: Write> McapFile<W> {
    /// Writes the magic and the Header record (`profile`, `library`).
    pub fn new(w: W, profile: &str, library: &str) -> io::Result<Self> {
        let mut f = Self {
            w,
            pos: 0,
            crc: crc32fast::Hasher::new(),
            schemas: Vec::new(),
            channels: Vec::new(),
            stats: records::Statistics::default(),
            chunk_indexes: Vec::new(),
            attachment_indexes: Vec::new(),
            metadata_indexes: Vec::new(),
            scratch: Vec::new(),
        };
        f.raw(mcap::MAGIC)?;
        f.record(
            op::HEADER,
            &records::Header {
                profile: profile.into(),
                library: library.into(),
            },
        )?;
        Ok(f)
    }

    /// Bytes written so far.
    pub fn position(&self) -> u64 {
        self.pos
    }

    fn raw(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.w.write_all(bytes)?;
        self.crc.update(bytes);
        self.pos += bytes.len() as u64;
        Ok(())
    }

    /// Serialises `rec` with the mcap crate's record layout, preceded by opcode and length.
    fn record<T>(&mut self, opcode: u8, rec: &T) -> io::Result<()>
    where
        T: for<'a> BinWrite<Args<'a> = ()>,
    {
        let mut body = std::mem::take(&mut self.scratch);
        body.clear();
        rec.write_le(&mut Cursor::new(&mut body))
            .map_err(io::Error::other)?;
        let r = self
            .raw(&[opcode])
            .and_then(|_| self.raw(&(body.len() as u64).to_le_bytes()))
            .and_then(|_| self.raw(&body));
        self.scratch = body;
        r
    }

    /// Registers a schema; returns its id (1, 2, ...: 0 means "no schema"). Its record is
    /// written before the first chunk with a message on a channel of this schema.
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        let header = records::SchemaHeader {
            id: self.schemas.len() as u16 + 1,
            name: name.into(),
            encoding: encoding.into(),
        };
        let id = header.id;
        self.schemas.push((header, data.to_vec(), false));
        Ok(id)
    }

    fn write_schema(&mut self, header: &records::SchemaHeader, data: &[u8]) -> io::Result<()> {
        let mut body = Vec::new();
        header
            .write_le(&mut Cursor::new(&mut body))
            .map_err(io::Error::other)?;
        self.raw(&[op::SCHEMA])?;
        self.raw(&((body.len() + 4 + data.len()) as u64).to_le_bytes())?;
        self.raw(&body)?;
        self.raw(&(data.len() as u32).to_le_bytes())?;
        self.raw(data)
    }

    /// Registers a channel; returns its id (1, 2, ...: the order of the calls, as the mcap
    /// crate's writer numbers them). Its record is written before the first chunk with a
    /// message on it, and not at all if none comes.
    pub fn add_channel(
        &mut self,
        schema_id: u16,
        topic: &str,
        message_encoding: &str,
        metadata: BTreeMap<String, String>,
    ) -> io::Result<u16> {
        let ch = records::Channel {
            id: self.channels.len() as u16 + 1,
            schema_id,
            topic: topic.into(),
            message_encoding: message_encoding.into(),
            metadata,
        };
        let id = ch.id;
        self.channels.push((ch, false));
        Ok(id)
    }

    /// Writes the Schema and Channel records of `channel` unless they are written already.
    fn declare(&mut self, channel: u16) -> io::Result<()> {
        let Some(c) = channel.checked_sub(1).map(usize::from) else {
            return Ok(());
        };
        if c >= self.channels.len() || self.channels[c].1 {
            return Ok(());
        }
        let schema_id = self.channels[c].0.schema_id;
        if let Some(s) = schema_id.checked_sub(1).map(usize::from) {
            if s < self.schemas.len() && !self.schemas[s].2 {
                let (header, data) = (
                    self.schemas[s].0.clone(),
                    std::mem::take(&mut self.schemas[s].1),
                );
                let r = self.write_schema(&header, &data);
                self.schemas[s].1 = data;
                r?;
                self.schemas[s].2 = true;
                self.stats.schema_count += 1;
            }
        }
        let ch = self.channels[c].0.clone();
        self.record(op::CHANNEL, &ch)?;
        self.channels[c].1 = true;
        self.stats.channel_count += 1;
        Ok(())
    }

    /// Writes a Metadata record.
    pub fn write_metadata(&mut self, m: &records::Metadata) -> io::Result<()> {
        let offset = self.pos;
        self.record(op::METADATA, m)?;
        self.metadata_indexes.push(records::MetadataIndex {
            offset,
            length: self.pos - offset,
            name: m.name.clone(),
        });
        self.stats.metadata_count += 1;
        Ok(())
    }

    /// Writes an Attachment record (its CRC covers the fields before it, as the spec says).
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> io::Result<()> {
        let header = records::AttachmentHeader {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: media_type.into(),
        };
        let mut body = Vec::with_capacity(data.len() + 64);
        header
            .write_le(&mut Cursor::new(&mut body))
            .map_err(io::Error::other)?;
        body.extend_from_slice(&(data.len() as u64).to_le_bytes());
        body.extend_from_slice(data);
        let crc = crc32fast::hash(&body);
        body.extend_from_slice(&crc.to_le_bytes());
        let offset = self.pos;
        self.raw(&[op::ATTACHMENT])?;
        self.raw(&(body.len() as u64).to_le_bytes())?;
        self.raw(&body)?;
        self.attachment_indexes.push(records::AttachmentIndex {
            offset,
            length: self.pos - offset,
            log_time: header.log_time,
            create_time: header.create_time,
            data_size: data.len() as u64,
            name: header.name,
            media_type: header.media_type,
        });
        self.stats.attachment_count += 1;
        Ok(())
    }

    /// Appends a finished chunk and its Message Index records; hands back the chunk's buffer
    /// for reuse.
    pub fn write_chunk(&mut self, c: FinishedChunk) -> io::Result<Vec<u8>> {
        for idx in &c.indexes {
            self.declare(idx.channel_id)?;
        }
        let chunk_start = self.pos;
        let mut head = Vec::with_capacity(64);
        c.header
            .write_le(&mut Cursor::new(&mut head))
            .map_err(io::Error::other)?;
        self.raw(&[op::CHUNK])?;
        self.raw(&((head.len() + c.data.len()) as u64).to_le_bytes())?;
        self.raw(&head)?;
        self.raw(&c.data)?;
        let chunk_length = self.pos - chunk_start;
        let index_start = self.pos;
        let mut offsets = BTreeMap::new();
        let mut count = 0u64;
        for idx in &c.indexes {
            offsets.insert(idx.channel_id, self.pos);
            self.record(op::MESSAGE_INDEX, idx)?;
            let n = idx.records.len() as u64;
            *self
                .stats
                .channel_message_counts
                .entry(idx.channel_id)
                .or_default() += n;
            count += n;
        }
        if count > 0 {
            let (a, b) = (c.header.message_start_time, c.header.message_end_time);
            if self.stats.message_count == 0 {
                self.stats.message_start_time = a;
                self.stats.message_end_time = b;
            } else {
                self.stats.message_start_time = self.stats.message_start_time.min(a);
                self.stats.message_end_time = self.stats.message_end_time.max(b);
            }
        }
        self.stats.message_count += count;
        self.stats.chunk_count += 1;
        self.chunk_indexes.push(records::ChunkIndex {
            message_start_time: c.header.message_start_time,
            message_end_time: c.header.message_end_time,
            chunk_start_offset: chunk_start,
            chunk_length,
            message_index_offsets: offsets,
            message_index_length: self.pos - index_start,
            compression: c.header.compression.clone(),
            compressed_size: c.header.compressed_size,
            uncompressed_size: c.header.uncompressed_size,
        });
        Ok(c.data)
    }

    /// A summary group: the records, then its Summary Offset (none for an empty group).
    fn group<T>(
        &mut self,
        opcode: u8,
        records: &[T],
        offsets: &mut Vec<records::SummaryOffset>,
    ) -> io::Result<()>
    where
        T: for<'a> BinWrite<Args<'a> = ()>,
    {
        let start = self.pos;
        for r in records {
            self.record(opcode, r)?;
        }
        self.close_group(opcode, start, offsets);
        Ok(())
    }

    fn close_group(&self, opcode: u8, start: u64, offsets: &mut Vec<records::SummaryOffset>) {
        if self.pos > start {
            offsets.push(records::SummaryOffset {
                group_opcode: opcode,
                group_start: start,
                group_length: self.pos - start,
            });
        }
    }

    /// Writes DataEnd, the summary section, the Footer and the closing magic; flushes.
    /// Returns the inner writer and what was written.
    pub fn finish(mut self) -> io::Result<(W, Written)> {
        let data_section_crc = self.crc.clone().finalize();
        self.record(op::DATA_END, &records::DataEnd { data_section_crc })?;
        // From here on `crc` is the summary section's CRC.
        self.crc = crc32fast::Hasher::new();
        let summary_start = self.pos;
        let mut offsets = Vec::new();
        let start = self.pos;
        for (header, data, written) in std::mem::take(&mut self.schemas) {
            if written {
                self.write_schema(&header, &data)?;
            }
        }
        self.close_group(op::SCHEMA, start, &mut offsets);
        let channels: Vec<_> = std::mem::take(&mut self.channels)
            .into_iter()
            .filter_map(|(ch, written)| written.then_some(ch))
            .collect();
        self.group(op::CHANNEL, &channels, &mut offsets)?;
        let stats = self.stats.clone();
        self.group(op::STATISTICS, std::slice::from_ref(&stats), &mut offsets)?;
        let chunks = std::mem::take(&mut self.chunk_indexes);
        self.group(op::CHUNK_INDEX, &chunks, &mut offsets)?;
        let attachments = std::mem::take(&mut self.attachment_indexes);
        self.group(op::ATTACHMENT_INDEX, &attachments, &mut offsets)?;
        let metadata = std::mem::take(&mut self.metadata_indexes);
        self.group(op::METADATA_INDEX, &metadata, &mut offsets)?;
        let summary_offset_start = self.pos;
        for so in offsets {
            self.record(op::SUMMARY_OFFSET, &so)?;
        }
        // The summary CRC covers the summary section and the Footer up to the CRC field.
        self.raw(&[op::FOOTER])?;
        self.raw(&20u64.to_le_bytes())?;
        self.raw(&summary_start.to_le_bytes())?;
        self.raw(&summary_offset_start.to_le_bytes())?;
        let summary_crc = self.crc.clone().finalize();
        self.raw(&summary_crc.to_le_bytes())?;
        self.raw(mcap::MAGIC)?;
        self.w.flush()?;
        Ok((
            self.w,
            Written {
                stats,
                bytes: self.pos,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-laid Message record is the one the mcap crate's types describe.
    #[test]
    fn message_record_matches_the_crate_layout() {
        let mut b = ChunkBuilder::new(3, &Spare::default());
        b.message(2, 7_000_000, |out| out.extend_from_slice(b"{\"a\":1}"));
        b.message(2, 8_000_000, |out| out.extend_from_slice(b"{}"));
        let header = records::MessageHeader {
            channel_id: 2,
            sequence: 1,
            log_time: 8_000_000,
            publish_time: 8_000_000,
        };
        let mut head = Vec::new();
        header.write_le(&mut Cursor::new(&mut head)).unwrap();
        let mut want = vec![op::MESSAGE];
        want.extend_from_slice(&(head.len() as u64 + 2).to_le_bytes());
        want.extend_from_slice(&head);
        want.extend_from_slice(b"{}");
        let second = b.entries[2][1].offset as usize;
        assert_eq!(&b.buf[second..], &want[..]);
    }
}
