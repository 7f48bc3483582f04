//! MCAP channels of JSON messages with a JSON Schema → polars frames, typed from the schema.
//!
//! Column rule (documented in README):
//! - `number` → Float64, `integer` → Int64, `boolean` → Boolean, `string` → String;
//! - a nested object's fields are flattened with `.`: `pose.position.x`;
//! - a fixed-length numeric array (`minItems == maxItems`, numeric `items`) becomes one column
//!   per element, suffixed `_0`, `_1`, ...: `e3` → `e3_0`, `e3_1`, `e3_2`;
//! - any other array, or a field without a usable type, becomes a String column holding the
//!   element's JSON text;
//! - every frame also has `topic` (String), `log_time` (Int64, ns) and `sequence` (Int64).
//!
//! Every message is validated against its channel's schema whatever columns a run keeps
//! (types, `required`, fixed lengths, `minimum`, `oneOf` constants: `validate.rs`); one that
//! breaks a rule is left out of the frames and counted as a schema violation.
//!
//! Files are read linearly. Chunks are decompressed in parallel, a group of about 16 MB at a
//! time, and each chunk's CRC is checked before any of its messages is used; messages are
//! parsed in parallel into frames of about `batch_rows` rows, so memory is bounded whatever
//! the file size. A file that ends early or has a corrupt chunk yields every message before
//! the damage; the damage is reported, not hidden.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use polars::prelude::*;

mod columns;
mod error;
mod fastjson;
#[cfg(test)]
mod fuzz_tests;
mod input;
mod options;
mod parse;
mod records;
mod report;
mod route;
mod serde_row;
mod validate;

pub use columns::{columns_from_schema, ColKind, ColSpec, Rules};
pub use error::{BatchError, LoadError};
pub use input::{Input, MAX_READ_BYTES};
pub use options::LoadOptions;
pub use records::{ChunkError, RecordError, MAX_CHUNK_BYTES};
pub use report::{FileReport, Loss, UnknownChannel, UnusableChannel};

use parse::parse_pending;
use route::{read_file, Pending};

/// Reads `files` in order and calls `sink(topic, frame)` for each batch of rows of each JSON
/// topic. Returns what was read from each file.
pub fn for_each_batch<E>(
    files: &[PathBuf],
    opts: &LoadOptions,
    mut sink: impl FnMut(&str, DataFrame) -> Result<(), E>,
) -> Result<Vec<FileReport>, BatchError<E>> {
    let mut reports = Vec::new();
    for f in files {
        let path = f.display().to_string();
        let map = input::Input::open(f).map_err(|source| LoadError::Open {
            path: path.clone(),
            action: "read",
            source,
        })?;
        let buf: &[u8] = &map;
        if buf.len() < 8 || &buf[..8] != mcap::MAGIC {
            return Err(LoadError::NotMcap { path }.into());
        }
        let expected = records::summary_message_count(buf);
        let mut report = FileReport {
            path: path.clone(),
            expected,
            ..Default::default()
        };
        let violations = std::sync::Mutex::new(parse::Violations::default());
        // Three stages, so that each overlaps the others: reading, decompressing and routing
        // on one thread (decompression fanned out to the rayon pool); parsing batches into
        // frames on another (fanned out too); the caller's sink on this one. One batch
        // waits between stages, which bounds the memory.
        std::thread::scope(|scope| -> Result<(), BatchError<E>> {
            use std::sync::mpsc::{channel, sync_channel};
            let (tx_pend, rx_pend) = sync_channel::<Pending>(1);
            let (tx_frame, rx_frame) = sync_channel::<(Arc<str>, DataFrame)>(1);
            let (tx_spare, rx_spare) = channel::<Vec<u8>>();
            let report = &mut report;
            let producer = scope.spawn(move || read_file(buf, opts, report, &tx_pend, &rx_spare));
            let path_p = &path;
            let violations = &violations;
            let parser = scope.spawn(move || -> Result<(), LoadError> {
                for p in rx_pend {
                    let mut out = |topic, df| tx_frame.send((topic, df)).is_ok();
                    if !parse_pending(path_p, &p, buf, violations, &mut out)? {
                        // The sink stopped.
                        return Ok(());
                    }
                    for b in p.bufs {
                        let _ = tx_spare.send(b);
                    }
                }
                Ok(())
            });
            let mut failed = None;
            for (topic, df) in rx_frame.iter() {
                if let Err(e) = sink(&topic, df) {
                    failed = Some(e);
                    break;
                }
            }
            // Dropping the receiver stops the parser, which stops the producer.
            drop(rx_frame);
            let panicked = |stage| LoadError::Panicked {
                path: path.clone(),
                stage,
            };
            let parsed = parser.join().map_err(|_| panicked("parser"))?;
            // The reader's only error is that the parser stopped, which follows a parser
            // error or a sink that stopped, both reported here.
            let _stopped = producer.join().map_err(|_| panicked("reader"))?;
            if let Some(e) = failed {
                return Err(BatchError::Sink(e));
            }
            parsed?;
            Ok(())
        })?;
        let v = violations.into_inner().unwrap_or_else(|e| e.into_inner());
        report.schema_violations = v.count;
        report.first_violation = v.first;
        if report.lost.is_none() {
            if let Some(exp) = report.expected {
                let read = report.messages + report.skipped;
                if opts.topics.is_none() && read != exp {
                    report.lost = Some(Loss::CountMismatch { listed: exp, read });
                }
            }
        }
        reports.push(report);
    }
    Ok(reports)
}

/// Every JSON topic of `files` as one frame per topic (materialised: for files that fit in
/// memory; [`for_each_batch`] streams).
pub fn load_frames(
    files: &[PathBuf],
    opts: &LoadOptions,
) -> Result<(BTreeMap<String, DataFrame>, Vec<FileReport>), LoadError> {
    let mut frames: BTreeMap<String, DataFrame> = BTreeMap::new();
    let reports = for_each_batch(files, opts, |topic, df| {
        match frames.get_mut(topic) {
            Some(f) => {
                f.vstack_mut_owned(df)?;
            }
            None => {
                frames.insert(topic.to_string(), df);
            }
        }
        Ok::<(), PolarsError>(())
    })
    .map_err(|e| match e {
        BatchError::Load(e) => e,
        BatchError::Sink(e) => LoadError::Polars(e),
    })?;
    Ok((frames, reports))
}

/// The branch number of a topic named `.../branch_K`.
pub fn branch_of_topic(topic: &str) -> Option<u32> {
    topic
        .rsplit_once("/branch_")
        .and_then(|(_, k)| k.parse().ok())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use std::path::Path;

    /// Files not written by trim-mcap: unchunked (every message a top-level record) and
    /// chunked without compression, with a nested object, a non-JSON channel (skipped) and
    /// batches smaller than the file.
    #[test]
    fn general_files_load() {
        let dir = std::env::temp_dir().join(format!("trim-loader-general-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let schema = serde_json::json!({
            "type": "object",
            "properties": {
                "x": {"type": "number"},
                "pose": {"type": "object", "properties": {"k": {"type": "integer"}}}
            }
        });
        for (name, chunked) in [("unchunked.mcap", false), ("plain-chunks.mcap", true)] {
            let path = dir.join(name);
            let mut w = mcap::WriteOptions::new()
                .use_chunks(chunked)
                .compression(None)
                .chunk_size(Some(200))
                .create(std::io::BufWriter::new(
                    std::fs::File::create(&path).unwrap(),
                ))
                .unwrap();
            let sid = w
                .add_schema("S", "jsonschema", &serde_json::to_vec(&schema).unwrap())
                .unwrap();
            let json = w.add_channel(sid, "/a", "json", &BTreeMap::new()).unwrap();
            let raw = w.add_channel(0, "/raw", "cdr", &BTreeMap::new()).unwrap();
            for i in 0..10u64 {
                let msg = format!(r#"{{"x":{}.5,"pose":{{"k":{i}}}}}"#, i);
                for (ch, data) in [(json, msg.as_bytes()), (raw, &b"\x00\x01"[..])] {
                    w.write_to_known_channel(
                        &mcap::records::MessageHeader {
                            channel_id: ch,
                            sequence: i as u32,
                            log_time: i * 10,
                            publish_time: i * 10,
                        },
                        data,
                    )
                    .unwrap();
                }
            }
            w.finish().unwrap();
            drop(w);
            let opts = LoadOptions {
                batch_rows: 3,
                ..Default::default()
            };
            let (frames, reports) = load_frames(std::slice::from_ref(&path), &opts).unwrap();
            assert_eq!(reports[0].lost, None, "{name}");
            assert_eq!(
                (reports[0].messages, reports[0].skipped),
                (10, 10),
                "{name}"
            );
            let df = &frames["/a"];
            assert_eq!(df.height(), 10, "{name}");
            let x: Vec<f64> = df
                .column("x")
                .unwrap()
                .f64()
                .unwrap()
                .into_no_null_iter()
                .collect();
            assert_eq!(
                x,
                (0..10).map(|i| i as f64 + 0.5).collect::<Vec<_>>(),
                "{name}"
            );
            let k: Vec<i64> = df
                .column("pose.k")
                .unwrap()
                .i64()
                .unwrap()
                .into_no_null_iter()
                .collect();
            assert_eq!(k, (0..10).collect::<Vec<_>>(), "{name}");
            let t: Vec<i64> = df
                .column("log_time")
                .unwrap()
                .i64()
                .unwrap()
                .into_no_null_iter()
                .collect();
            assert_eq!(t, (0..10).map(|i| i * 10).collect::<Vec<_>>(), "{name}");
            assert!(!frames.contains_key("/raw"));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// An unchunked file written by the `mcap` crate, with `patch` applied to its bytes
    /// (messages are then top-level records, so their fields can be edited in place).
    fn unchunked(dir: &Path, schema: &[u8], patch: impl Fn(&mut Vec<u8>)) -> PathBuf {
        let path = dir.join("f.mcap");
        let mut w = mcap::WriteOptions::new()
            .use_chunks(false)
            .create(std::io::BufWriter::new(
                std::fs::File::create(&path).unwrap(),
            ))
            .unwrap();
        let sid = w.add_schema("S", "jsonschema", schema).unwrap();
        let ch = w.add_channel(sid, "/a", "json", &BTreeMap::new()).unwrap();
        for i in 0..3u64 {
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: i,
                    publish_time: i,
                },
                br#"{"x":1.0}"#,
            )
            .unwrap();
        }
        w.finish().unwrap();
        drop(w);
        let mut b = std::fs::read(&path).unwrap();
        patch(&mut b);
        std::fs::write(&path, b).unwrap();
        path
    }

    /// A JSON channel whose schema is not JSON is said in the report, not turned into an
    /// empty frame.
    #[test]
    fn a_schema_that_does_not_parse_is_reported() {
        let dir = tempfile::tempdir().unwrap();
        let path = unchunked(dir.path(), b"{not json", |_| {});
        let (frames, reports) = load_frames(&[path], &Default::default()).unwrap();
        assert!(frames.is_empty());
        let u = &reports[0].unusable_channels;
        assert_eq!(u.len(), 1, "{u:?}");
        assert_eq!(u[0].topic, "/a");
        assert!(u[0].reason.contains("does not parse"), "{}", u[0].reason);
        assert_eq!(reports[0].skipped, 3);
    }

    /// A message naming a channel the file never defined is a loss with its channel id, not
    /// a panic; what came before it is read.
    #[test]
    fn a_message_on_an_undefined_channel_is_a_loss() {
        let dir = tempfile::tempdir().unwrap();
        let schema = br#"{"type":"object","properties":{"x":{"type":"number"}}}"#;
        // The second Message record's channel id set to 99.
        let path = unchunked(dir.path(), schema, |b| {
            let mut pos = 8;
            let mut seen = 0;
            while pos + 9 <= b.len() {
                let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
                if b[pos] == mcap::records::op::MESSAGE {
                    seen += 1;
                    if seen == 2 {
                        b[pos + 9..pos + 11].copy_from_slice(&99u16.to_le_bytes());
                        return;
                    }
                }
                pos += 9 + len;
            }
            panic!("no second message");
        });
        let (frames, reports) = load_frames(&[path], &Default::default()).unwrap();
        match &reports[0].lost {
            Some(Loss::Message {
                chunk: None,
                error: UnknownChannel::Channel { channel_id: 99 },
                at,
            }) => assert!(*at > 8),
            other => panic!("{other:?}"),
        }
        assert_eq!(frames["/a"].height(), 1);
        // A channel naming a schema that was never written: a loss too.
        let path = unchunked(dir.path(), schema, |b| {
            let mut pos = 8;
            while pos + 9 <= b.len() {
                let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
                if b[pos] == mcap::records::op::CHANNEL {
                    b[pos + 11..pos + 13].copy_from_slice(&7u16.to_le_bytes());
                    return;
                }
                pos += 9 + len;
            }
        });
        let (_, reports) = load_frames(&[path], &Default::default()).unwrap();
        assert!(
            matches!(
                reports[0].lost,
                Some(Loss::Message {
                    error: UnknownChannel::Schema { schema_id: 7, .. },
                    ..
                })
            ),
            "{:?}",
            reports[0].lost
        );
    }

    #[test]
    fn flattening_rule() {
        let s = json!({"type": "object", "properties": {
            "a": {"type": "number"},
            "pose": {"type": "object", "properties": {"position": {"type": "object", "properties": {"x": {"type": "number"}}}}},
            "e3": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
            "codes": {"type": "array", "items": {"type": "integer"}},
            "ok": {"type": "boolean"},
            "n": {"type": "integer"},
            "s": {"type": "string"},
        }});
        let names: Vec<(String, ColKind)> = columns_from_schema(&s)
            .into_iter()
            .map(|c| (c.name, c.kind))
            .collect();
        assert_eq!(
            names,
            vec![
                ("a".into(), ColKind::F64),
                ("pose.position.x".into(), ColKind::F64),
                ("e3_0".into(), ColKind::F64),
                ("e3_1".into(), ColKind::F64),
                ("e3_2".into(), ColKind::F64),
                ("codes".into(), ColKind::Json),
                ("ok".into(), ColKind::Bool),
                ("n".into(), ColKind::I64),
                ("s".into(), ColKind::Str),
            ]
        );
    }

    #[test]
    fn branch_topics() {
        assert_eq!(branch_of_topic("/trim/mach/branch_7"), Some(7));
        assert_eq!(branch_of_topic("/trim/points"), None);
    }
}
