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
//! Files are read linearly with chunk CRC validation on, in batches of rows, so memory is
//! bounded by the batch size whatever the file size. A file that ends early or has a corrupt
//! chunk yields every message before the damage; the damage is reported, not hidden.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use polars::prelude::*;
use rayon::prelude::*;
use serde_json::Value;

/// The polars type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColKind {
    /// Float64.
    F64,
    /// Int64.
    I64,
    /// Boolean.
    Bool,
    /// String.
    Str,
    /// String holding JSON text.
    Json,
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// One column: its name, where it is in a message, and its type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColSpec {
    /// Column name (flattening rule above).
    pub name: String,
    path: Vec<Seg>,
    /// Type.
    pub kind: ColKind,
}

/// Columns of a message type from its JSON Schema, in the schema's property order.
pub fn columns_from_schema(schema: &Value) -> Vec<ColSpec> {
    let mut out = Vec::new();
    walk(schema, "", &mut Vec::new(), &mut out);
    out
}

fn kind_of(t: Option<&str>) -> Option<ColKind> {
    match t {
        Some("number") => Some(ColKind::F64),
        Some("integer") => Some(ColKind::I64),
        Some("boolean") => Some(ColKind::Bool),
        Some("string") => Some(ColKind::Str),
        _ => None,
    }
}

fn walk(schema: &Value, prefix: &str, path: &mut Vec<Seg>, out: &mut Vec<ColSpec>) {
    let Some(props) = schema.get("properties").and_then(Value::as_object) else {
        return;
    };
    for (key, sub) in props {
        let name = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        path.push(Seg::Key(key.clone()));
        let t = sub.get("type").and_then(Value::as_str);
        match t {
            Some("object") => walk(sub, &name, path, out),
            Some("array") => {
                let item = sub
                    .get("items")
                    .and_then(|i| i.get("type"))
                    .and_then(Value::as_str);
                let (lo, hi) = (
                    sub.get("minItems").and_then(Value::as_u64),
                    sub.get("maxItems").and_then(Value::as_u64),
                );
                match (kind_of(item), lo, hi) {
                    (Some(k @ (ColKind::F64 | ColKind::I64)), Some(lo), Some(hi))
                        if lo == hi && hi <= 64 =>
                    {
                        for i in 0..hi as usize {
                            let mut p = path.clone();
                            p.push(Seg::Index(i));
                            out.push(ColSpec {
                                name: format!("{name}_{i}"),
                                path: p,
                                kind: k,
                            });
                        }
                    }
                    _ => out.push(ColSpec {
                        name,
                        path: path.clone(),
                        kind: ColKind::Json,
                    }),
                }
            }
            other => out.push(ColSpec {
                name,
                path: path.clone(),
                kind: kind_of(other).unwrap_or(ColKind::Json),
            }),
        }
        path.pop();
    }
}

fn set_last<T>(c: &mut [Option<T>], v: T) {
    if let Some(slot) = c.last_mut() {
        *slot = Some(v);
    }
}

/// A JSON scalar on its way into a column.
enum Jv<'a> {
    F(f64),
    I(i64),
    U(u64),
    B(bool),
    S(&'a str),
    Json(String),
}

/// The schema's columns as a tree of JSON paths, walked by a serde visitor straight into the
/// column vectors: no intermediate `serde_json::Value` per message.
#[derive(Debug, Clone)]
enum Node {
    /// A scalar column.
    Leaf(usize),
    /// A column of JSON text.
    Json(usize),
    /// An object: its known keys, in schema order.
    Obj(Vec<(String, Node)>),
    /// A fixed-length array: the column of each element.
    Arr(Vec<usize>),
}

fn tree(specs: &[ColSpec]) -> Node {
    let mut root = Node::Obj(Vec::new());
    for (col, spec) in specs.iter().enumerate() {
        let mut cur = &mut root;
        for (i, seg) in spec.path.iter().enumerate() {
            let last = i + 1 == spec.path.len();
            match seg {
                Seg::Key(k) => {
                    let Node::Obj(children) = cur else { break };
                    let pos = match children.iter().position(|(n, _)| n == k) {
                        Some(p) => p,
                        None => {
                            let leaf = if last {
                                if spec.kind == ColKind::Json {
                                    Node::Json(col)
                                } else {
                                    Node::Leaf(col)
                                }
                            } else if matches!(spec.path.get(i + 1), Some(Seg::Index(_))) {
                                Node::Arr(Vec::new())
                            } else {
                                Node::Obj(Vec::new())
                            };
                            children.push((k.clone(), leaf));
                            children.len() - 1
                        }
                    };
                    cur = &mut children[pos].1;
                }
                Seg::Index(j) => {
                    if let Node::Arr(cols) = cur {
                        if cols.len() <= *j {
                            cols.resize(*j + 1, usize::MAX);
                        }
                        cols[*j] = col;
                    }
                    break;
                }
            }
        }
    }
    root
}

struct Row<'c> {
    cols: &'c mut [ColData],
}

struct NodeSeed<'n, 'r, 'c> {
    node: &'n Node,
    row: &'r mut Row<'c>,
}

impl<'de> serde::de::DeserializeSeed<'de> for NodeSeed<'_, '_, '_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        match self.node {
            Node::Leaf(c) => d.deserialize_any(LeafVisitor {
                col: &mut self.row.cols[*c],
            }),
            Node::Json(c) => {
                let v = Value::deserialize(d)?;
                if !v.is_null() {
                    self.row.cols[*c].set(Jv::Json(v.to_string()));
                }
                Ok(())
            }
            Node::Obj(children) => d.deserialize_any(ObjVisitor {
                children,
                row: self.row,
            }),
            Node::Arr(cols) => d.deserialize_any(ArrVisitor {
                cols,
                row: self.row,
            }),
        }
    }
}

use serde::Deserialize as _;

struct LeafVisitor<'c> {
    col: &'c mut ColData,
}

impl<'de> serde::de::Visitor<'de> for LeafVisitor<'_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_f64<E>(self, v: f64) -> Result<(), E> {
        self.col.set(Jv::F(v));
        Ok(())
    }
    fn visit_i64<E>(self, v: i64) -> Result<(), E> {
        self.col.set(Jv::I(v));
        Ok(())
    }
    fn visit_u64<E>(self, v: u64) -> Result<(), E> {
        self.col.set(Jv::U(v));
        Ok(())
    }
    fn visit_bool<E>(self, v: bool) -> Result<(), E> {
        self.col.set(Jv::B(v));
        Ok(())
    }
    fn visit_str<E>(self, v: &str) -> Result<(), E> {
        self.col.set(Jv::S(v));
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_none<E>(self) -> Result<(), E> {
        Ok(())
    }
    // An object or array where the schema says scalar: stays null.
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<(), A::Error> {
        while m
            .next_entry::<serde::de::IgnoredAny, serde::de::IgnoredAny>()?
            .is_some()
        {}
        Ok(())
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<(), A::Error> {
        while s.next_element::<serde::de::IgnoredAny>()?.is_some() {}
        Ok(())
    }
}

struct ObjVisitor<'n, 'r, 'c> {
    children: &'n [(String, Node)],
    row: &'r mut Row<'c>,
}

impl<'de> serde::de::Visitor<'de> for ObjVisitor<'_, '_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<(), A::Error> {
        // Keys usually come in schema order: try the next expected one first.
        let mut next = 0usize;
        while let Some(Key(key)) = m.next_key::<Key<'de>>()? {
            let hit = if self.children.get(next).is_some_and(|(k, _)| *k == *key) {
                Some(next)
            } else {
                self.children.iter().position(|(k, _)| *k == *key)
            };
            match hit {
                Some(i) => {
                    next = i + 1;
                    m.next_value_seed(NodeSeed {
                        node: &self.children[i].1,
                        row: self.row,
                    })?;
                }
                None => {
                    m.next_value::<serde::de::IgnoredAny>()?;
                }
            }
        }
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
}

/// An object key, borrowed from the message when it has no escapes (serde's own `Cow<str>`
/// always allocates).
struct Key<'de>(std::borrow::Cow<'de, str>);

impl<'de> serde::Deserialize<'de> for Key<'de> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Key<'de>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an object key")
            }
            fn visit_borrowed_str<E>(self, v: &'de str) -> Result<Key<'de>, E> {
                Ok(Key(std::borrow::Cow::Borrowed(v)))
            }
            fn visit_str<E>(self, v: &str) -> Result<Key<'de>, E> {
                Ok(Key(std::borrow::Cow::Owned(v.to_string())))
            }
        }
        d.deserialize_str(V)
    }
}

struct ArrVisitor<'n, 'r, 'c> {
    cols: &'n [usize],
    row: &'r mut Row<'c>,
}

impl<'de> serde::de::Visitor<'de> for ArrVisitor<'_, '_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON array")
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<(), A::Error> {
        let mut i = 0;
        loop {
            match self.cols.get(i).copied().filter(|&c| c != usize::MAX) {
                Some(c) => {
                    if s.next_element_seed(NodeSeed {
                        node: &Node::Leaf(c),
                        row: self.row,
                    })?
                    .is_none()
                    {
                        break;
                    }
                }
                None => {
                    if s.next_element::<serde::de::IgnoredAny>()?.is_none() {
                        break;
                    }
                }
            }
            i += 1;
        }
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
}

enum ColData {
    F64(Vec<Option<f64>>),
    I64(Vec<Option<i64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

impl ColData {
    fn new(kind: ColKind, cap: usize) -> Self {
        match kind {
            ColKind::F64 => ColData::F64(Vec::with_capacity(cap)),
            ColKind::I64 => ColData::I64(Vec::with_capacity(cap)),
            ColKind::Bool => ColData::Bool(Vec::with_capacity(cap)),
            ColKind::Str | ColKind::Json => ColData::Str(Vec::with_capacity(cap)),
        }
    }

    fn push_null(&mut self) {
        match self {
            ColData::F64(c) => c.push(None),
            ColData::I64(c) => c.push(None),
            ColData::Bool(c) => c.push(None),
            ColData::Str(c) => c.push(None),
        }
    }

    /// Sets the current row's value (the last slot, pushed as null at the row's start).
    fn set(&mut self, v: Jv<'_>) {
        match (self, v) {
            (ColData::F64(c), Jv::F(x)) => set_last(c, x),
            (ColData::F64(c), Jv::I(x)) => set_last(c, x as f64),
            (ColData::F64(c), Jv::U(x)) => set_last(c, x as f64),
            (ColData::I64(c), Jv::I(x)) => set_last(c, x),
            (ColData::I64(c), Jv::U(x)) => {
                if let Ok(x) = i64::try_from(x) {
                    set_last(c, x)
                }
            }
            (ColData::Bool(c), Jv::B(x)) => set_last(c, x),
            (ColData::Str(c), Jv::S(x)) => set_last(c, x.to_string()),
            (ColData::Str(c), Jv::Json(x)) => set_last(c, x),
            // A value of another type than the schema says stays null.
            _ => {}
        }
    }

    fn into_column(self, name: &str) -> Column {
        let n: PlSmallStr = name.into();
        match self {
            ColData::F64(v) => Series::new(n, v).into(),
            ColData::I64(v) => Series::new(n, v).into(),
            ColData::Bool(v) => Series::new(n, v).into(),
            ColData::Str(v) => Series::new(n, v).into(),
        }
    }
}

/// Why loading failed outright (not a partial read: those are [`FileReport::lost`]).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A file could not be opened or is not MCAP at all.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A message did not parse as JSON.
    #[error("{path}: topic {topic}, log_time {log_time}: message is not JSON: {message}")]
    BadMessage {
        /// The file.
        path: String,
        /// The topic.
        topic: String,
        /// Its log time.
        log_time: u64,
        /// The parser's message.
        message: String,
    },
    /// polars refused a frame.
    #[error("building a frame: {0}")]
    Polars(#[from] PolarsError),
    /// The batch callback failed.
    #[error("{0}")]
    Sink(String),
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
    pub lost: Option<String>,
}

/// Options of a load.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Rows per batch handed to the callback (bounds memory).
    pub batch_rows: usize,
    /// Only these topics (all JSON topics when `None`).
    pub topics: Option<Vec<String>>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            batch_rows: 131_072,
            topics: None,
        }
    }
}

/// A batch of raw messages of one topic, handed from the reading thread to the parser.
struct Batch {
    topic: Arc<str>,
    specs: Arc<Vec<ColSpec>>,
    tree: Arc<Node>,
    raw: Vec<(u64, u32, Vec<u8>)>,
}

/// Expands arguments into MCAP files: a folder gives its `*.mcap` files (sorted), a path with
/// `*` is matched against its folder's entries, anything else is taken as a file.
pub fn expand_inputs(args: &[PathBuf]) -> Result<Vec<PathBuf>, LoadError> {
    let mut out = Vec::new();
    for a in args {
        let s = a.display().to_string();
        if a.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(a)
                .map_err(|e| LoadError::File {
                    path: s.clone(),
                    message: e.to_string(),
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                .collect();
            v.sort();
            if v.is_empty() {
                return Err(LoadError::File {
                    path: s,
                    message: "folder holds no .mcap files".into(),
                });
            }
            out.extend(v);
        } else if s.contains('*') && !a.exists() {
            let dir = a
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let pat = a
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| LoadError::File {
                    path: s.clone(),
                    message: e.to_string(),
                })?
                .filter_map(|e| e.ok())
                .filter(|e| glob_match(&pat, &e.file_name().to_string_lossy()))
                .map(|e| e.path())
                .collect();
            v.sort();
            if v.is_empty() {
                return Err(LoadError::File {
                    path: s,
                    message: "pattern matches no file".into(),
                });
            }
            out.extend(v);
        } else {
            out.push(a.clone());
        }
    }
    Ok(out)
}

fn glob_match(pat: &str, name: &str) -> bool {
    // `*` matches any run of characters; everything else literally.
    let parts: Vec<&str> = pat.split('*').collect();
    if parts.len() == 1 {
        return pat == name;
    }
    let mut rest = name;
    if !rest.starts_with(parts[0]) {
        return false;
    }
    rest = &rest[parts[0].len()..];
    for (i, p) in parts.iter().enumerate().skip(1) {
        if i == parts.len() - 1 {
            return rest.ends_with(p);
        }
        match rest.find(p) {
            Some(k) => rest = &rest[k + p.len()..],
            None => return false,
        }
    }
    true
}

/// Reads `files` in order and calls `sink(topic, frame)` for each batch of rows of each JSON
/// topic. Returns what was read from each file.
pub fn for_each_batch(
    files: &[PathBuf],
    opts: &LoadOptions,
    mut sink: impl FnMut(&str, DataFrame) -> Result<(), String>,
) -> Result<Vec<FileReport>, LoadError> {
    let mut reports = Vec::new();
    for f in files {
        let path = f.display().to_string();
        let file = std::fs::File::open(f).map_err(|e| LoadError::File {
            path: path.clone(),
            message: format!("cannot open: {e}"),
        })?;
        #[allow(
            unsafe_code,
            reason = "read-only mapping of the input; a concurrent truncation by another process is reported by the parser or faults, as with any mmap reader"
        )]
        // SAFETY: mapped read-only and never written through.
        let map = unsafe { memmap2::Mmap::map(&file) }.map_err(|e| LoadError::File {
            path: path.clone(),
            message: format!("cannot map: {e}"),
        })?;
        let buf: &[u8] = &map;
        if buf.len() < 8 || &buf[..8] != mcap::MAGIC {
            return Err(LoadError::File {
                path,
                message: "not an MCAP file (no magic at the start)".into(),
            });
        }
        let expected = mcap::Summary::read(buf)
            .ok()
            .flatten()
            .and_then(|s| s.stats)
            .map(|s| s.message_count);
        let stream = mcap::MessageStream::new_with_options(
            buf,
            mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs,
        )
        .map_err(|e| LoadError::File {
            path: path.clone(),
            message: e.to_string(),
        })?;
        let batch_rows = opts.batch_rows.max(1);
        let topics = opts.topics.clone();
        // Decompression and CRC checks run on their own thread while the batches already read
        // are parsed on the rayon pool; the bounded channel keeps at most two batches in
        // flight, so memory stays bounded.
        let report = std::thread::scope(|scope| -> Result<FileReport, LoadError> {
            let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(1);
            let path_r = path.clone();
            let reader = scope.spawn(move || {
                let mut report = FileReport {
                    path: path_r,
                    expected,
                    ..Default::default()
                };
                let mut pending: BTreeMap<u16, Batch> = BTreeMap::new();
                for m in stream {
                    let m = match m {
                        Ok(m) => m,
                        Err(e) => {
                            report.lost = Some(format!(
                                "stopped after {} messages: {e}",
                                report.messages + report.skipped
                            ));
                            break;
                        }
                    };
                    let ch = &m.channel;
                    if let Some(t) = &topics {
                        if !t.iter().any(|x| x == &ch.topic) {
                            continue;
                        }
                    }
                    let usable = ch.message_encoding == "json"
                        && ch
                            .schema
                            .as_ref()
                            .is_some_and(|s| s.encoding == "jsonschema");
                    if !usable {
                        report.skipped += 1;
                        continue;
                    }
                    let p = pending.entry(ch.id).or_insert_with(|| {
                        let schema: Value = ch
                            .schema
                            .as_ref()
                            .and_then(|s| serde_json::from_slice(&s.data).ok())
                            .unwrap_or(Value::Null);
                        let specs = columns_from_schema(&schema);
                        let tree = tree(&specs);
                        Batch {
                            topic: ch.topic.as_str().into(),
                            specs: Arc::new(specs),
                            tree: Arc::new(tree),
                            raw: Vec::new(),
                        }
                    });
                    p.raw.push((m.log_time, m.sequence, m.data.into_owned()));
                    report.messages += 1;
                    if p.raw.len() >= batch_rows {
                        let full = Batch {
                            topic: p.topic.clone(),
                            specs: p.specs.clone(),
                            tree: p.tree.clone(),
                            raw: std::mem::take(&mut p.raw),
                        };
                        if tx.send(full).is_err() {
                            return report;
                        }
                    }
                }
                for (_, p) in pending {
                    if !p.raw.is_empty() && tx.send(p).is_err() {
                        break;
                    }
                }
                report
            });
            for batch in rx {
                let df = build(&path, &batch)?;
                sink(&batch.topic, df).map_err(LoadError::Sink)?;
            }
            reader.join().map_err(|_| LoadError::File {
                path: path.clone(),
                message: "reader thread panicked".into(),
            })
        });
        let mut report = report?;
        if report.lost.is_none() {
            if let Some(exp) = report.expected {
                let read = report.messages + report.skipped;
                if opts.topics.is_none() && read != exp {
                    report.lost = Some(format!(
                        "the summary lists {exp} messages, {read} were read"
                    ));
                }
            }
        }
        reports.push(report);
    }
    Ok(reports)
}

/// Parses a batch of messages in parallel into a frame (one polars chunk per slice of rows).
fn build(path: &str, p: &Batch) -> Result<DataFrame, LoadError> {
    let specs = &p.specs;
    let frames: Vec<Result<DataFrame, LoadError>> = p
        .raw
        .par_chunks(8192)
        .map(|chunk| {
            let mut cols: Vec<ColData> = specs
                .iter()
                .map(|s| ColData::new(s.kind, chunk.len()))
                .collect();
            let mut times = Vec::with_capacity(chunk.len());
            let mut seqs = Vec::with_capacity(chunk.len());
            for (t, seq, data) in chunk {
                for c in cols.iter_mut() {
                    c.push_null();
                }
                let mut de = serde_json::Deserializer::from_slice(data);
                let mut row = Row { cols: &mut cols };
                serde::de::DeserializeSeed::deserialize(
                    NodeSeed {
                        node: &p.tree,
                        row: &mut row,
                    },
                    &mut de,
                )
                .and_then(|()| de.end())
                .map_err(|e| LoadError::BadMessage {
                    path: path.to_string(),
                    topic: p.topic.to_string(),
                    log_time: *t,
                    message: e.to_string(),
                })?;
                times.push(*t as i64);
                seqs.push(*seq as i64);
            }
            let n = chunk.len();
            let mut columns: Vec<Column> = Vec::with_capacity(specs.len() + 3);
            columns.push(Series::new("topic".into(), vec![p.topic.as_ref(); n]).into());
            columns.push(Series::new("log_time".into(), times).into());
            columns.push(Series::new("sequence".into(), seqs).into());
            for (c, s) in cols.into_iter().zip(specs.iter()) {
                columns.push(c.into_column(&s.name));
            }
            Ok(DataFrame::new(n, columns)?)
        })
        .collect();
    let mut out: Option<DataFrame> = None;
    for f in frames {
        let f = f?;
        match &mut out {
            Some(o) => {
                o.vstack_mut_owned(f)?;
            }
            None => out = Some(f),
        }
    }
    Ok(out.expect("a batch has at least one row"))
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
                f.vstack_mut_owned(df).map_err(|e| e.to_string())?;
            }
            None => {
                frames.insert(topic.to_string(), df);
            }
        }
        Ok(())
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
    fn globs_and_branch_topics() {
        assert!(glob_match("shard-*.mcap", "shard-3.mcap"));
        assert!(!glob_match("shard-*.mcap", "shard-3.mcap.tmp"));
        assert!(glob_match("*", "x"));
        assert_eq!(branch_of_topic("/trim/mach/branch_7"), Some(7));
        assert_eq!(branch_of_topic("/trim/points"), None);
    }
}
