//! The length fields inside MCAP records, checked against the bytes their record holds before
//! a record is handed to the `mcap` crate, whose parsers size an allocation by a string's or
//! map's length field before reading it: a chunk header whose compression name claims
//! 0xFFFFFFFF bytes would otherwise abort the process with a failed 4 GiB allocation instead
//! of an error naming the record.
//!
//! The layouts are the MCAP specification's (one line per record kind below).

use mcap::records::op;

/// A length field that claims more bytes than its record has left.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field} of a record with opcode 0x{opcode:02x} claims {claimed} bytes, {left} left")]
pub struct LengthError {
    /// The record's opcode.
    pub opcode: u8,
    /// The field, as the specification names it.
    pub field: &'static str,
    /// What the length field says.
    pub claimed: u64,
    /// What the record has left there.
    pub left: u64,
}

struct Cursor<'a> {
    body: &'a [u8],
    pos: usize,
    opcode: u8,
}

impl Cursor<'_> {
    fn err(&self, field: &'static str, claimed: u64) -> LengthError {
        LengthError {
            opcode: self.opcode,
            field,
            claimed,
            left: (self.body.len() - self.pos) as u64,
        }
    }

    fn skip(&mut self, n: u64, field: &'static str) -> Result<(), LengthError> {
        if n > (self.body.len() - self.pos) as u64 {
            return Err(self.err(field, n));
        }
        self.pos += n as usize;
        Ok(())
    }

    fn prefix(&mut self, width: usize, field: &'static str) -> Result<u64, LengthError> {
        if width > self.body.len() - self.pos {
            return Err(self.err(field, width as u64));
        }
        let mut b = [0u8; 8];
        b[..width].copy_from_slice(&self.body[self.pos..self.pos + width]);
        self.pos += width;
        Ok(u64::from_le_bytes(b))
    }

    /// A u32- or u64-prefixed run of bytes (string, bytes, map or array).
    fn run(&mut self, width: usize, field: &'static str) -> Result<(), LengthError> {
        let n = self.prefix(width, field)?;
        self.skip(n, field)
    }

    /// A u32-prefixed map of string keys to string values, each entry checked.
    fn string_map(&mut self, field: &'static str) -> Result<(), LengthError> {
        let n = self.prefix(4, field)?;
        let end = self.pos as u64 + n;
        if n > (self.body.len() - self.pos) as u64 {
            return Err(self.err(field, n));
        }
        while (self.pos as u64) < end {
            self.run(4, field)?;
            self.run(4, field)?;
        }
        Ok(())
    }
}

/// Checks every length field of one record body (opcode `opcode`) against the body's size.
/// Records of kinds this reader does not parse pass.
pub fn check_record(opcode: u8, body: &[u8]) -> Result<(), LengthError> {
    let mut c = Cursor {
        body,
        pos: 0,
        opcode,
    };
    match opcode {
        // profile, library
        op::HEADER => {
            c.run(4, "profile")?;
            c.run(4, "library")
        }
        // id u16, name, encoding, data (u32)
        op::SCHEMA => {
            c.skip(2, "id")?;
            c.run(4, "name")?;
            c.run(4, "encoding")?;
            c.run(4, "data")
        }
        // id u16, schema_id u16, topic, message_encoding, metadata
        op::CHANNEL => {
            c.skip(4, "id")?;
            c.run(4, "topic")?;
            c.run(4, "message_encoding")?;
            c.string_map("metadata")
        }
        // start, end, uncompressed size u64, crc u32, compression, records (u64)
        op::CHUNK => {
            c.skip(28, "chunk header")?;
            c.run(4, "compression")?;
            c.run(8, "records")
        }
        // channel u16, records (u32 bytes)
        op::MESSAGE_INDEX => {
            c.skip(2, "channel_id")?;
            c.run(4, "records")
        }
        // 4 × u64, message_index_offsets (u32 bytes), message_index_length u64,
        // compression, compressed and uncompressed sizes
        op::CHUNK_INDEX => {
            c.skip(32, "chunk index")?;
            c.run(4, "message_index_offsets")?;
            c.skip(8, "message_index_length")?;
            c.run(4, "compression")?;
            c.skip(16, "sizes")
        }
        // log and create time, name, media_type, data (u64), crc
        op::ATTACHMENT => {
            c.skip(16, "times")?;
            c.run(4, "name")?;
            c.run(4, "media_type")?;
            c.run(8, "data")?;
            c.skip(4, "crc")
        }
        // 5 × u64, name, media_type
        op::ATTACHMENT_INDEX => {
            c.skip(40, "attachment index")?;
            c.run(4, "name")?;
            c.run(4, "media_type")
        }
        // counts, times, channel_message_counts (u32 bytes)
        op::STATISTICS => {
            c.skip(8 + 2 + 4 * 4 + 16, "statistics")?;
            c.run(4, "channel_message_counts")
        }
        // name, metadata
        op::METADATA => {
            c.run(4, "name")?;
            c.string_map("metadata")
        }
        // offset, length, name
        op::METADATA_INDEX => {
            c.skip(16, "metadata index")?;
            c.run(4, "name")
        }
        _ => Ok(()),
    }
}

/// Checks every top-level record of an MCAP file (after its magic) that lies within it; a
/// record that runs past the end stops the walk (the readers report that themselves).
pub fn check_file(buf: &[u8]) -> Result<(), (u64, LengthError)> {
    let mut pos = mcap::MAGIC.len().min(buf.len());
    while buf.len() - pos >= 9 {
        let opcode = buf[pos];
        let len = u64::from_le_bytes(buf[pos + 1..pos + 9].try_into().expect("8 bytes"));
        if len > (buf.len() - pos - 9) as u64 {
            break;
        }
        let body = &buf[pos + 9..pos + 9 + len as usize];
        check_record(opcode, body).map_err(|e| (pos as u64, e))?;
        pos += 9 + len as usize;
        if opcode == op::FOOTER {
            break;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chunk header whose compression name claims 0xFFFFFFFF bytes is refused; the same
    /// header with its true length passes.
    #[test]
    fn a_huge_string_length_is_refused() {
        let mut body = vec![0u8; 28];
        body.extend_from_slice(&4u32.to_le_bytes());
        body.extend_from_slice(b"zstd");
        body.extend_from_slice(&3u64.to_le_bytes());
        body.extend_from_slice(b"abc");
        assert_eq!(check_record(op::CHUNK, &body), Ok(()));
        body[28..32].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = check_record(op::CHUNK, &body).unwrap_err();
        assert_eq!(e.field, "compression");
        assert_eq!(e.claimed, u32::MAX as u64);
        // A map entry past its map's end.
        let mut ch = vec![0u8; 4];
        for s in ["/t", "json"] {
            ch.extend_from_slice(&(s.len() as u32).to_le_bytes());
            ch.extend_from_slice(s.as_bytes());
        }
        ch.extend_from_slice(&8u32.to_le_bytes());
        ch.extend_from_slice(&1000u32.to_le_bytes());
        ch.extend_from_slice(&[0; 4]);
        assert_eq!(
            check_record(op::CHANNEL, &ch).unwrap_err().field,
            "metadata"
        );
    }
}
