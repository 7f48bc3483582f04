//! Coefficients from tables: every element of the six arrays a constant or a named table over
//! breakpoints in α, β and optionally Mach, interpolated multilinearly. Tables never
//! extrapolate: a query outside the breakpoints is an error naming the table and the axis.

use nalgebra::{Matrix3, Matrix3x4, Vector3};

use super::coeffs::{AeroCoeffs, ModelError};

pub(super) const AXES: [&str; 3] = ["alpha", "beta", "mach"];
pub(super) const BREAKPOINT_KEYS: [&str; 3] = ["alpha_rad", "beta_rad", "mach"];

/// The 48 coefficient elements in a fixed order: cf0, ct0 (3 each), cfw, ctw (3×3 row-major),
/// cfh, cth (3×4 row-major).
pub(super) const COEFF_SHAPES: [(&str, usize, usize); 6] = [
    ("cf0", 3, 1),
    ("ct0", 3, 1),
    ("cfw", 3, 3),
    ("ctw", 3, 3),
    ("cfh", 3, 4),
    ("cth", 3, 4),
];
pub(super) const N_ELEMS: usize = 48;

/// One coefficient element: a constant, or the index of a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Elem {
    Const(f64),
    Table(usize),
}

/// One named table.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Table1 {
    pub(super) name: String,
    /// Indices into [`AXES`], in the order of `values`' nesting (first = outermost).
    pub(super) axes: Vec<usize>,
    /// Row-major values, last axis fastest.
    pub(super) values: Vec<f64>,
}

/// Coefficients given as constants and tables over breakpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct TabularAero {
    breakpoints: [Option<Vec<f64>>; 3],
    elems: [Elem; N_ELEMS],
    tables: Vec<Table1>,
    /// For each axis, the first table that uses it (for error messages and range checks).
    axis_user: [Option<usize>; 3],
}

impl TabularAero {
    /// Tables over `breakpoints` (per axis, where some table uses it) and the element map.
    pub(super) fn new(
        breakpoints: [Option<Vec<f64>>; 3],
        elems: [Elem; N_ELEMS],
        tables: Vec<Table1>,
    ) -> Self {
        let mut axis_user = [None; 3];
        for (ti, t) in tables.iter().enumerate() {
            for &ax in &t.axes {
                axis_user[ax].get_or_insert(ti);
            }
        }
        Self {
            breakpoints,
            elems,
            tables,
            axis_user,
        }
    }

    /// Whether any table has a Mach axis.
    pub fn is_mach_dependent(&self) -> bool {
        self.axis_user[2].is_some()
    }

    /// Coefficients at (α, β, M) by multilinear interpolation.
    pub fn coeffs(&self, alpha: f64, beta: f64, mach: f64) -> Result<AeroCoeffs, ModelError> {
        let q = [alpha, beta, mach];
        // Interval index and weight along each axis that some table uses.
        let mut loc = [(0usize, 0.0f64); 3];
        for ax in 0..3 {
            let (Some(user), Some(bp)) = (self.axis_user[ax], &self.breakpoints[ax]) else {
                continue;
            };
            let x = q[ax];
            let (lo, hi) = (bp[0], bp[bp.len() - 1]);
            if !(x >= lo && x <= hi) {
                return Err(ModelError::OutOfRange {
                    table: self.tables[user].name.clone(),
                    axis: AXES[ax],
                    value: x,
                    min: lo,
                    max: hi,
                });
            }
            if bp.len() == 1 {
                loc[ax] = (0, 0.0);
                continue;
            }
            let i = bp.partition_point(|&b| b <= x).clamp(1, bp.len() - 1) - 1;
            loc[ax] = (i, (x - bp[i]) / (bp[i + 1] - bp[i]));
        }
        let mut out = [0.0; N_ELEMS];
        for (o, e) in out.iter_mut().zip(&self.elems) {
            *o = match *e {
                Elem::Const(c) => c,
                Elem::Table(t) => self.interp(&self.tables[t], &loc),
            };
        }
        Ok(unpack(&out))
    }

    fn interp(&self, t: &Table1, loc: &[(usize, f64); 3]) -> f64 {
        let d = t.axes.len();
        let mut sum = 0.0;
        for corner in 0..(1usize << d) {
            let mut w = 1.0;
            let mut flat = 0usize;
            for (k, &ax) in t.axes.iter().enumerate() {
                let n = self.breakpoints[ax].as_ref().map_or(1, Vec::len);
                let (i, f) = loc[ax];
                let up = (corner >> k) & 1 == 1;
                let idx = if up { (i + 1).min(n - 1) } else { i };
                w *= if up { f } else { 1.0 - f };
                flat = flat * n + idx;
            }
            if w != 0.0 {
                sum += w * t.values[flat];
            }
        }
        sum
    }
}

fn unpack(x: &[f64; N_ELEMS]) -> AeroCoeffs {
    AeroCoeffs {
        cf0: Vector3::new(x[0], x[1], x[2]),
        ct0: Vector3::new(x[3], x[4], x[5]),
        cfw: Matrix3::from_row_slice(&x[6..15]),
        ctw: Matrix3::from_row_slice(&x[15..24]),
        cfh: Matrix3x4::from_row_slice(&x[24..36]),
        cth: Matrix3x4::from_row_slice(&x[36..48]),
    }
}
