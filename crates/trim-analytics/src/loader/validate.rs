//! The schema's rules beyond a value's type, checked on every message of every channel
//! whatever columns a run keeps: presence of `required` fields, `minimum`, the `const`s of a
//! `oneOf`, fixed array lengths (a short array misses a required element; a long one is caught
//! by the readers) and `type: array`. With the type checks of [`super::columns::ColData::set`],
//! a message is analysed only if it satisfies its channel's schema as far as these rules go.

use super::columns::{ColData, ColSpec};

/// Why a message violates its schema, and in which column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Why {
    /// A value of another type (or a fixed-length array of another length).
    Type,
    /// A required field missing or null.
    Missing,
    /// Below the schema's `minimum`.
    BelowMinimum,
    /// Not one of the `oneOf` constants.
    NotAllowed,
}

/// The first rule the current row of `cols` breaks, if any.
pub(super) fn validate_row(specs: &[ColSpec], cols: &[ColData]) -> Option<(usize, Why)> {
    for (i, (spec, col)) in specs.iter().zip(cols).enumerate() {
        let r = &spec.rules;
        if !col.is_set() {
            if r.required {
                return Some((i, Why::Missing));
            }
            continue;
        }
        if r.array && !col.is_array_text() {
            return Some((i, Why::Type));
        }
        if let (Some(min), Some(x)) = (r.minimum, col.number()) {
            if x < min {
                return Some((i, Why::BelowMinimum));
            }
        }
        if let Some(allowed) = &r.allowed {
            if !col.integer().is_some_and(|x| allowed.contains(&x)) {
                return Some((i, Why::NotAllowed));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::super::columns::{columns_from_schema, ColData, Jv};
    use super::*;

    /// `required` holds only where every level above lists the key; `minimum`, `oneOf`
    /// constants and fixed lengths become rules of the columns.
    #[test]
    fn rules_follow_the_schema() {
        let schema = serde_json::json!({
            "type": "object",
            "required": ["a", "o", "e"],
            "properties": {
                "a": {"type": "integer", "minimum": 0},
                "b": {"type": "number"},
                "c": {"type": "integer", "oneOf": [{"const": 1}, {"const": 2}]},
                "o": {"type": "object", "required": ["x"], "properties": {
                    "x": {"type": "number"}, "y": {"type": "number"}}},
                "p": {"type": "object", "required": ["z"], "properties": {"z": {"type": "number"}}},
                "e": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
                "n": {"type": ["number", "null"]}
            }
        });
        let specs = columns_from_schema(&schema);
        let req: Vec<(&str, bool)> = specs
            .iter()
            .map(|s| (s.name.as_str(), s.rules.required))
            .collect();
        assert_eq!(
            req,
            [
                ("a", true),
                ("b", false),
                ("c", false),
                ("o.x", true),
                ("o.y", false),
                ("p.z", false),
                ("e_0", true),
                ("e_1", true),
                ("n", false)
            ]
        );
        let row = |vals: &[(usize, Jv<'_>)]| {
            let mut cols: Vec<ColData> = specs.iter().map(|s| ColData::of(s, 1)).collect();
            cols.iter_mut().for_each(ColData::push_null);
            for (i, v) in vals {
                let v = match v {
                    Jv::F(x) => Jv::F(*x),
                    Jv::I(x) => Jv::I(*x),
                    _ => unreachable!(),
                };
                assert!(cols[*i].set(v));
            }
            validate_row(&specs, &cols)
        };
        let full = [
            (0, Jv::I(3)),
            (3, Jv::F(1.0)),
            (6, Jv::F(0.0)),
            (7, Jv::F(0.0)),
        ];
        assert_eq!(row(&full), None);
        assert_eq!(row(&full[1..]), Some((0, Why::Missing)));
        assert_eq!(row(&full[..3]), Some((7, Why::Missing)), "a short array");
        let mut below = full.map(|(i, v)| (i, v));
        below[0] = (0, Jv::I(-1));
        assert_eq!(row(&below), Some((0, Why::BelowMinimum)));
        let with_c = [
            (0, Jv::I(3)),
            (2, Jv::I(5)),
            (3, Jv::F(1.0)),
            (6, Jv::F(0.0)),
            (7, Jv::F(0.0)),
        ];
        assert_eq!(row(&with_c), Some((2, Why::NotAllowed)));
    }
}
