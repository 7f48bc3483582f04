//! The serde path of a row: the schema's column tree walked by serde visitors straight into
//! the column vectors, no `serde_json::Value` per message. The reference the fast reader is
//! tested against, and the one that reports malformed JSON.

use serde::Deserialize as _;
use serde_json::Value;

use super::columns::{find_key, ColData, Jv, Node};

struct Row<'c> {
    cols: &'c mut [ColData],
    /// The first column whose value had another type than the schema says.
    mismatch: Option<usize>,
}

impl Row<'_> {
    fn set(&mut self, col: usize, v: Jv<'_>) {
        if !self.cols[col].set(v) {
            self.mismatch.get_or_insert(col);
        }
    }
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
                col: *c,
                row: self.row,
            }),
            Node::Json(c) => {
                let v = Value::deserialize(d)?;
                if !v.is_null() {
                    self.row.set(*c, Jv::Json(v.to_string()));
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

struct LeafVisitor<'r, 'c> {
    col: usize,
    row: &'r mut Row<'c>,
}

impl<'de> serde::de::Visitor<'de> for LeafVisitor<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_f64<E>(self, v: f64) -> Result<(), E> {
        self.row.set(self.col, Jv::F(v));
        Ok(())
    }
    fn visit_i64<E>(self, v: i64) -> Result<(), E> {
        self.row.set(self.col, Jv::I(v));
        Ok(())
    }
    fn visit_u64<E>(self, v: u64) -> Result<(), E> {
        self.row.set(self.col, Jv::U(v));
        Ok(())
    }
    fn visit_bool<E>(self, v: bool) -> Result<(), E> {
        self.row.set(self.col, Jv::B(v));
        Ok(())
    }
    fn visit_str<E>(self, v: &str) -> Result<(), E> {
        self.row.set(self.col, Jv::S(v));
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_none<E>(self) -> Result<(), E> {
        Ok(())
    }
    // An object or array where the schema says scalar: a schema violation.
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<(), A::Error> {
        while m
            .next_entry::<serde::de::IgnoredAny, serde::de::IgnoredAny>()?
            .is_some()
        {}
        self.row.mismatch.get_or_insert(self.col);
        Ok(())
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<(), A::Error> {
        while s.next_element::<serde::de::IgnoredAny>()?.is_some() {}
        self.row.mismatch.get_or_insert(self.col);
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
                    // Longer than the schema's fixed length (minItems = maxItems).
                    if let Some(&last) = self.cols.last() {
                        self.row.mismatch.get_or_insert(last);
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

/// The serde path alone: `Ok(Some(col))` when the value of column `col` (the first such) has
/// another type than the schema says.
pub(super) fn serde_row(
    data: &[u8],
    tree: &Node,
    cols: &mut [ColData],
) -> Result<Option<usize>, serde_json::Error> {
    let mut de = serde_json::Deserializer::from_slice(data);
    let mut row = Row {
        cols,
        mismatch: None,
    };
    serde::de::DeserializeSeed::deserialize(
        NodeSeed {
            node: tree,
            row: &mut row,
        },
        &mut de,
    )?;
    de.end()?;
    Ok(row.mismatch)
}
