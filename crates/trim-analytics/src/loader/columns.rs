//! Columns from a JSON Schema (the flattening rule of [`super`]), the tree of JSON paths the
//! row parsers walk, and the column vectors they fill.

use polars::prelude::*;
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

/// One column: its name, where it is in a message, its type, and the schema's rules for it.
#[derive(Debug, Clone, PartialEq)]
pub struct ColSpec {
    /// Column name (flattening rule above).
    pub name: String,
    path: Vec<Seg>,
    /// Type.
    pub kind: ColKind,
    /// Converted into a column; false for the columns [`crate::loader::LoadOptions::columns`]
    /// leaves out, which are still validated but not kept.
    pub keep: bool,
    /// The schema's presence and range rules for the value (checked in `validate.rs`).
    pub rules: Rules,
}

/// What a value must satisfy besides its type (JSON Schema `required`, `minimum`, the `const`s
/// of a `oneOf`, `type: array` of a variable-length array).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rules {
    /// Present and not null: its key is `required` at every level above it (a type that
    /// admits null is never required here: a null cannot be told from a missing key).
    pub required: bool,
    /// `minimum` of a number or integer.
    pub minimum: Option<f64>,
    /// The only values allowed: an integer `oneOf` of `const`s (the status codes).
    pub allowed: Option<Vec<i64>>,
    /// A JSON-text column that holds an array (`type: array`).
    pub array: bool,
}

/// Columns of a message type from its JSON Schema, in the schema's property order.
pub fn columns_from_schema(schema: &Value) -> Vec<ColSpec> {
    let mut out = Vec::new();
    walk(schema, "", &mut Vec::new(), true, &mut out);
    out
}

/// The rules of property `sub`, whose key is required at every level when `required`.
fn rules_of(sub: &Value, required: bool) -> Rules {
    let admits_null = match sub.get("type") {
        Some(Value::Array(ts)) => ts.iter().any(|t| t == "null"),
        Some(_) => false,
        None => true,
    };
    let allowed = sub.get("oneOf").and_then(Value::as_array).and_then(|alts| {
        alts.iter()
            .map(|a| a.get("const").and_then(Value::as_i64))
            .collect::<Option<Vec<i64>>>()
    });
    Rules {
        required: required && !admits_null,
        minimum: sub.get("minimum").and_then(Value::as_f64),
        allowed,
        array: sub.get("type").and_then(Value::as_str) == Some("array"),
    }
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

fn walk(schema: &Value, prefix: &str, path: &mut Vec<Seg>, required: bool, out: &mut Vec<ColSpec>) {
    let Some(props) = schema.get("properties").and_then(Value::as_object) else {
        return;
    };
    let listed = |key: &str| {
        schema
            .get("required")
            .and_then(Value::as_array)
            .is_some_and(|r| r.iter().any(|k| k == key))
    };
    for (key, sub) in props {
        let required = required && listed(key);
        let rules = rules_of(sub, required);
        let name = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        path.push(Seg::Key(key.clone()));
        let t = sub.get("type").and_then(Value::as_str);
        match t {
            Some("object") => walk(sub, &name, path, required, out),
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
                            // Every element of a required fixed-length array is required:
                            // a short array misses one.
                            let item = sub.get("items").unwrap_or(&Value::Null);
                            out.push(ColSpec {
                                name: format!("{name}_{i}"),
                                path: p,
                                kind: k,
                                keep: true,
                                rules: Rules {
                                    array: false,
                                    ..rules_of(item, required)
                                },
                            });
                        }
                    }
                    _ => out.push(ColSpec {
                        name,
                        path: path.clone(),
                        kind: ColKind::Json,
                        keep: true,
                        rules,
                    }),
                }
            }
            other => out.push(ColSpec {
                name,
                path: path.clone(),
                kind: kind_of(other).unwrap_or(ColKind::Json),
                keep: true,
                rules,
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
pub(super) enum Jv<'a> {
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
pub(super) enum Node {
    /// A scalar column.
    Leaf(usize),
    /// A column of JSON text.
    Json(usize),
    /// An object: its known keys, in schema order.
    Obj(Vec<(String, Node)>),
    /// A fixed-length array: the column of each element.
    Arr(Vec<usize>),
}

pub(super) fn tree(specs: &[ColSpec]) -> Node {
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

/// The child named `key`: keys usually come in schema order, so the one after the previous
/// match (`next`) is tried first. Shared by the serde path and the fast reader.
#[inline]
pub(super) fn find_key(children: &[(String, Node)], next: usize, key: &[u8]) -> Option<usize> {
    if children.get(next).is_some_and(|(k, _)| k.as_bytes() == key) {
        Some(next)
    } else {
        children.iter().position(|(k, _)| k.as_bytes() == key)
    }
}

/// A column being filled, one slot per row (pushed as null at the row's start).
#[derive(Debug, PartialEq)]
pub(super) enum ColData {
    F64(Vec<Option<f64>>),
    I64(Vec<Option<i64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
    /// A column left out: its values are type-checked and scanned past. Holds the type the
    /// schema says, whether the current row has a value, and its number (for `minimum`).
    Skip {
        kind: ColKind,
        seen: bool,
        number: Option<f64>,
        array: bool,
        /// The rules need the value (a `minimum` or allowed values), not only its type.
        need_number: bool,
    },
}

impl ColData {
    /// The column of `spec` (a [`ColData::Skip`] when it is not kept), for `cap` rows.
    pub(super) fn of(spec: &ColSpec, cap: usize) -> Self {
        if spec.keep {
            Self::new(spec.kind, cap)
        } else {
            ColData::Skip {
                kind: spec.kind,
                seen: false,
                number: None,
                array: false,
                need_number: spec.rules.minimum.is_some() || spec.rules.allowed.is_some(),
            }
        }
    }

    pub(super) fn new(kind: ColKind, cap: usize) -> Self {
        match kind {
            ColKind::F64 => ColData::F64(Vec::with_capacity(cap)),
            ColKind::I64 => ColData::I64(Vec::with_capacity(cap)),
            ColKind::Bool => ColData::Bool(Vec::with_capacity(cap)),
            ColKind::Str | ColKind::Json => ColData::Str(Vec::with_capacity(cap)),
        }
    }

    pub(super) fn push_null(&mut self) {
        match self {
            ColData::F64(c) => c.push(None),
            ColData::I64(c) => c.push(None),
            ColData::Bool(c) => c.push(None),
            ColData::Str(c) => c.push(None),
            ColData::Skip { seen, number, .. } => (*seen, *number) = (false, None),
        }
    }

    /// Back to null, for the current row.
    pub(super) fn clear_last(&mut self) {
        match self {
            ColData::F64(c) => c.last_mut().map(|x| *x = None),
            ColData::I64(c) => c.last_mut().map(|x| *x = None),
            ColData::Bool(c) => c.last_mut().map(|x| *x = None),
            ColData::Str(c) => c.last_mut().map(|x| *x = None),
            ColData::Skip { seen, number, .. } => {
                (*seen, *number) = (false, None);
                None
            }
        };
    }

    /// A left-out number column whose rules need only its type: the value need not be
    /// converted ([`ColData::mark_seen`] once its grammar is checked).
    pub(super) fn is_type_only_number(&self) -> bool {
        matches!(
            self,
            ColData::Skip {
                kind: ColKind::F64,
                need_number: false,
                ..
            }
        )
    }

    /// The current row has a value of the right type here (see
    /// [`ColData::is_type_only_number`]).
    pub(super) fn mark_seen(&mut self) {
        if let ColData::Skip { seen, .. } = self {
            *seen = true;
        }
    }

    /// Whether the current row has a (non-null) value here.
    pub(super) fn is_set(&self) -> bool {
        match self {
            ColData::F64(c) => c.last().is_some_and(Option::is_some),
            ColData::I64(c) => c.last().is_some_and(Option::is_some),
            ColData::Bool(c) => c.last().is_some_and(Option::is_some),
            ColData::Str(c) => c.last().is_some_and(Option::is_some),
            ColData::Skip { seen, .. } => *seen,
        }
    }

    /// The current row's number, for a number or integer column.
    pub(super) fn number(&self) -> Option<f64> {
        match self {
            ColData::F64(c) => c.last().copied().flatten(),
            ColData::I64(c) => c.last().copied().flatten().map(|x| x as f64),
            ColData::Skip { number, .. } => *number,
            _ => None,
        }
    }

    /// The current row's integer, for an integer column.
    pub(super) fn integer(&self) -> Option<i64> {
        match self {
            ColData::I64(c) => c.last().copied().flatten(),
            ColData::Skip {
                kind: ColKind::I64,
                number,
                ..
            } => number.map(|x| x as i64),
            _ => None,
        }
    }

    /// Whether the current row's JSON text is an array.
    pub(super) fn is_array_text(&self) -> bool {
        match self {
            ColData::Str(c) => c
                .last()
                .and_then(Option::as_ref)
                .is_some_and(|t| t.starts_with('[')),
            ColData::Skip { array, .. } => *array,
            _ => false,
        }
    }

    /// Sets the current row's value (the last slot, pushed as null at the row's start).
    ///
    /// Returns false, leaving the slot null, for a value of another type than the schema says
    /// (a string where a number belongs, an integer out of range): the message violates its
    /// schema, and the caller drops the row and reports it.
    #[must_use]
    pub(super) fn set(&mut self, v: Jv<'_>) -> bool {
        match (self, v) {
            (ColData::F64(c), Jv::F(x)) => set_last(c, x),
            (ColData::F64(c), Jv::I(x)) => set_last(c, x as f64),
            (ColData::F64(c), Jv::U(x)) => set_last(c, x as f64),
            (ColData::I64(c), Jv::I(x)) => set_last(c, x),
            (ColData::I64(c), Jv::U(x)) => match i64::try_from(x) {
                Ok(x) => set_last(c, x),
                Err(_) => return false,
            },
            (ColData::Bool(c), Jv::B(x)) => set_last(c, x),
            (ColData::Str(c), Jv::S(x)) => set_last(c, x.to_string()),
            (ColData::Str(c), Jv::Json(x)) => set_last(c, x),
            (
                ColData::Skip {
                    kind,
                    seen,
                    number,
                    array,
                    ..
                },
                v,
            ) => {
                // The same type rules as the kept columns, without the conversion.
                let (ok, n) = match (*kind, &v) {
                    (ColKind::F64, Jv::F(x)) => (true, Some(*x)),
                    (ColKind::F64, Jv::I(x)) => (true, Some(*x as f64)),
                    (ColKind::F64, Jv::U(x)) => (true, Some(*x as f64)),
                    (ColKind::I64, Jv::I(x)) => (true, Some(*x as f64)),
                    (ColKind::I64, Jv::U(x)) => (i64::try_from(*x).is_ok(), Some(*x as f64)),
                    (ColKind::Bool, Jv::B(_)) => (true, None),
                    (ColKind::Str, Jv::S(_)) => (true, None),
                    (ColKind::Json, Jv::Json(t)) => {
                        *array = t.starts_with('[');
                        (true, None)
                    }
                    _ => (false, None),
                };
                if !ok {
                    return false;
                }
                *seen = true;
                *number = n;
            }
            _ => return false,
        }
        true
    }

    /// Drops the current row's slot (a row that violated its schema).
    pub(super) fn pop_last(&mut self) {
        match self {
            ColData::F64(c) => drop(c.pop()),
            ColData::I64(c) => drop(c.pop()),
            ColData::Bool(c) => drop(c.pop()),
            ColData::Str(c) => drop(c.pop()),
            ColData::Skip { .. } => {}
        }
    }

    pub(super) fn into_column(self, name: &str) -> Column {
        let n: PlSmallStr = name.into();
        match self {
            ColData::F64(v) => Series::new(n, v).into(),
            ColData::I64(v) => Series::new(n, v).into(),
            ColData::Bool(v) => Series::new(n, v).into(),
            ColData::Str(v) => Series::new(n, v).into(),
            ColData::Skip { .. } => unreachable!("skipped columns are not built"),
        }
    }
}
