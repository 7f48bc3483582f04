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
//! Files are read linearly. Chunks are decompressed in parallel, a group of about 16 MB at a
//! time, and each chunk's CRC is checked before any of its messages is used; messages are
//! parsed in parallel into frames of about `batch_rows` rows, so memory is bounded whatever
//! the file size. A file that ends early or has a corrupt chunk yields every message before
//! the damage; the damage is reported, not hidden.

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
    /// Left out by [`LoadOptions::columns`]: scanned past, not converted, no column.
    Skip,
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
pub(crate) enum Jv<'a> {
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
pub(crate) enum Node {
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

/// The child named `key`: keys usually come in schema order, so the one after the previous
/// match (`next`) is tried first. Shared by the serde path and the fast reader.
#[inline]
pub(crate) fn find_key(children: &[(String, Node)], next: usize, key: &[u8]) -> Option<usize> {
    if children.get(next).is_some_and(|(k, _)| k.as_bytes() == key) {
        Some(next)
    } else {
        children.iter().position(|(k, _)| k.as_bytes() == key)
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
        let mut next = 0usize;
        while let Some(Key(key)) = m.next_key::<Key<'de>>()? {
            match find_key(self.children, next, key.as_bytes()) {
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

#[derive(Debug, PartialEq)]
pub(crate) enum ColData {
    F64(Vec<Option<f64>>),
    I64(Vec<Option<i64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
    /// A column left out: values are scanned past.
    Skip,
}

impl ColData {
    fn new(kind: ColKind, cap: usize) -> Self {
        match kind {
            ColKind::F64 => ColData::F64(Vec::with_capacity(cap)),
            ColKind::I64 => ColData::I64(Vec::with_capacity(cap)),
            ColKind::Bool => ColData::Bool(Vec::with_capacity(cap)),
            ColKind::Str | ColKind::Json => ColData::Str(Vec::with_capacity(cap)),
            ColKind::Skip => ColData::Skip,
        }
    }

    fn push_null(&mut self) {
        match self {
            ColData::F64(c) => c.push(None),
            ColData::I64(c) => c.push(None),
            ColData::Bool(c) => c.push(None),
            ColData::Str(c) => c.push(None),
            ColData::Skip => {}
        }
    }

    /// Back to null, for the current row.
    fn clear_last(&mut self) {
        match self {
            ColData::F64(c) => c.last_mut().map(|x| *x = None),
            ColData::I64(c) => c.last_mut().map(|x| *x = None),
            ColData::Bool(c) => c.last_mut().map(|x| *x = None),
            ColData::Str(c) => c.last_mut().map(|x| *x = None),
            ColData::Skip => None,
        };
    }

    /// Sets the current row's value (the last slot, pushed as null at the row's start).
    pub(crate) fn set(&mut self, v: Jv<'_>) {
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
            ColData::Skip => unreachable!("skipped columns are not built"),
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

/// A channel as the loader sees it: its topic and, for JSON + JSON Schema channels, the
/// columns its messages become.
struct Chan {
    topic: Arc<str>,
    /// `None`: not JSON with a JSON Schema; its messages are counted as skipped.
    cols: Option<(Arc<Vec<ColSpec>>, Arc<Node>)>,
}

/// Where a message's bytes are: in the mapped file (a message outside any chunk) or in one of
/// the batch's decompressed chunks.
#[derive(Clone, Copy)]
struct MsgRef {
    log_time: u64,
    sequence: u32,
    /// Index into the batch's chunk buffers; `usize::MAX` for the mapped file.
    buf: usize,
    start: usize,
    end: usize,
}

/// Messages routed per channel, with the decompressed chunks they point into.
#[derive(Default)]
struct Pending {
    bufs: Vec<Vec<u8>>,
    /// Buffers of flushed chunks, reused for the next ones (fresh pages cost a page fault each).
    spare: Vec<Vec<u8>>,
    by_channel: BTreeMap<u16, (Arc<Chan>, Vec<MsgRef>)>,
    rows: usize,
}

impl Pending {
    /// The spare buffer that fits `size` most closely: chunks differ in size (a writer may
    /// cut a short one now and then), and a large buffer reused for a small chunk would keep
    /// its pages resident for nothing.
    fn take_spare(&mut self, size: u64) -> Vec<u8> {
        let size = size as usize;
        let fits = |b: &Vec<u8>| b.capacity() >= size;
        let best = self
            .spare
            .iter()
            .enumerate()
            .filter(|(_, b)| fits(b))
            .min_by_key(|(_, b)| b.capacity())
            .or_else(|| {
                self.spare
                    .iter()
                    .enumerate()
                    .max_by_key(|(_, b)| b.capacity())
            })
            .map(|(i, _)| i);
        best.map(|i| self.spare.swap_remove(i)).unwrap_or_default()
    }
}

/// A chunk as found in the file: header and compressed bytes (borrowed from the mapping).
struct RawChunk<'a> {
    offset: usize,
    header: mcap::records::ChunkHeader,
    data: std::borrow::Cow<'a, [u8]>,
}

/// Chunks decompressed in parallel per group; a group is about this many bytes uncompressed.
const GROUP_BYTES: u64 = 16 << 20;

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
        let mut report = FileReport {
            path: path.clone(),
            expected,
            ..Default::default()
        };
        // Three stages, so that each overlaps the others: reading, decompressing and routing
        // on one thread (decompression fanned out to the rayon pool); parsing batches into
        // frames on another (fanned out too); the caller's sink on this one. One batch
        // waits between stages, which bounds the memory.
        std::thread::scope(|scope| -> Result<(), LoadError> {
            use std::sync::mpsc::{channel, sync_channel};
            let (tx_pend, rx_pend) = sync_channel::<Pending>(1);
            let (tx_frame, rx_frame) = sync_channel::<(Arc<str>, DataFrame)>(1);
            let (tx_spare, rx_spare) = channel::<Vec<u8>>();
            let report = &mut report;
            let producer = scope.spawn(move || read_file(buf, opts, report, &tx_pend, &rx_spare));
            let path_p = &path;
            let parser = scope.spawn(move || -> Result<(), LoadError> {
                for p in rx_pend {
                    let mut out = |topic, df| tx_frame.send((topic, df)).is_ok();
                    if !parse_pending(path_p, &p, buf, &mut out)? {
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
            let panicked = |what: &str| LoadError::File {
                path: path.clone(),
                message: format!("{what} thread panicked"),
            };
            let parsed = parser.join().map_err(|_| panicked("parser"))?;
            let produced = producer.join().map_err(|_| panicked("reader"))?;
            if let Some(e) = failed {
                return Err(LoadError::Sink(e));
            }
            parsed?;
            match produced {
                // "The parser stopped" only follows a parser error, reported above.
                Err(LoadError::Sink(_)) => Ok(()),
                other => other,
            }
        })?;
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

/// Reads one mapped file: top-level records in order on this thread; chunks decompressed and
/// CRC-checked in parallel a group at a time, *before* any of their messages is used (the
/// mcap crate's `MessageStream` checks a chunk's CRC only after yielding its messages);
/// messages parsed in parallel into frames once `batch_rows` of them are pending.
fn read_file(
    buf: &[u8],
    opts: &LoadOptions,
    report: &mut FileReport,
    parse: &std::sync::mpsc::SyncSender<Pending>,
    spare: &std::sync::mpsc::Receiver<Vec<u8>>,
) -> Result<(), LoadError> {
    let send = |pending: &mut Pending| -> Result<(), LoadError> {
        let full = Pending {
            bufs: std::mem::take(&mut pending.bufs),
            spare: Vec::new(),
            by_channel: std::mem::take(&mut pending.by_channel),
            rows: std::mem::take(&mut pending.rows),
        };
        parse
            .send(full)
            .map_err(|_| LoadError::Sink("the parser stopped".into()))?;
        // Buffers of parsed batches come back for the next chunks.
        pending.spare.extend(spare.try_iter());
        Ok(())
    };
    // The magic was checked by the caller; records follow it.
    let reader = Records { buf, pos: 8 };
    let mut schemas: BTreeMap<u16, (String, Vec<u8>)> = BTreeMap::new();
    let mut channels: BTreeMap<u16, Arc<Chan>> = BTreeMap::new();
    let mut pending = Pending::default();
    let mut group: Vec<RawChunk<'_>> = Vec::new();
    let mut group_bytes = 0u64;
    let base = buf.as_ptr() as usize;
    let batch_rows = opts.batch_rows.max(1);
    let mut stopped = false;
    let mut last_end = 8usize;
    for rec in reader {
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                // Chunks already found but not yet decompressed are still read below.
                report.lost = Some(format!("the file is damaged after byte {}: {e}", last_end));
                break;
            }
        };
        use mcap::records::Record;
        match rec {
            Record::Chunk { header, data } => {
                let offset = match &data {
                    std::borrow::Cow::Borrowed(d) => d.as_ptr() as usize - base,
                    std::borrow::Cow::Owned(_) => 0,
                };
                last_end = offset + data.len();
                group_bytes += header.uncompressed_size;
                group.push(RawChunk {
                    offset,
                    header,
                    data,
                });
                if group_bytes >= GROUP_BYTES {
                    stopped = !take_group(
                        &mut group,
                        &mut schemas,
                        &mut channels,
                        &mut pending,
                        opts,
                        report,
                    );
                    group_bytes = 0;
                    if pending.rows >= batch_rows || stopped {
                        send(&mut pending)?;
                    }
                    if stopped {
                        break;
                    }
                }
            }
            other @ (Record::Schema { .. } | Record::Channel(_) | Record::Message { .. }) => {
                // Records outside chunks: schemas, channels and (in unchunked files) messages.
                // The chunks before them come first, in file order.
                if !group.is_empty() {
                    group_bytes = 0;
                    if !take_group(
                        &mut group,
                        &mut schemas,
                        &mut channels,
                        &mut pending,
                        opts,
                        report,
                    ) {
                        stopped = true;
                        break;
                    }
                }
                if let Err(e) = route(
                    other,
                    usize::MAX,
                    base,
                    &mut schemas,
                    &mut channels,
                    &mut pending,
                    opts,
                    report,
                ) {
                    report.lost = Some(e);
                    stopped = true;
                    break;
                }
                // An unchunked file is all top-level messages: batch them too.
                if pending.rows >= batch_rows {
                    send(&mut pending)?;
                }
            }
            // Message indexes, the summary section, attachments, metadata: not needed here.
            _ => {}
        }
    }
    if !stopped && !group.is_empty() {
        // A damaged tail (report.lost already set) still leaves these chunks intact.
        let lost = report.lost.take();
        take_group(
            &mut group,
            &mut schemas,
            &mut channels,
            &mut pending,
            opts,
            report,
        );
        report.lost = report.lost.take().or(lost);
    }
    if pending.rows > 0 {
        send(&mut pending)?;
    }
    Ok(())
}

/// MCAP records (opcode, u64 length, body) of a buffer, parsed in place: the mcap crate's
/// `LinearReader` copies every record, chunks included, into its own buffer first. Ends at the
/// data end record (the summary section repeats what the data section had) or at the end of
/// the buffer.
struct Records<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Iterator for Records<'a> {
    type Item = Result<mcap::records::Record<'a>, String>;

    fn next(&mut self) -> Option<Self::Item> {
        let rest = &self.buf[self.pos.min(self.buf.len())..];
        if rest.is_empty() {
            return None;
        }
        if rest.len() < 9 {
            self.pos = self.buf.len();
            return Some(Err(format!("a record header cut off at byte {}", self.pos)));
        }
        let op = rest[0];
        let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
        if len > (rest.len() - 9) as u64 {
            let at = self.pos;
            self.pos = self.buf.len();
            return Some(Err(format!(
                "a record of {len} bytes at byte {at} runs past the end ({} bytes left)",
                rest.len() - 9
            )));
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
                data: std::borrow::Cow::Borrowed(&body[22..]),
            }));
        }
        // Only chunks, schemas and channels are used: the rest (message indexes above all,
        // which the crate would parse into vectors) is passed on unparsed.
        use mcap::records::op;
        if !matches!(op, op::CHUNK | op::SCHEMA | op::CHANNEL | op::MESSAGE) {
            return Some(Ok(mcap::records::Record::Unknown {
                opcode: op,
                data: std::borrow::Cow::Borrowed(body),
            }));
        }
        Some(
            mcap::parse_record(op, body)
                .map_err(|e| format!("record at byte {}: {e}", self.pos - 9 - len as usize)),
        )
    }
}

/// Decompresses and CRC-checks a group of chunks in parallel, then routes their records in
/// file order. Returns false (with `report.lost` set) at the first chunk that cannot be
/// trusted; the chunks before it are kept.
fn take_group(
    group: &mut Vec<RawChunk<'_>>,
    schemas: &mut BTreeMap<u16, (String, Vec<u8>)>,
    channels: &mut BTreeMap<u16, Arc<Chan>>,
    pending: &mut Pending,
    opts: &LoadOptions,
    report: &mut FileReport,
) -> bool {
    // Per chunk: its buffer, and its records or why it cannot be trusted.
    type Split = (Vec<u8>, Result<Vec<Item>, String>);
    let mut out: Vec<Split> = group
        .iter()
        .map(|c| {
            (
                pending.take_spare(c.header.uncompressed_size),
                Ok(Vec::new()),
            )
        })
        .collect();
    out.par_iter_mut()
        .zip(group.par_iter())
        .for_each(|((buf, r), c)| *r = decompress(c, buf).and_then(|()| split(buf)));
    let chunks = std::mem::take(group);
    for (c, (data, items)) in chunks.iter().zip(out) {
        let items = match items {
            Ok(items) => items,
            Err(e) => {
                report.lost = Some(format!(
                    "stopped after {} messages: chunk at byte {}: {e}",
                    report.messages + report.skipped,
                    c.offset
                ));
                return false;
            }
        };
        let idx = pending.bufs.len();
        for item in items {
            let r = match item {
                Item::Record(r) => route(*r, idx, 0, schemas, channels, pending, opts, report),
                Item::Message(m) => route_message(m, idx, channels, pending, opts, report),
            };
            if let Err(e) = r {
                report.lost = Some(format!("chunk at byte {}: {e}", c.offset));
                return false;
            }
        }
        pending.bufs.push(data);
    }
    true
}

/// One record of a decompressed chunk: a message located in the chunk's buffer, or any
/// other record (schemas, channels), owned.
enum Item {
    Message(ChunkMessage),
    // Boxed: a `Record` is several times the size of a message's entry, and chunks hold
    // thousands of messages to one channel record.
    Record(Box<mcap::records::Record<'static>>),
}

/// A message located in a buffer (a chunk's, or the mapped file for top-level messages).
struct ChunkMessage {
    channel_id: u16,
    log_time: u64,
    sequence: u32,
    start: usize,
    end: usize,
}

/// A decompressed chunk's records, on a worker thread: the per-message work that does not
/// need the channel table.
fn split(data: &[u8]) -> Result<Vec<Item>, String> {
    let base = data.as_ptr() as usize;
    // About one entry per 400 bytes of our sweeps' chunks; more just grows the vector.
    let mut items = Vec::with_capacity(data.len() / 400);
    let mut records = Records { buf: data, pos: 0 };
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
                items.push(Item::Record(Box::new(r.into_owned())));
            }
            _ => {}
        }
    }
    Ok(items)
}

/// Queues a message under its channel (`buf`: the buffer it is in, as in [`MsgRef`]).
fn route_message(
    m: ChunkMessage,
    buf: usize,
    channels: &BTreeMap<u16, Arc<Chan>>,
    pending: &mut Pending,
    opts: &LoadOptions,
    report: &mut FileReport,
) -> Result<(), String> {
    let Some(ch) = channels.get(&m.channel_id) else {
        return Err(format!(
            "a message on channel {} before that channel's record",
            m.channel_id
        ));
    };
    if let Some(t) = &opts.topics {
        if !t.iter().any(|x| **x == *ch.topic) {
            return Ok(());
        }
    }
    if ch.cols.is_none() {
        report.skipped += 1;
        return Ok(());
    }
    pending
        .by_channel
        .entry(m.channel_id)
        .or_insert_with(|| (ch.clone(), Vec::new()))
        .1
        .push(MsgRef {
            log_time: m.log_time,
            sequence: m.sequence,
            buf,
            start: m.start,
            end: m.end,
        });
    pending.rows += 1;
    report.messages += 1;
    Ok(())
}

/// A chunk's records, decompressed into `data`, with its CRC checked when it has one.
fn decompress(c: &RawChunk<'_>, data: &mut Vec<u8>) -> Result<(), String> {
    let size = c.header.uncompressed_size;
    // A corrupt header must not make us allocate without bound: MCAP chunks are megabytes.
    if size > (1 << 32) {
        return Err(format!("implausible uncompressed size {size}"));
    }
    data.clear();
    match c.header.compression.as_str() {
        "" => data.extend_from_slice(&c.data),
        "zstd" => {
            data.reserve(size as usize);
            zstd::bulk::Decompressor::new()
                .and_then(|mut d| d.decompress_to_buffer(&c.data[..], data))
                .map_err(|e| format!("zstd: {e}"))?;
        }
        other => return Err(format!("unsupported chunk compression {other:?}")),
    }
    if data.len() as u64 != size {
        return Err(format!(
            "decompressed to {} bytes, the header says {size}",
            data.len()
        ));
    }
    let crc = c.header.uncompressed_crc;
    if crc != 0 {
        let got = crc32fast::hash(data);
        if got != crc {
            return Err(format!("CRC mismatch (header {crc:08x}, data {got:08x})"));
        }
    }
    Ok(())
}

/// Registers a schema or channel, or queues a message under its channel. `base` is the start
/// of the buffer the record's slices borrow from (`buf` = its index, `usize::MAX`: the file).
#[allow(
    clippy::too_many_arguments,
    reason = "the loader's state, passed apart so the borrows stay separate"
)]
fn route(
    rec: mcap::records::Record<'_>,
    buf: usize,
    base: usize,
    schemas: &mut BTreeMap<u16, (String, Vec<u8>)>,
    channels: &mut BTreeMap<u16, Arc<Chan>>,
    pending: &mut Pending,
    opts: &LoadOptions,
    report: &mut FileReport,
) -> Result<(), String> {
    use mcap::records::Record;
    match rec {
        Record::Schema { header, data } => {
            schemas
                .entry(header.id)
                .or_insert_with(|| (header.encoding, data.into_owned()));
        }
        Record::Channel(ch) => {
            if channels.contains_key(&ch.id) {
                return Ok(());
            }
            let schema = schemas.get(&ch.schema_id);
            let usable =
                ch.message_encoding == "json" && schema.is_some_and(|(enc, _)| enc == "jsonschema");
            let cols = usable.then(|| {
                let value: Value = schema
                    .and_then(|(_, d)| serde_json::from_slice(d).ok())
                    .unwrap_or(Value::Null);
                let mut specs = columns_from_schema(&value);
                if let Some(keep) = &opts.columns {
                    // Left in the tree (so keys still match in schema order) but not read.
                    for s in specs.iter_mut().filter(|s| !keep.contains(&s.name)) {
                        s.kind = ColKind::Skip;
                    }
                }
                let tree = tree(&specs);
                (Arc::new(specs), Arc::new(tree))
            });
            channels.insert(
                ch.id,
                Arc::new(Chan {
                    topic: ch.topic.as_str().into(),
                    cols,
                }),
            );
        }
        Record::Message { header, data } => {
            let start = data.as_ptr() as usize - base;
            let m = ChunkMessage {
                channel_id: header.channel_id,
                log_time: header.log_time,
                sequence: header.sequence,
                start,
                end: start + data.len(),
            };
            return route_message(m, buf, channels, pending, opts, report);
        }
        _ => {}
    }
    Ok(())
}

/// Parses a batch of pending messages into one frame per channel, handed to `out`.
fn parse_pending(
    path: &str,
    p: &Pending,
    file: &[u8],
    out: &mut impl FnMut(Arc<str>, DataFrame) -> bool,
) -> Result<bool, LoadError> {
    let bytes = |m: &MsgRef| -> &[u8] {
        let b: &[u8] = if m.buf == usize::MAX {
            file
        } else {
            &p.bufs[m.buf]
        };
        &b[m.start..m.end]
    };
    // Every channel's rows in slices, all slices of the batch on the pool at once: a batch
    // splits over a few channels of a few thousand rows each, and one channel at a time
    // would leave cores idle.
    let channels: Vec<_> = p.by_channel.values().collect();
    let slices: Vec<(usize, &[MsgRef])> = channels
        .iter()
        .enumerate()
        .flat_map(|(ci, (_, msgs))| msgs.chunks(PARSE_SLICE_ROWS).map(move |s| (ci, s)))
        .collect();
    let parts: Vec<Result<DataFrame, LoadError>> = slices
        .par_iter()
        .map(|&(ci, msgs)| {
            let ch = &channels[ci].0;
            let (specs, tree) = ch.cols.as_ref().expect("only JSON channels are queued");
            build(path, &ch.topic, specs, tree, msgs, &bytes)
        })
        .collect();
    let mut parts = slices.iter().zip(parts).peekable();
    while let Some(&(&(ci, _), _)) = parts.peek() {
        let mut frame: Option<DataFrame> = None;
        while let Some((_, part)) = parts.next_if(|(&(c, _), _)| c == ci) {
            let part = part?;
            match &mut frame {
                Some(f) => {
                    f.vstack_mut_owned(part)?;
                }
                None => frame = Some(part),
            }
        }
        let frame = frame.expect("a channel is queued with at least one message");
        if !out(channels[ci].0.topic.clone(), frame) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Rows per parsing task (one polars chunk each).
const PARSE_SLICE_ROWS: usize = 4096;

/// One message into the current row of `cols` (slots already pushed as null): the fast
/// reader, or the serde path where it gives up (the reference, and the one that reports
/// malformed JSON).
fn read_message(data: &[u8], tree: &Node, cols: &mut [ColData]) -> Result<(), serde_json::Error> {
    if crate::fastjson::read_row(data, tree, cols).is_ok() {
        return Ok(());
    }
    for c in cols.iter_mut() {
        c.clear_last();
    }
    serde_row(data, tree, cols)
}

/// The serde path alone.
fn serde_row(data: &[u8], tree: &Node, cols: &mut [ColData]) -> Result<(), serde_json::Error> {
    let mut de = serde_json::Deserializer::from_slice(data);
    let mut row = Row { cols };
    serde::de::DeserializeSeed::deserialize(
        NodeSeed {
            node: tree,
            row: &mut row,
        },
        &mut de,
    )?;
    de.end()
}

/// Parses a slice of one channel's messages into a frame.
fn build<'b>(
    path: &str,
    topic: &str,
    specs: &[ColSpec],
    tree: &Node,
    chunk: &[MsgRef],
    bytes: &(dyn Fn(&MsgRef) -> &'b [u8] + Sync),
) -> Result<DataFrame, LoadError> {
    let mut cols: Vec<ColData> = specs
        .iter()
        .map(|s| ColData::new(s.kind, chunk.len()))
        .collect();
    let mut times = Vec::with_capacity(chunk.len());
    let mut seqs = Vec::with_capacity(chunk.len());
    for m in chunk {
        for c in cols.iter_mut() {
            c.push_null();
        }
        read_message(bytes(m), tree, &mut cols).map_err(|e| LoadError::BadMessage {
            path: path.to_string(),
            topic: topic.to_string(),
            log_time: m.log_time,
            message: e.to_string(),
        })?;
        times.push(m.log_time as i64);
        seqs.push(m.sequence as i64);
    }
    let n = chunk.len();
    let mut columns: Vec<Column> = Vec::with_capacity(specs.len() + 3);
    columns.push(Column::new_scalar(
        "topic".into(),
        Scalar::new(DataType::String, AnyValue::StringOwned(topic.into())),
        n,
    ));
    columns.push(Series::new("log_time".into(), times).into());
    columns.push(Series::new("sequence".into(), seqs).into());
    for (c, s) in cols.into_iter().zip(specs.iter()) {
        if s.kind != ColKind::Skip {
            columns.push(c.into_column(&s.name));
        }
    }
    Ok(DataFrame::new(n, columns)?)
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

    /// The fast reader and the serde path give the same columns on valid input, and the fast
    /// reader never accepts what serde rejects.
    #[test]
    fn fast_reader_matches_serde() {
        let schema = serde_json::json!({
            "type": "object",
            "properties": {
                "a": {"type": "number"},
                "n": {"type": "integer"},
                "b": {"type": "boolean"},
                "s": {"type": "string"},
                "e": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
                "o": {"type": "object", "properties": {"x": {"type": "number"}}},
                "j": {"type": "array", "items": {"type": "integer"}}
            }
        });
        let specs = columns_from_schema(&schema);
        let tree = tree(&specs);
        type Reader<'r> = &'r dyn Fn(&[u8], &mut [ColData]) -> Result<(), String>;
        let run = |text: &str, f: Reader<'_>| {
            let mut cols: Vec<ColData> = specs.iter().map(|s| ColData::new(s.kind, 1)).collect();
            for c in cols.iter_mut() {
                c.push_null();
            }
            f(text.as_bytes(), &mut cols).map(|()| cols)
        };
        let fast = |b: &[u8], c: &mut [ColData]| {
            crate::fastjson::read_row(b, &tree, c).map_err(|_| "gave up".to_string())
        };
        let both =
            |b: &[u8], c: &mut [ColData]| read_message(b, &tree, c).map_err(|e| e.to_string());
        let serde = |b: &[u8], c: &mut [ColData]| serde_row(b, &tree, c).map_err(|e| e.to_string());
        // (input, the fast reader handles it itself)
        let valid = [
            (
                r#"{"a":1.5,"n":3,"b":true,"s":"hi","e":[1,2,3],"o":{"x":-0.0}}"#,
                true,
            ),
            ("{ \"a\" : 1.5 ,\n\t\"e\" : [ 1 , 2.5e-3 , -0 ] }\r\n", true),
            (
                r#"{"zz":{"q":[1,{"r":null}],"w":"v"},"e":[1e-300,2.5E+10,-0],"a":-12345678901234567890123}"#,
                true,
            ),
            (
                r#"{"a":"str","n":1.5,"b":1,"s":5,"e":[1,"x",3,4],"o":null}"#,
                true,
            ),
            (r#"{"a":null,"e":null,"o":{}}"#, true),
            (
                r#"{"n":9223372036854775808,"a":18446744073709551616}"#,
                true,
            ),
            (r#"{"a":1,"a":2}"#, true),
            ("{}", true),
            (r#"{"a":0.1,"b":false,"n":-7,"o":{"x":1,"y":[]}}"#, true),
            (r#"{"s":"a\"b\\\u00e9","a":2}"#, false),
            (r#"{"s":"é","ключ":1,"a":3}"#, false),
            (r#"{"j":[1, 2,3],"a":4}"#, true),
            (
                r#"{"j":[],"n":123456789012345678,"a":-1234567890123456789}"#,
                true,
            ),
        ];
        for (text, handled) in valid {
            let want = run(text, &serde).unwrap_or_else(|e| panic!("{text}: serde: {e}"));
            // Debug text compares −0.0 and 0.0 apart.
            let want = format!("{want:?}");
            assert_eq!(format!("{:?}", run(text, &both).unwrap()), want, "{text}");
            match run(text, &fast) {
                Ok(got) => {
                    assert!(handled, "{text}: expected the fast reader to give up");
                    assert_eq!(format!("{got:?}"), want, "{text}");
                }
                Err(_) => assert!(!handled, "{text}: the fast reader gave up"),
            }
        }
        for text in [
            r#"{"a":1,}"#,
            r#"{"a":01}"#,
            r#"{"a":1e400}"#,
            r#"{"a":1} x"#,
            r#"{"a":-}"#,
            r#"{"a":.5}"#,
            r#"{"a":tru}"#,
            "{\"s\":\"x\u{1}\"}",
            r#"{"e":[1,2,3}"#,
            r#"{"a":1"#,
            r#"[1]"#,
        ] {
            assert!(run(text, &serde).is_err(), "{text}: serde accepted it");
            assert!(
                run(text, &fast).is_err(),
                "{text}: the fast reader accepted it"
            );
            assert!(run(text, &both).is_err(), "{text}");
        }
    }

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
