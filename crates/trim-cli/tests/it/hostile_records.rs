//! Damaged records: length fields that would size huge allocations, message records on
//! channels the file never defined. Each damaged file is read by the binary under a 3 GB
//! address-space limit (as in a container), so an allocation sized by a hostile length field
//! aborts the run here instead of passing on a machine that overcommits memory.
use crate::bin;
use crate::generate::{gen, SMALL};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The binary with `args`, its address space limited to 3 GB (`ulimit -v`).
fn limited(args: &[&str]) -> std::process::Output {
    let exe = bin().get_program().to_owned();
    std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 3000000 && exec \"$0\" \"$@\"")
        .arg(exe)
        .args(args)
        .output()
        .unwrap()
}

/// Top-level records of an MCAP file: (offset, opcode, body length).
fn records(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= bytes.len() - 8 {
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        out.push((pos, bytes[pos], len));
        pos += 9 + len;
    }
    out
}

/// The limit is real: a 4 GiB allocation fails under it.
#[test]
fn the_address_space_limit_holds() {
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 3000000 && exec python3 -c 'bytearray(4 << 30)'")
        .output()
        .unwrap();
    assert!(
        !o.status.success(),
        "a 4 GiB allocation passed under the limit"
    );
}

#[test]
fn huge_length_fields_inside_records_are_errors_not_aborts() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    let bytes = std::fs::read(dir.path().join("s.mcap")).unwrap();
    let records = records(&bytes);
    use mcap::records::op;
    let data_end = records.iter().find(|r| r.1 == op::DATA_END).unwrap().0;
    // The first record of a kind in the data section (`summary` false) or in the summary.
    let first = |code: u8, summary: bool| {
        records
            .iter()
            .find(|r| r.1 == code && (r.0 > data_end) == summary)
            .map(|r| r.0)
            .unwrap()
    };
    // (record, offset of a length field inside its body, width): a chunk's compression name
    // (after three u64 and a u32) and its records' length; a summary Schema's name and a
    // summary Channel's topic.
    let chunk = first(op::CHUNK, false);
    let schema = first(op::SCHEMA, true);
    let channel = first(op::CHANNEL, true);
    for (at, width, value, what) in [
        (chunk + 9 + 16, 8, 1u64 << 32, "chunk of 4 GiB uncompressed"),
        (
            chunk + 9 + 16,
            8,
            u64::MAX,
            "chunk of 2^64 bytes uncompressed",
        ),
        (chunk + 9 + 28, 4, u64::MAX, "chunk compression"),
        (chunk + 9 + 32 + 4, 8, u64::MAX, "chunk records"),
        (schema + 9 + 2, 4, u64::MAX, "summary schema name"),
        (channel + 9 + 4, 4, u64::MAX, "summary channel topic"),
    ] {
        let mut b = bytes.clone();
        b[at..at + width].copy_from_slice(&value.to_le_bytes()[..width]);
        let p = dir.path().join("huge.mcap");
        std::fs::write(&p, &b).unwrap();
        // analyze reads the data section: damage there is a loss (3); the summary it does not
        // need, so damage there leaves what it reads intact (0).
        let o = limited(&["analyze", p.to_str().unwrap()]);
        let want: &[i32] = if what.starts_with("chunk") {
            &[3]
        } else {
            &[0]
        };
        assert!(
            o.status.code().is_some_and(|c| want.contains(&c)),
            "analyze, {what}: {:?} {}",
            o.status,
            stderr(&o)
        );
        // info describes the summary: damage there is an error naming the file (1).
        let o = limited(&["info", p.to_str().unwrap()]);
        assert_eq!(
            o.status.code(),
            Some(1),
            "info, {what}: {:?} {}",
            o.status,
            stderr(&o)
        );
        assert!(stderr(&o).contains("huge.mcap"), "{}", stderr(&o));
    }
}

/// A message record on a channel id the file never defined, inside a valid chunk (its CRC
/// recomputed) after messages that are read: a loss reported with exit 3 by analyze and an
/// error by info, not a panic.
#[test]
fn a_message_on_an_undefined_channel_inside_a_chunk_is_a_loss() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    // The same messages in uncompressed chunks, so that one can be edited in place.
    let plain = dir.path().join("plain.mcap");
    crate::hostile::rewrite_with(
        mcap::WriteOptions::new()
            .compression(None)
            .chunk_size(Some(4096)),
        &dir.path().join("s.mcap"),
        &plain,
        |_, _, data| Some(data),
    );
    let mut b = std::fs::read(&plain).unwrap();
    let (chunk, _, _) = *records(&b)
        .iter()
        .find(|r| r.1 == mcap::records::op::CHUNK)
        .unwrap();
    // Chunk body: start, end, uncompressed size (u64), crc (u32), compression (u32 len = 0),
    // records length (u64), records.
    let body = chunk + 9;
    assert_eq!(&b[body + 28..body + 32], &[0, 0, 0, 0], "uncompressed");
    let rec_len = u64::from_le_bytes(b[body + 32..body + 40].try_into().unwrap()) as usize;
    let recs = body + 40;
    // The last message record of the chunk gets channel id 999.
    let (mut pos, mut last) = (recs, None);
    while pos < recs + rec_len {
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if b[pos] == mcap::records::op::MESSAGE {
            last = Some(pos);
        }
        pos += 9 + len;
    }
    let m = last.expect("a message in the first chunk");
    b[m + 9..m + 11].copy_from_slice(&999u16.to_le_bytes());
    let crc = crc32fast::hash(&b[recs..recs + rec_len]);
    b[body + 24..body + 28].copy_from_slice(&crc.to_le_bytes());
    let p = dir.path().join("unknown.mcap");
    std::fs::write(&p, &b).unwrap();
    let o = limited(&["analyze", p.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(3),
        "analyze: {:?} {}",
        o.status,
        stderr(&o)
    );
    assert!(stderr(&o).contains("999"), "{}", stderr(&o));
    let o = limited(&["info", p.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "info: {:?} {}",
        o.status,
        stderr(&o)
    );
    assert!(stderr(&o).contains("unknown.mcap"), "{}", stderr(&o));
}

/// The fuzzing of the loader's own tests, through the binary and under the address-space
/// limit: seeded damage (flipped bits, cuts, length fields set to huge values, zeroed ranges)
/// to a real sweep, each damaged file read by `analyze` and `info`. Every run ends with a
/// documented exit code (0 read, 1 unreadable, 3 something lost), never a panic (101) or an
/// abort (134: an allocation the limit refused).
#[test]
fn seeded_damage_under_the_address_space_limit_never_aborts() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    let good = std::fs::read(dir.path().join("s.mcap")).unwrap();
    let mut rng = trim_solver::numeric::Rng::new(25);
    let mut below = |n: usize| ((rng.uniform() * n as f64) as usize).min(n - 1);
    let mut codes = std::collections::BTreeMap::<i32, u32>::new();
    for k in 0..40 {
        let mut b = good.clone();
        let n = b.len();
        let what = match below(4) {
            0 => {
                let at = below(n);
                b[at] ^= 1 << below(8);
                format!("bit flipped at {at}")
            }
            1 => {
                let cut = below(n);
                b.truncate(cut);
                format!("cut at {cut}")
            }
            2 => {
                let at = below(n - 8);
                let v = [u64::MAX, u32::MAX as u64, 1 << 40][below(3)];
                let w = [4, 8][below(2)];
                b[at..at + w].copy_from_slice(&v.to_le_bytes()[..w]);
                format!("{w} bytes at {at} set to {v:#x}")
            }
            _ => {
                let at = below(n);
                let len = below(64).min(n - at);
                b[at..at + len].fill(0);
                format!("{len} bytes zeroed at {at}")
            }
        };
        let p = dir.path().join(format!("d{k}.mcap"));
        std::fs::write(&p, &b).unwrap();
        for cmd in [&["analyze", "--json"][..], &["info"][..]] {
            let args: Vec<&str> = cmd.iter().copied().chain([p.to_str().unwrap()]).collect();
            let o = limited(&args);
            let code = o.status.code().unwrap_or(-1);
            assert!(
                matches!(code, 0 | 1 | 3),
                "{cmd:?} on {what}: exit {code}: {}",
                stderr(&o)
            );
            *codes.entry(code).or_default() += 1;
        }
    }
    assert!(codes.len() >= 2, "the damage changed nothing: {codes:?}");
}
