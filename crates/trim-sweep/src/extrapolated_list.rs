//! The `extrapolated` field of a trim message: the inputs outside the model's tables, with
//! their values and the tables' ranges, written without allocating.

use serde::Serialize;
use serde_json::json;
use trim_solver::model::ranges::InputValues;
use trim_solver::model::{Extrapolated, TableInput, TableRanges};

use crate::json::{self, Field};

/// One input outside its tables: which, its value, and the tables' (first, last) breakpoint.
type Entry = (TableInput, f64, (f64, f64));

/// The inputs of a trim outside the model's tables, as a message writes them:
/// `[{input, value, table_min, table_max}]` (`model::ranges`). Inline, no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtrapolatedList {
    mask: Extrapolated,
    values: InputValues,
    ranges: TableRanges,
}

impl ExtrapolatedList {
    /// The inputs of `values` outside `ranges`.
    pub fn new(values: InputValues, ranges: &TableRanges) -> Self {
        Self {
            mask: ranges.outside(&values),
            values,
            ranges: *ranges,
        }
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.mask.len()
    }

    /// None outside.
    pub fn is_empty(&self) -> bool {
        self.mask.is_empty()
    }

    fn entries(&self) -> impl Iterator<Item = Entry> + '_ {
        self.mask.iter().filter_map(|i| {
            let r = self.ranges.range(i)?;
            Some((i, self.values[i as usize], r))
        })
    }
}

impl Serialize for ExtrapolatedList {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{SerializeMap, SerializeSeq};
        struct Entry(TableInput, f64, (f64, f64));
        impl Serialize for Entry {
            fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
                let mut m = ser.serialize_map(Some(4))?;
                m.serialize_entry("input", self.0.name())?;
                m.serialize_entry("value", &self.1)?;
                m.serialize_entry("table_min", &self.2 .0)?;
                m.serialize_entry("table_max", &self.2 .1)?;
                m.end()
            }
        }
        let mut seq = ser.serialize_seq(Some(self.len()))?;
        for (i, v, r) in self.entries() {
            seq.serialize_element(&Entry(i, v, r))?;
        }
        seq.end()
    }
}

impl Field for ExtrapolatedList {
    fn write(&self, o: &mut json::Object<'_>, key: &str) {
        let entries: [Option<Entry>; 7] = {
            let mut a = [None; 7];
            for (slot, e) in a.iter_mut().zip(self.entries()) {
                *slot = Some(e);
            }
            a
        };
        let n = entries.iter().flatten().count();
        o.objects(key, n, |i, e| {
            let (input, value, (lo, hi)) = entries[i].expect("counted");
            e.str("input", input.name());
            e.f64("value", value);
            e.f64("table_min", lo);
            e.f64("table_max", hi);
        });
    }
    fn schema(d: &str) -> serde_json::Value {
        json!({
            "type": "array",
            "description": d,
            "items": {
                "type": "object",
                "properties": {
                    "input": {"type": "string", "description": "alpha_rad, beta_rad, mach, altitude_m, aileron_rad, elevator_rad or rudder_rad"},
                    "value": {"type": "number", "description": "the input's value at the trim"},
                    "table_min": {"type": "number", "description": "the first breakpoint of the tables over this input"},
                    "table_max": {"type": "number", "description": "the last breakpoint"},
                },
                "required": ["input", "value", "table_min", "table_max"],
            },
        })
    }
}
