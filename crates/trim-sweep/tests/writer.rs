//! The sweep's own MCAP writer (`trim_sweep::writer`) checked against the `mcap` crate: its
//! reader (linear and indexed), its `Writer` as an oracle for the summary, and CRCs and
//! offsets recomputed here from the spec.
use std::collections::BTreeMap;
use std::path::Path;

use trim_sweep::spec::SweepSpec;
use trim_sweep::{generate, GenerateOptions};

/// ~13 000 points: several chunks of 4 MiB and a short one at the end of a task.
const SWEEP: &str = r#"
mode = "subsonic"
model = "paper-fighter"
[axes.alpha]
unit = "deg"
start = 0.0
stop = 15.0
count = 16
[axes.beta]
unit = "deg"
values = [0.0, 3.0, 6.0]
[axes.theta]
unit = "deg"
start = -20.0
stop = 40.0
count = 7
[axes.phi]
unit = "deg"
start = -60.0
stop = 60.0
count = 41
"#;

/// Two points, one trim each: `branch_1` has no message at all.
const TINY: &str = r#"
mode = "subsonic"
model = "paper-fighter"
[axes.alpha]
unit = "deg"
values = [5.0]
[axes.beta]
unit = "deg"
values = [0.0]
[axes.theta]
unit = "deg"
values = [0.0]
[axes.phi]
unit = "deg"
values = [0.0, 10.0]
"#;

fn sweep_in(threads: usize, out: &Path) -> trim_sweep::GenerateReport {
    sweep_of(SWEEP, threads, out)
}

fn sweep_of(text: &str, threads: usize, out: &Path) -> trim_sweep::GenerateReport {
    let spec = SweepSpec::parse(text, "sweep.toml").unwrap();
    let ac = trim_solver::Aircraft::paper_fighter();
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| generate(&spec, &ac, out, &GenerateOptions::default()))
        .unwrap()
}

type Msg = (String, u32, u64, u64, Vec<u8>);

fn linear(bytes: &[u8]) -> Vec<Msg> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (
                m.channel.topic.clone(),
                m.sequence,
                m.log_time,
                m.publish_time,
                m.data.into_owned(),
            )
        })
        .collect()
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

#[test]
fn files_read_back_through_the_crate_with_indexes_and_crcs() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.mcap");
    let three = dir.path().join("three.mcap");
    let report = sweep_in(1, &one);
    sweep_in(3, &three);
    let bytes = std::fs::read(&one).unwrap();
    // The thread count does not show in the file.
    assert!(bytes == std::fs::read(&three).unwrap());

    let msgs = linear(&bytes);
    assert_eq!(msgs.len() as u64, report.messages);
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.clone().expect("statistics");
    assert!(
        summary.chunk_indexes.len() >= 3,
        "{} chunks",
        summary.chunk_indexes.len()
    );
    assert_eq!(stats.chunk_count as usize, summary.chunk_indexes.len());
    assert_eq!(stats.message_count, report.messages);
    assert_eq!(stats.message_start_time, msgs.first().unwrap().2);
    assert_eq!(stats.message_end_time, msgs.last().unwrap().2);
    assert_eq!(stats.metadata_count, 2);
    assert_eq!(stats.attachment_count, 1);

    // Sequence numbers count each channel's messages from 0, in log-time order.
    let mut next: BTreeMap<&str, u32> = BTreeMap::new();
    for (topic, seq, log, publish, _) in &msgs {
        let n = next.entry(topic).or_default();
        assert_eq!(seq, n, "{topic}");
        *n += 1;
        assert_eq!(log, publish);
    }
    for (id, ch) in &summary.channels {
        let n = next.get(ch.topic.as_str()).copied().unwrap_or(0) as u64;
        assert_eq!(
            stats.channel_message_counts.get(id).copied().unwrap_or(0),
            n
        );
    }
    // Only channels with messages are counted (as the crate writes it; doctor insists).
    assert!(stats.channel_message_counts.values().all(|&n| n > 0));

    // Every chunk index points at a chunk record with the same header, and every message
    // index entry at the message the linear read saw there.
    let mut by_time: BTreeMap<(String, u64), &Msg> = BTreeMap::new();
    for m in &msgs {
        by_time.insert((m.0.clone(), m.2), m);
    }
    let mut indexed = 0usize;
    for ci in &summary.chunk_indexes {
        let at = ci.chunk_start_offset as usize;
        assert_eq!(bytes[at], mcap::records::op::CHUNK);
        assert_eq!(u64_at(&bytes, at + 1) + 9, ci.chunk_length);
        assert_eq!(u64_at(&bytes, at + 9), ci.message_start_time);
        assert_eq!(u64_at(&bytes, at + 17), ci.message_end_time);
        assert_eq!(u64_at(&bytes, at + 25), ci.uncompressed_size);
        let data_at = ci.compressed_data_offset().unwrap() as usize;
        assert_eq!(
            data_at as u64 + ci.compressed_size,
            at as u64 + ci.chunk_length
        );
        let raw = zstd::bulk::decompress(
            &bytes[data_at..data_at + ci.compressed_size as usize],
            ci.uncompressed_size as usize,
        )
        .unwrap();
        assert_eq!(raw.len() as u64, ci.uncompressed_size);
        assert_eq!(crc32fast::hash(&raw), u32_at(&bytes, at + 33));
        let idx = summary.read_message_indexes(&bytes, ci).unwrap();
        for (ch, entries) in &idx {
            indexed += entries.len();
            assert!(entries.windows(2).all(|w| w[0].log_time <= w[1].log_time));
            // Spot checks through the crate's seek (it decompresses the chunk each time).
            let picks = [0, entries.len() / 2, entries.len() - 1];
            for &i in &picks {
                let e = &entries[i];
                let m = summary.seek_message(&bytes, ci, e).unwrap();
                assert_eq!(m.channel.topic, ch.topic);
                assert_eq!(m.log_time, e.log_time);
                let want = by_time[&(ch.topic.clone(), e.log_time)];
                assert_eq!((m.sequence, &*m.data), (want.1, &want.4[..]));
            }
            // And all of them by hand: a Message record of that channel at that offset.
            for e in entries {
                let o = e.offset as usize;
                assert_eq!(raw[o], mcap::records::op::MESSAGE);
                assert_eq!(u16::from_le_bytes([raw[o + 9], raw[o + 10]]), ch.id);
                assert_eq!(u64_at(&raw, o + 15), e.log_time);
            }
        }
    }
    assert_eq!(indexed, msgs.len());

    // The CRCs, recomputed from the spec: the data section's covers the file up to DataEnd,
    // the summary's runs from the summary start through the footer's summary offset field.
    let footer_at = bytes.len() - 8 - (1 + 8 + 8 + 8 + 4);
    assert_eq!(bytes[footer_at], mcap::records::op::FOOTER);
    let summary_start = u64_at(&bytes, footer_at + 9) as usize;
    let summary_crc = u32_at(&bytes, footer_at + 25);
    assert_eq!(
        crc32fast::hash(&bytes[summary_start..footer_at + 25]),
        summary_crc
    );
    let data_end_at = summary_start - (1 + 8 + 4);
    assert_eq!(bytes[data_end_at], mcap::records::op::DATA_END);
    assert_eq!(
        crc32fast::hash(&bytes[..data_end_at]),
        u32_at(&bytes, data_end_at + 9)
    );

    // Attachments and metadata through the crate's indexes, CRC checked by its reader.
    let att = &summary.attachment_indexes[0];
    let a = mcap::read::attachment(&bytes, att).unwrap();
    assert_eq!(a.name, "sweep.toml");
    assert_eq!(&*a.data, SWEEP.as_bytes());
    let names: Vec<_> = summary
        .metadata_indexes
        .iter()
        .map(|mi| mcap::read::metadata(&bytes, mi).unwrap().name)
        .collect();
    assert_eq!(names, ["trim-mcap", "trim-mcap.sweep"]);
}

/// The same records written by `mcap::Writer` give the same messages and the same
/// Statistics (but for the chunk count, which depends on where each writer cuts chunks),
/// for a sweep of several chunks and one with a channel that has no message.
#[test]
fn summary_equals_the_mcap_writers() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [("big", SWEEP), ("tiny", TINY)] {
        let ours = dir.path().join(format!("{name}.mcap"));
        sweep_of(text, 2, &ours);
        same_summary_as_the_crates(&std::fs::read(&ours).unwrap());
    }
}

fn same_summary_as_the_crates(bytes: &[u8]) {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();

    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .create(&mut out)
            .unwrap();
        for mi in &summary.metadata_indexes {
            w.write_metadata(&mcap::read::metadata(bytes, mi).unwrap())
                .unwrap();
        }
        for ai in &summary.attachment_indexes {
            w.attach(&mcap::read::attachment(bytes, ai).unwrap())
                .unwrap();
        }
        let mut ids = BTreeMap::new();
        let mut chans: Vec<_> = summary.channels.values().collect();
        chans.sort_by_key(|c| c.id);
        for c in chans {
            let s = c.schema.as_ref().unwrap();
            let sid = w
                .add_schema_with_id(s.id, &s.name, &s.encoding, &s.data)
                .unwrap();
            assert_eq!(sid, s.id);
            let id = w
                .add_channel_with_id(c.id, sid, &c.topic, &c.message_encoding, &c.metadata)
                .unwrap();
            ids.insert(c.id, id);
        }
        for m in mcap::MessageStream::new(bytes).unwrap() {
            let m = m.unwrap();
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ids[&m.channel.id],
                    sequence: m.sequence,
                    log_time: m.log_time,
                    publish_time: m.publish_time,
                },
                &m.data,
            )
            .unwrap();
        }
        w.finish().unwrap();
    }
    let theirs = out.into_inner();
    assert!(linear(bytes) == linear(&theirs));
    let their_summary = mcap::Summary::read(&theirs).unwrap().unwrap();
    let (mut a, mut b) = (
        summary.stats.clone().unwrap(),
        their_summary.stats.clone().unwrap(),
    );
    a.chunk_count = 0;
    b.chunk_count = 0;
    assert_eq!(a, b);
    let topics = |s: &mcap::Summary| -> Vec<(u16, String, BTreeMap<String, String>)> {
        let mut v: Vec<_> = s
            .channels
            .values()
            .map(|c| (c.id, c.topic.clone(), c.metadata.clone()))
            .collect();
        v.sort();
        v
    };
    assert_eq!(topics(&summary), topics(&their_summary));
}
