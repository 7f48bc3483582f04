//! Where a model's tables end: per input (α, β, Mach, altitude, each control), the range its
//! tables are tabulated over, and which inputs of a trim lie outside it.
//!
//! A model file with `extrapolate = true` (the Stevens & Lewis F-16's, as the book's scheme
//! does) extends every table linearly beyond its end breakpoints, so the solvers find trims
//! there too: an elevator of 112° on tables that end at ±24°, α past the last α breakpoint,
//! Mach or altitude past the engine's tables. Such a trim is a trim of the extrapolated model,
//! not of anything the tables were measured for; [`Extrapolated`] says which inputs, and the
//! solvers and sweeps report it (`extrapolated`) or drop the trim (`--within-tables`).

use crate::aircraft::Aircraft;

/// An input a model's tables may cover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TableInput {
    /// Angle of attack, rad.
    Alpha,
    /// Sideslip, rad (a table over |β| covers −max…max).
    Beta,
    /// Mach number (aero tables over Mach, and the engine's).
    Mach,
    /// Altitude, m (the engine's tables).
    Altitude,
    /// Aileron deflection, rad.
    Aileron,
    /// Elevator deflection, rad.
    Elevator,
    /// Rudder deflection, rad.
    Rudder,
}

impl TableInput {
    /// Every input, in this order.
    pub const ALL: [TableInput; 7] = [
        TableInput::Alpha,
        TableInput::Beta,
        TableInput::Mach,
        TableInput::Altitude,
        TableInput::Aileron,
        TableInput::Elevator,
        TableInput::Rudder,
    ];

    /// The name in output files, with its unit.
    pub fn name(self) -> &'static str {
        match self {
            TableInput::Alpha => "alpha_rad",
            TableInput::Beta => "beta_rad",
            TableInput::Mach => "mach",
            TableInput::Altitude => "altitude_m",
            TableInput::Aileron => "aileron_rad",
            TableInput::Elevator => "elevator_rad",
            TableInput::Rudder => "rudder_rad",
        }
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// The inputs of one trim that lie outside the model's tables (a set; empty for a trim inside
/// every table, and always for a model without tables).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Extrapolated(u8);

impl Extrapolated {
    /// No input outside the tables.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether `input` is outside.
    pub fn contains(self, input: TableInput) -> bool {
        self.0 & input.bit() != 0
    }

    /// The inputs outside, in [`TableInput::ALL`] order.
    pub fn iter(self) -> impl Iterator<Item = TableInput> {
        TableInput::ALL
            .into_iter()
            .filter(move |i| self.contains(*i))
    }

    /// How many inputs are outside.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }
}

/// A trim's values of the inputs, in [`TableInput::ALL`] order.
pub type InputValues = [f64; 7];

/// One input of a trim outside its tables: the value and the tabulated range.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OutsideInput {
    /// The input's name ([`TableInput::name`]).
    pub input: &'static str,
    /// Its value at the trim.
    pub value: f64,
    /// The first breakpoint of its tables.
    pub table_min: f64,
    /// The last breakpoint.
    pub table_max: f64,
}

/// The tabulated range of each input, where some table reads it (the default: none, a model
/// without tables).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TableRanges {
    ranges: [Option<(f64, f64)>; 7],
}

impl TableRanges {
    /// The ranges of `ac`'s aero tables and engine.
    pub fn of(ac: &Aircraft) -> Self {
        let mut ranges = [None; 7];
        let mut narrow = |i: TableInput, lo: f64, hi: f64| {
            let r = &mut ranges[i as usize];
            *r = Some(match *r {
                Some((a, b)) => (f64::max(a, lo), f64::min(b, hi)),
                None => (lo, hi),
            });
        };
        if let Some(t) = ac.tabular() {
            for (input, axis) in [
                (TableInput::Alpha, 0),
                (TableInput::Beta, 1),
                (TableInput::Mach, 3),
                (TableInput::Aileron, 4),
                (TableInput::Elevator, 5),
                (TableInput::Rudder, 6),
            ] {
                if let Some((lo, hi)) = t.axis_range(axis) {
                    narrow(input, lo, hi);
                }
            }
            // A table over |β| covers β from −max to max.
            if let Some((_, hi)) = t.axis_range(2) {
                narrow(TableInput::Beta, -hi, hi);
            }
        }
        if let Some(e) = &ac.engine {
            let ends = |v: &[f64]| (v[0], v[v.len() - 1]);
            if !e.mach().is_empty() {
                let (lo, hi) = ends(e.mach());
                narrow(TableInput::Mach, lo, hi);
            }
            if !e.altitude_m().is_empty() {
                let (lo, hi) = ends(e.altitude_m());
                narrow(TableInput::Altitude, lo, hi);
            }
        }
        Self { ranges }
    }

    /// The range of `input`, if some table reads it.
    pub fn range(&self, input: TableInput) -> Option<(f64, f64)> {
        self.ranges[input as usize]
    }

    /// Which of `values` lie outside their tables (a NaN value is not judged: a deflection
    /// that does not act at zero airspeed).
    pub fn outside(&self, values: &InputValues) -> Extrapolated {
        let mut bits = 0u8;
        for input in TableInput::ALL {
            let x = values[input as usize];
            if let Some((lo, hi)) = self.range(input) {
                if x < lo || x > hi {
                    bits |= input.bit();
                }
            }
        }
        Extrapolated(bits)
    }

    /// The inputs of `values` outside their tables, each with its value and range.
    pub fn details(&self, values: &InputValues) -> Vec<OutsideInput> {
        self.outside(values)
            .iter()
            .filter_map(|input| {
                let (table_min, table_max) = self.range(input)?;
                Some(OutsideInput {
                    input: input.name(),
                    value: values[input as usize],
                    table_min,
                    table_max,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_f16s_tables_end_where_the_book_does() {
        let ac = Aircraft::stevens_lewis_f16();
        let r = TableRanges::of(&ac);
        let deg = std::f64::consts::PI / 180.0;
        let (lo, hi) = r.range(TableInput::Alpha).unwrap();
        assert!((lo + 10.0 * deg).abs() < 1e-9 && (hi - 45.0 * deg).abs() < 1e-9);
        let (lo, hi) = r.range(TableInput::Elevator).unwrap();
        assert!((lo + 24.0 * deg).abs() < 1e-9 && (hi - 24.0 * deg).abs() < 1e-9);
        let (_, hi) = r.range(TableInput::Mach).unwrap();
        assert!((hi - 1.0).abs() < 1e-12);
        let (_, hi) = r.range(TableInput::Altitude).unwrap();
        assert!((hi - 50_000.0 * 0.3048).abs() < 1e-6);
        // One input of each kind outside.
        let inside = [0.1, 0.0, 0.5, 3000.0, 0.0, 0.1, 0.0];
        assert!(r.outside(&inside).is_empty());
        for (i, x) in [(0, 0.9), (1, 0.6), (2, 1.2), (3, 20_000.0), (5, 1.9)] {
            let mut v = inside;
            v[i] = x;
            let out = r.outside(&v);
            assert_eq!(out.iter().collect::<Vec<_>>(), vec![TableInput::ALL[i]]);
        }
        // Every input kind, aileron and rudder included (the F-16 has no tables over those):
        // each is judged against its own range only, and a NaN (a deflection at zero
        // airspeed) is not judged.
        let all = TableRanges {
            ranges: [Some((-1.0, 1.0)); 7],
        };
        for input in TableInput::ALL {
            let mut v = [0.0; 7];
            v[input as usize] = 1.5;
            let out = all.outside(&v);
            assert_eq!(out.iter().collect::<Vec<_>>(), vec![input]);
            assert_eq!(all.details(&v)[0].input, input.name());
            v[input as usize] = f64::NAN;
            assert!(all.outside(&v).is_empty());
        }
        // The paper fighter has no tables: nothing is ever outside.
        let paper = Aircraft::paper_fighter();
        let p = TableRanges::of(&paper);
        assert!(p.outside(&[9.0; 7]).is_empty());
    }
}
