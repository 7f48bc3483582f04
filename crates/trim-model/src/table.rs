//! Coefficients from tables: every element of the six arrays (and of the two quadratic ones,
//! `table_quadratic.rs`) a sum of terms, each a constant
//! or a named table over breakpoints, times optional factors in β. Tables are interpolated
//! multilinearly; whether they extrapolate beyond their end breakpoints is the model's choice
//! (format 1: never, a query outside is an error naming the table and the axis).
//!
//! A table may have one *control axis* (aileron, elevator or rudder deflection): on each cell
//! of that axis, the segment between two breakpoints, the coefficient is affine in the control,
//! so the cell's intercept joins the element and its slope joins the control's column of
//! C^{fh} / C^{τh} (eqs 1–3 keep their form per cell, docs/model-format.md). With
//! extrapolation the end cells extend to ±∞. Several control axes make cells of their
//! product, and an axis may read its deflection through a Mach schedule (`table_cells.rs`).

use nalgebra::{Matrix3, Matrix3x4, Vector3};

use super::coeffs::{AeroCoeffs, ModelError};
use super::control_schedule::ControlSchedule;
use super::table_quadratic::fold_tangent;
use super::table_term::Term;
use super::wind_axes::rotate_wind_forces;

/// Axis names in model files, in index order.
pub(super) const AXES: [&str; 7] = [
    "alpha", "beta", "abs_beta", "mach", "aileron", "elevator", "rudder",
];
/// Breakpoint keys, one per axis.
pub(super) const BREAKPOINT_KEYS: [&str; 7] = [
    "alpha_rad",
    "beta_rad",
    "abs_beta_rad",
    "mach",
    "aileron_rad",
    "elevator_rad",
    "rudder_rad",
];
/// The axes format 1 knows.
pub(super) const FORMAT1_AXES: usize = 2;
pub(super) const MACH_AXIS: usize = 3;
/// First control axis; control axis `k` is column `k − FIRST_CONTROL_AXIS + 1` of C^{fh}.
pub(super) const FIRST_CONTROL_AXIS: usize = 4;

/// The 72 coefficient elements in a fixed order: cf0, ct0 (3 each), cfw, ctw (3×3 row-major),
/// cfh, cth (3×4 row-major), then cfhh, cthh (3×4, the squares of the deflections; column 0
/// unused: `table_quadratic.rs`).
pub(super) const COEFF_SHAPES: [(&str, usize, usize); 8] = [
    ("cf0", 3, 1),
    ("ct0", 3, 1),
    ("cfw", 3, 3),
    ("ctw", 3, 3),
    ("cfh", 3, 4),
    ("cth", 3, 4),
    ("cfhh", 3, 4),
    ("cthh", 3, 4),
];
pub(super) const N_ELEMS: usize = 72;

/// One named table over one to three axes.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct NamedTable {
    pub(super) name: String,
    /// Indices into [`AXES`], in the order of `values`' nesting (first = outermost).
    pub(super) axes: Vec<usize>,
    /// Row-major values, last axis fastest.
    pub(super) values: Vec<f64>,
}

/// Where a table's values lie: for each axis it is interpolated along, (axis, breakpoint
/// count, stride in `values`) in nesting order, and the stride of the control axis, which is
/// read at a cell's end breakpoints instead.
#[derive(Debug, Clone, PartialEq)]
struct Layout {
    free: Vec<(usize, usize, usize)>,
    control_stride: usize,
    /// The table's control axis, if it has one.
    control: Option<usize>,
}

impl Layout {
    fn new(t: &NamedTable, breakpoints: &[Option<Vec<f64>>; 7]) -> Self {
        let mut stride = 1;
        let mut free = Vec::new();
        let mut control_stride = 0;
        let control = t.axes.iter().copied().find(|&a| a >= FIRST_CONTROL_AXIS);
        for &ax in t.axes.iter().rev() {
            let n = breakpoints[ax].as_ref().map_or(0, Vec::len).max(1);
            if Some(ax) == control {
                control_stride = stride;
            } else {
                free.push((ax, n, stride));
            }
            stride *= n;
        }
        free.reverse();
        Self {
            free,
            control_stride,
            control,
        }
    }
}

/// Coefficients given as sums of constants and tables over breakpoints. Made by
/// [`crate::TabularAeroBuilder`], which checks every part.
#[derive(Debug, Clone, PartialEq)]
pub struct TabularAero {
    pub(super) breakpoints: [Option<Vec<f64>>; 7],
    /// Per element, the range of its terms in `terms`.
    pub(super) elems: [(usize, usize); N_ELEMS],
    pub(super) terms: Vec<Term>,
    pub(super) tables: Vec<NamedTable>,
    /// Per table, where its values lie (precomputed: interpolation runs per trim).
    layouts: Vec<Layout>,
    /// The sum of each element's terms when all are plain constants (no table, no β factor);
    /// zero for the others, which are listed in `live` and evaluated per call.
    pub(super) constants: [f64; N_ELEMS],
    pub(super) live: Vec<usize>,
    /// For each axis, the first table that uses it (for error messages and range checks).
    pub(super) axis_user: [Option<usize>; 7],
    pub(super) extrapolate: bool,
    /// Tables hold their end values beyond their end breakpoints (JSBSim's rule).
    pub(super) clamp: bool,
    /// The force rows (not the thrust column) are (−drag, side, −lift) in wind axes.
    pub(super) wind_forces: bool,
    /// Per axis, the range its data cover when the breakpoints reach beyond it (an import
    /// that extends clamped tables over the physical domain).
    pub(super) data_ranges: [Option<(f64, f64)>; 7],
    /// Where the model jumps: (axis, lo, hi), a switch tabulated as a ramp over (lo, hi).
    pub(super) jumps: Vec<(usize, f64, f64)>,
    /// The control axes some table uses, ascending: their cells make the model's.
    pub(super) control_axes: Vec<usize>,
    /// Per deflection (aileron, elevator, rudder), the Mach schedule its axis reads it
    /// through, if any (`table_cells.rs`).
    pub(super) schedules: [Option<ControlSchedule>; 3],
    /// Whether some element of cfhh / cthh has a term.
    pub(super) quadratic: bool,
}

impl TabularAero {
    /// Tables over `breakpoints` (per axis, where some table uses it) and each element's terms.
    pub(super) fn new(
        breakpoints: [Option<Vec<f64>>; 7],
        elem_terms: Vec<Vec<Term>>,
        tables: Vec<NamedTable>,
        extrapolate: bool,
    ) -> Self {
        let mut axis_user = [None; 7];
        for (ti, t) in tables.iter().enumerate() {
            for &ax in &t.axes {
                axis_user[ax].get_or_insert(ti);
            }
        }
        let control_axes = (FIRST_CONTROL_AXIS..AXES.len())
            .filter(|&a| axis_user[a].is_some())
            .collect();
        let layouts = tables
            .iter()
            .map(|t| Layout::new(t, &breakpoints))
            .collect();
        let mut elems = [(0, 0); N_ELEMS];
        let mut terms = Vec::new();
        let mut constants = [0.0; N_ELEMS];
        let mut live = Vec::new();
        let quadratic = elem_terms[48..].iter().any(|ts| !ts.is_empty());
        for (e, ts) in elem_terms.into_iter().enumerate() {
            elems[e] = (terms.len(), ts.len());
            let plain = |t: &Term| t.table.is_none() && t.beta_poly.is_empty() && !t.odd_in_beta;
            if ts.iter().all(plain) {
                constants[e] = ts.iter().fold(0.0, |s, t| s + t.scale);
            } else {
                live.push(e);
            }
            terms.extend(ts);
        }
        Self {
            breakpoints,
            elems,
            terms,
            tables,
            layouts,
            constants,
            live,
            axis_user,
            extrapolate,
            clamp: false,
            wind_forces: false,
            data_ranges: [None; 7],
            jumps: Vec::new(),
            control_axes,
            schedules: Default::default(),
            quadratic,
        }
    }

    /// The breakpoints of an axis some table uses (the parser guarantees them).
    pub(super) fn bp(&self, axis: usize) -> &[f64] {
        self.breakpoints[axis].as_deref().unwrap_or(&[])
    }

    /// The first and last breakpoint of axis `axis` (index into the model file's axes:
    /// alpha, beta, abs_beta, mach, aileron, elevator, rudder), when some table uses it; its
    /// data range instead where the builder was given one.
    pub fn axis_range(&self, axis: usize) -> Option<(f64, f64)> {
        if let Some(r) = self.data_ranges.get(axis).copied().flatten() {
            return self.axis_user[axis].map(|_| r);
        }
        let bp = self.breakpoints.get(axis)?.as_deref()?;
        (self.axis_user[axis].is_some() && !bp.is_empty()).then(|| (bp[0], bp[bp.len() - 1]))
    }

    /// Breakpoints of α, when some table uses it.
    pub fn alpha_breakpoints(&self) -> Option<&[f64]> {
        self.axis_user[0].map(|_| self.bp(0))
    }

    /// Coefficients at (α, β, M) on control cell `cell` (ignored without a control axis),
    /// the terms quadratic in a deflection δ replaced by their tangent at `at_rad` (aileron,
    /// elevator, rudder): δ² → 2·at·δ − at², exact at δ = at (`table_quadratic.rs`).
    pub fn coeffs(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
        at_rad: [f64; 3],
    ) -> Result<AeroCoeffs, ModelError> {
        Ok(unpack(
            &self.evaluate(alpha, beta, mach, cell, at_rad, false)?[0],
        ))
    }

    /// The coefficients and their partial derivatives in α, β and M (rad, rad, 1), exact for
    /// the interpolation: the slopes of the segments the point lies in (the segment to the
    /// right at a breakpoint; the end segments beyond the ends when extrapolating). Quadratic
    /// terms as in [`TabularAero::coeffs`].
    pub fn coeffs_with_partials(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
        at_rad: [f64; 3],
    ) -> Result<[AeroCoeffs; 4], ModelError> {
        let v = self.evaluate(alpha, beta, mach, cell, at_rad, true)?;
        Ok([unpack(&v[0]), unpack(&v[1]), unpack(&v[2]), unpack(&v[3])])
    }

    /// The 48 elements (index 0) and, with `grad`, their derivatives in α, β, M (1, 2, 3).
    /// One piece: the tabular model's evaluation, on every closed-form call: each axis's
    /// interval and weights found once, then every term summed in one loop over them.
    fn evaluate(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
        at_rad: [f64; 3],
        grad: bool,
    ) -> Result<[[f64; N_ELEMS]; 4], ModelError> {
        let q = [alpha, beta, beta.abs(), mach];
        // Which derivative each query axis feeds, and d(query)/d(variable).
        let sign = if beta < 0.0 { -1.0 } else { 1.0 };
        let var = [(1usize, 1.0), (2, 1.0), (2, sign), (3, 1.0)];
        // Interval index, weight and d(weight)/d(variable) along each axis some table uses.
        let mut loc = [(0usize, 0.0f64); 7];
        let mut dloc = [0.0f64; 7];
        for ax in 0..q.len() {
            let Some(user) = self.axis_user[ax] else {
                continue;
            };
            let bp = self.bp(ax);
            let (lo, hi) = (bp[0], bp[bp.len() - 1]);
            let clamped = self.clamp && !(q[ax] >= lo && q[ax] <= hi);
            let x = if self.clamp {
                q[ax].clamp(lo, hi)
            } else {
                q[ax]
            };
            if !(self.extrapolate || self.clamp || x >= lo && x <= hi) {
                return Err(ModelError::OutOfRange {
                    table: self.tables[user].name.clone(),
                    axis: AXES[ax],
                    value: x,
                    min: lo,
                    max: hi,
                });
            }
            if bp.len() == 1 {
                continue;
            }
            let i = bp.partition_point(|&b| b <= x).clamp(1, bp.len() - 1) - 1;
            let width = bp[i + 1] - bp[i];
            loc[ax] = (i, (x - bp[i]) / width);
            // Held at the end value beyond the ends: no slope there.
            dloc[ax] = if clamped { 0.0 } else { var[ax].1 / width };
        }
        // Elements of plain constants are summed once (`new`); the others term by term.
        let mut out = [
            self.constants,
            [0.0; N_ELEMS],
            [0.0; N_ELEMS],
            [0.0; N_ELEMS],
        ];
        // Which derivative (1 α, 2 β, 3 M) each axis feeds; control axes feed none.
        let axis_var: [Option<usize>; 7] = std::array::from_fn(|ax| var.get(ax).map(|v| v.0));
        for &e in &self.live {
            let (start, len) = self.elems[e];
            for term in &self.terms[start..start + len] {
                let (f, df) = term.factor_and_slope(beta);
                let Some(ti) = term.table else {
                    out[0][e] += f;
                    out[2][e] += df;
                    continue;
                };
                let mut add = |target: usize, v: [f64; 4]| {
                    out[0][target] += f * v[0];
                    if grad {
                        out[1][target] += f * v[1];
                        out[2][target] += f * v[2] + df * v[0];
                        out[3][target] += f * v[3];
                    }
                };
                // The slope joins C^{fh} / C^{τh} (the builder allows control axes in
                // cf0 / ct0 only).
                let control_target = |a: usize| {
                    let col = a - FIRST_CONTROL_AXIS + 1;
                    (if e < 3 { 24 + e * 4 } else { 36 + (e - 3) * 4 }) + col
                };
                if term.times.is_empty() {
                    match self.layouts[ti].control {
                        None => add(e, self.interp(ti, &loc, &dloc, grad, &axis_var, 0)),
                        Some(a) => {
                            let (v, slope) =
                                self.cell_line(ti, a, cell, &loc, &dloc, grad, &axis_var);
                            add(e, v);
                            add(control_target(a), self.slope_in_deflection(a, slope, mach));
                        }
                    }
                    continue;
                }
                // A product of tables: the ones off the control axis multiplied (with the
                // product rule for the partials), times the control table's intercept and
                // slope on the cell if one is on it.
                let mut prod = [1.0, 0.0, 0.0, 0.0];
                let mut line = None;
                for &t in std::iter::once(&ti).chain(&term.times) {
                    match self.layouts[t].control {
                        None => prod = mul(prod, self.interp(t, &loc, &dloc, grad, &axis_var, 0)),
                        Some(a) => {
                            line =
                                Some((a, self.cell_line(t, a, cell, &loc, &dloc, grad, &axis_var)))
                        }
                    }
                }
                match line {
                    None => add(e, prod),
                    Some((a, (v, slope))) => {
                        add(e, mul(prod, v));
                        let slope = self.slope_in_deflection(a, slope, mach);
                        add(control_target(a), mul(prod, slope));
                    }
                }
            }
        }
        // Before the rotation: the quadratic force rows are in the same axes as the others.
        if self.quadratic {
            fold_tangent(&mut out, at_rad, grad);
        }
        if self.wind_forces {
            rotate_wind_forces(&mut out, alpha, beta, grad);
        }
        Ok(out)
    }

    /// A table over the control axis `a` on model cell `cell`: affine there, its values at
    /// the cell's two breakpoints give the intercept and the slope in the axis's variable
    /// (with partials).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn cell_line(
        &self,
        ti: usize,
        a: usize,
        cell: usize,
        loc: &[(usize, f64); 7],
        dloc: &[f64; 7],
        grad: bool,
        axis_var: &[Option<usize>; 7],
    ) -> ([f64; 4], [f64; 4]) {
        let bp = self.bp(a);
        let k = self.cell_on(a, cell);
        let v0 = self.interp(ti, loc, dloc, grad, axis_var, k);
        let v1 = self.interp(ti, loc, dloc, grad, axis_var, k + 1);
        let width = bp[k + 1] - bp[k];
        let slope: [f64; 4] = std::array::from_fn(|c| (v1[c] - v0[c]) / width);
        (std::array::from_fn(|c| v0[c] - slope[c] * bp[k]), slope)
    }

    /// Multilinear interpolation of table `ti`, and with `grad` its derivatives in α, β, M;
    /// a table over the control axis is read at that axis' breakpoint `control` (a control
    /// cell's end) instead of interpolated along it.
    ///
    /// The corners and their weights are those of the textbook loop over all 2^d corners
    /// (corner bit k for the table's k-th interpolated axis, weights multiplied in axis order,
    /// so the sums are the same to the bit); one and two interpolated axes, every table of the
    /// F-16, are written out (the general loop cost more in bookkeeping than in arithmetic).
    /// One piece: the written-out cases are the point (above).
    #[inline(always)]
    fn interp(
        &self,
        ti: usize,
        loc: &[(usize, f64); 7],
        dloc: &[f64; 7],
        grad: bool,
        axis_var: &[Option<usize>; 7],
        control: usize,
    ) -> [f64; 4] {
        let values = &self.tables[ti].values;
        let layout = &self.layouts[ti];
        // Per interpolated axis: the offset of its lower corner, the offset to its upper one
        // (0 past the last breakpoint, where the upper corner is the lower one), its weight f,
        // d(f)/d(variable) and the variable it feeds.
        let axis = |&(a, n, stride): &(usize, usize, usize)| {
            let (i, f) = loc[a];
            let up = if i + 1 < n { stride } else { 0 };
            (i * stride, up, f, dloc[a], axis_var[a])
        };
        let base = control * layout.control_stride;
        let mut sum = [0.0; 4];
        match layout.free.as_slice() {
            [] => sum[0] += values[base],
            [x] => {
                let (o, u, f, dl, var) = axis(x);
                let (v0, v1) = (values[base + o], values[base + o + u]);
                sum[0] += (1.0 - f) * v0;
                sum[0] += f * v1;
                if let (true, Some(v)) = (grad, var) {
                    sum[v] += -dl * v0;
                    sum[v] += dl * v1;
                }
            }
            [x, y] => {
                let (o0, u0, f0, dl0, var0) = axis(x);
                let (o1, u1, f1, dl1, var1) = axis(y);
                let b = base + o0 + o1;
                let corners = [
                    (values[b], 1.0 - f0, -dl0, 1.0 - f1, -dl1),
                    (values[b + u0], f0, dl0, 1.0 - f1, -dl1),
                    (values[b + u1], 1.0 - f0, -dl0, f1, dl1),
                    (values[b + u0 + u1], f0, dl0, f1, dl1),
                ];
                for (value, w0, dw0, w1, dw1) in corners {
                    sum[0] += w0 * w1 * value;
                    if grad {
                        // d(w0 w1) = dw0 w1 + w0 dw1, each part to its variable.
                        let mut dw = [0.0; 4];
                        if let Some(v) = var0 {
                            dw[v] += dw0 * w1;
                        }
                        if let Some(v) = var1 {
                            dw[v] += w0 * dw1;
                        }
                        for v in 1..4 {
                            sum[v] += dw[v] * value;
                        }
                    }
                }
            }
            free => {
                let mut base = base;
                let mut ax = [(0, 0.0, 0.0, None); 7];
                for (slot, x) in ax.iter_mut().zip(free) {
                    let (o, u, f, dl, var) = axis(x);
                    base += o;
                    *slot = (u, f, dl, var);
                }
                let ax = &ax[..free.len()];
                for corner in 0..(1usize << ax.len()) {
                    let mut w = 1.0;
                    let mut flat = base;
                    // d(corner weight)/d(variable), by the product rule over the axes.
                    let mut dw = [0.0; 4];
                    for (k, &(u, f, dl, var)) in ax.iter().enumerate() {
                        let up = (corner >> k) & 1 == 1;
                        let (wk, dwk) = if up { (f, dl) } else { (1.0 - f, -dl) };
                        if up {
                            flat += u;
                        }
                        if grad {
                            for x in dw.iter_mut() {
                                *x *= wk;
                            }
                            if let Some(v) = var {
                                dw[v] += w * dwk;
                            }
                        }
                        w *= wk;
                    }
                    let value = values[flat];
                    sum[0] += w * value;
                    if grad {
                        for v in 1..4 {
                            sum[v] += dw[v] * value;
                        }
                    }
                }
            }
        }
        sum
    }
}

/// The product of two values with their partials [v, ∂α, ∂β, ∂M].
fn mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0],
        a[1] * b[0] + a[0] * b[1],
        a[2] * b[0] + a[0] * b[2],
        a[3] * b[0] + a[0] * b[3],
    ]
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
