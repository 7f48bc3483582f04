//! `analyze --annotate OUT.mcap`: the input file with, beside each trim branch channel
//! `/…/branch_K`, a channel `/…/branch_K/analysis` holding the class and saturation of each
//! trim at the trim's own log time, so Foxglove's State Transitions and Plot panels show them.
//!
//! Bounded memory: while the analysis streams, each trim's annotation is appended to a spill
//! file per branch topic (in log-time order, as the batches arrive); afterwards the input's
//! messages and the spill files are merged by log time into the output, written to a
//! temporary name and renamed on success.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::analyze::{Derived, CLASSES};
use crate::limits::ACTUATORS;

/// The annotation channel of a branch topic.
pub fn analysis_topic(branch_topic: &str) -> String {
    format!("{branch_topic}/analysis")
}

/// Schema name of the annotation messages.
pub const ANALYSIS_SCHEMA_NAME: &str = "trim_mcap.Analysis";

/// One annotation: the trim's grid index and what the analysis says of it.
#[derive(Debug, Serialize)]
pub struct Annotation<'a> {
    /// Grid index of the trim (as in its branch message).
    pub grid_index: Option<i64>,
    /// `cruise`, `spin` or `other`.
    pub class: &'a str,
    /// The class as an integer (0 cruise, 1 spin, 2 other), for plots.
    pub class_code: u32,
    /// Load factor n.
    pub load_factor: f64,
    /// Climb angle, rad.
    pub climb_angle_rad: f64,
    /// Helix radius over v_c²/g (null for straight flight).
    pub helix_radius_ratio: Option<f64>,
    /// Any actuator past its limit (null without a limits file).
    pub any_saturated: Option<bool>,
    /// Per actuator, past its limit: thrust, aileron, elevator, rudder.
    pub saturated: Option<[bool; 4]>,
    /// The actuator with the smallest margin relative to its range.
    pub binding_actuator: Option<&'a str>,
    /// Outside the α/β envelope of the limits file.
    pub outside_envelope: Option<bool>,
}

/// The JSON Schema of [`Annotation`] (the subset Lichtblick accepts).
pub fn analysis_schema() -> serde_json::Value {
    let num = |d: &str| serde_json::json!({"type": "number", "description": d});
    let opt = |t: &str, d: &str| serde_json::json!({"type": [t, "null"], "description": d});
    serde_json::json!({
        "title": ANALYSIS_SCHEMA_NAME,
        "description": "trim-mcap analyze: class and saturation of one trim, at the trim's log time",
        "type": "object",
        "properties": {
            "grid_index": opt("integer", "grid index of the trim"),
            "class": {"type": "string", "enum": CLASSES, "description": "cruise, spin or other"},
            "class_code": {"type": "integer", "description": "0 cruise, 1 spin, 2 other"},
            "load_factor": num("load factor n"),
            "climb_angle_rad": num("climb angle, rad"),
            "helix_radius_ratio": opt("number", "helix radius over v_c^2/g; null for straight flight"),
            "any_saturated": opt("boolean", "any actuator past its limit; null without limits"),
            "saturated": {
                "type": ["array", "null"],
                "items": {"type": "boolean"},
                "minItems": 4,
                "maxItems": 4,
                "description": "past its limit: thrust, aileron, elevator, rudder"
            },
            "binding_actuator": opt("string", "the actuator nearest its limit, relative to its range"),
            "outside_envelope": opt("boolean", "outside the alpha/beta envelope")
        },
        "required": ["class", "class_code", "load_factor", "climb_angle_rad"]
    })
}

/// Spill files of annotations, one per branch topic, next to the output.
pub struct Spill {
    out: PathBuf,
    files: BTreeMap<String, (PathBuf, BufWriter<File>)>,
}

impl Spill {
    /// Spill files next to `out` (removed when this is dropped).
    pub fn new(out: &Path) -> Self {
        Self {
            out: out.to_path_buf(),
            files: BTreeMap::new(),
        }
    }

    /// Appends the annotations of one batch of a branch topic: real trims only.
    pub fn push(
        &mut self,
        topic: &str,
        log_times: &[i64],
        grid: &[Option<i64>],
        real: &[bool],
        d: &Derived,
    ) -> Result<(), String> {
        if !self.files.contains_key(topic) {
            let k = self.files.len();
            let name = self
                .out
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let p = self
                .out
                .with_file_name(format!(".{name}.spill-{}-{k}", std::process::id()));
            let f = File::create(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            self.files.insert(topic.to_string(), (p, BufWriter::new(f)));
        }
        let (p, w) = self.files.get_mut(topic).expect("just inserted");
        let io = |e: std::io::Error| format!("{}: {e}", p.display());
        let mut buf = Vec::with_capacity(512);
        for i in 0..log_times.len() {
            if !real[i] {
                continue;
            }
            let with = d.with_limits;
            let a = Annotation {
                grid_index: grid[i],
                class: CLASSES[d.class[i]],
                class_code: d.class[i] as u32,
                load_factor: d.load_factor[i],
                climb_angle_rad: d.climb_angle_rad[i],
                helix_radius_ratio: d.helix_radius_ratio[i]
                    .is_finite()
                    .then_some(d.helix_radius_ratio[i]),
                any_saturated: with.then(|| d.any_saturated[i]),
                saturated: with.then(|| [0, 1, 2, 3].map(|k| d.saturated[k][i])),
                binding_actuator: if with {
                    d.binding[i].map(|k| ACTUATORS[k])
                } else {
                    None
                },
                outside_envelope: with.then(|| d.outside_envelope[i]),
            };
            buf.clear();
            serde_json::to_writer(&mut buf, &a).expect("an annotation serialises");
            w.write_all(&(log_times[i] as u64).to_le_bytes())
                .and_then(|()| w.write_all(&(buf.len() as u32).to_le_bytes()))
                .and_then(|()| w.write_all(&buf))
                .map_err(io)?;
        }
        Ok(())
    }

    /// Merges `input`'s messages with the spilled annotations into `out` (temporary file,
    /// renamed on success). `extra_metadata` is added as a metadata record.
    pub fn write(
        mut self,
        input: &Path,
        extra_metadata: BTreeMap<String, String>,
    ) -> Result<u64, String> {
        for (_, w) in self.files.values_mut() {
            w.flush().map_err(|e| e.to_string())?;
        }
        let out = self.out.clone();
        let tmp = out.with_file_name(format!(
            ".{}.tmp-{}",
            out.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            std::process::id()
        ));
        let r = self.merge(input, &tmp, extra_metadata);
        match r {
            Ok(n) => {
                std::fs::rename(&tmp, &out).map_err(|e| format!("{}: {e}", out.display()))?;
                Ok(n)
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(e)
            }
        }
    }

    fn merge(
        &self,
        input: &Path,
        tmp: &Path,
        extra_metadata: BTreeMap<String, String>,
    ) -> Result<u64, String> {
        let inp = input.display().to_string();
        let f = File::open(input).map_err(|e| format!("{inp}: {e}"))?;
        #[allow(
            unsafe_code,
            reason = "read-only mapping of the input, as in the loader"
        )]
        // SAFETY: mapped read-only and never written through.
        let map = unsafe { memmap2::Mmap::map(&f) }.map_err(|e| format!("{inp}: {e}"))?;
        let bytes: &[u8] = &map;
        let summary = mcap::Summary::read(bytes).map_err(|e| format!("{inp}: {e}"))?;
        let tpath = tmp.display().to_string();
        let mc = |e: mcap::McapError| format!("{tpath}: {e}");
        let file = File::create(tmp).map_err(|e| format!("{tpath}: {e}"))?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .chunk_size(Some(4 << 20))
            .profile("")
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(mc)?;
        // The input's metadata and attachments, then ours.
        if let Some(s) = &summary {
            for idx in &s.metadata_indexes {
                let m = mcap::read::metadata(bytes, idx).map_err(|e| format!("{inp}: {e}"))?;
                w.write_metadata(&m).map_err(mc)?;
            }
            for idx in &s.attachment_indexes {
                let a = mcap::read::attachment(bytes, idx).map_err(|e| format!("{inp}: {e}"))?;
                w.attach(&a).map_err(mc)?;
            }
        }
        w.write_metadata(&mcap::records::Metadata {
            name: "trim-mcap.analysis".into(),
            metadata: extra_metadata,
        })
        .map_err(mc)?;
        let schema = serde_json::to_vec(&analysis_schema()).expect("schema JSON");
        let sid = w
            .add_schema(ANALYSIS_SCHEMA_NAME, "jsonschema", &schema)
            .map_err(mc)?;
        // One reader per spill file, each in log-time order.
        struct Src {
            channel: u16,
            seq: u32,
            r: BufReader<File>,
            next: Option<(u64, Vec<u8>)>,
        }
        let read_one = |r: &mut BufReader<File>| -> Result<Option<(u64, Vec<u8>)>, String> {
            let mut head = [0u8; 12];
            match r.read_exact(&mut head) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
                Err(e) => return Err(e.to_string()),
            }
            let t = u64::from_le_bytes(head[..8].try_into().expect("8 bytes"));
            let n = u32::from_le_bytes(head[8..].try_into().expect("4 bytes")) as usize;
            let mut data = vec![0u8; n];
            r.read_exact(&mut data).map_err(|e| e.to_string())?;
            Ok(Some((t, data)))
        };
        let mut ids: BTreeMap<u16, u16> = BTreeMap::new();
        let mut schema_ids: BTreeMap<u16, u16> = BTreeMap::new();
        // The input's channel in the output, added on first use.
        let mut register = |w: &mut mcap::Writer<BufWriter<File>>,
                            ch: &mcap::Channel<'_>|
         -> Result<u16, String> {
            if let Some(id) = ids.get(&ch.id) {
                return Ok(*id);
            }
            let sid = match &ch.schema {
                Some(s) => match schema_ids.get(&s.id) {
                    Some(x) => *x,
                    None => {
                        let x = w.add_schema(&s.name, &s.encoding, &s.data).map_err(mc)?;
                        schema_ids.insert(s.id, x);
                        x
                    }
                },
                None => 0,
            };
            let id = w
                .add_channel(sid, &ch.topic, &ch.message_encoding, &ch.metadata)
                .map_err(mc)?;
            ids.insert(ch.id, id);
            Ok(id)
        };
        // Every channel of the summary, those without messages included, in id order.
        if let Some(s) = &summary {
            let mut chans: Vec<_> = s.channels.values().collect();
            chans.sort_by_key(|c| c.id);
            for c in chans {
                register(&mut w, c)?;
            }
        }
        let mut srcs = Vec::new();
        for (topic, (p, _)) in &self.files {
            let channel = w
                .add_channel(sid, &analysis_topic(topic), "json", &BTreeMap::new())
                .map_err(mc)?;
            let mut r = BufReader::new(File::open(p).map_err(|e| e.to_string())?);
            let next = read_one(&mut r)?;
            srcs.push(Src {
                channel,
                seq: 0,
                r,
                next,
            });
        }
        let mut written = 0u64;
        // Emits every annotation earlier than `until` (all of them for None).
        let mut drain =
            |w: &mut mcap::Writer<BufWriter<File>>, until: Option<u64>| -> Result<u64, String> {
                let mut n = 0;
                loop {
                    let best = srcs
                        .iter()
                        .enumerate()
                        .filter_map(|(k, s)| s.next.as_ref().map(|(t, _)| (*t, k)))
                        .filter(|(t, _)| until.is_none_or(|u| *t < u))
                        .min();
                    let Some((t, k)) = best else { return Ok(n) };
                    let s = &mut srcs[k];
                    let (_, data) = s.next.take().expect("peeked");
                    w.write_to_known_channel(
                        &mcap::records::MessageHeader {
                            channel_id: s.channel,
                            sequence: s.seq,
                            log_time: t,
                            publish_time: t,
                        },
                        &data,
                    )
                    .map_err(|e| format!("{tpath}: {e}"))?;
                    s.seq = s.seq.wrapping_add(1);
                    n += 1;
                    s.next = read_one(&mut s.r)?;
                }
            };
        for m in mcap::MessageStream::new(bytes).map_err(|e| format!("{inp}: {e}"))? {
            let m = m.map_err(|e| format!("{inp}: {e}"))?;
            written += drain(&mut w, Some(m.log_time))?;
            let id = register(&mut w, &m.channel)?;
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: id,
                    sequence: m.sequence,
                    log_time: m.log_time,
                    publish_time: m.publish_time,
                },
                &m.data,
            )
            .map_err(mc)?;
            written += 1;
        }
        written += drain(&mut w, None)?;
        w.finish().map_err(mc)?;
        let mut inner = w.into_inner();
        inner.flush().map_err(|e| format!("{tpath}: {e}"))?;
        let f = inner
            .into_inner()
            .map_err(|e| format!("{tpath}: {}", e.into_error()))?;
        f.sync_all().map_err(|e| format!("{tpath}: {e}"))?;
        Ok(written)
    }
}

impl Drop for Spill {
    fn drop(&mut self) {
        for (p, _) in self.files.values() {
            let _ = std::fs::remove_file(p);
        }
    }
}
