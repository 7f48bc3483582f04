//! Control cells. A table over a control axis (aileron, elevator or rudder deflection) is
//! piecewise linear in it: the segments between the axis's breakpoints are that axis's cells.
//! A cell of the model is one cell of every control axis some table uses, numbered with the
//! lowest axis fastest; on it every coefficient is affine in every control, so eqs (1)–(3)
//! keep their form and the closed form solves it exactly (docs/model-format.md, "Control
//! cells").
//!
//! An axis may read its deflection through a schedule over Mach, x = δ·g(M) (JSBSim's
//! `scheduled_gain`: the f16's speed-compensated aileron, which its flaperon clips). The
//! breakpoints are then in x, so a kink of the source model that sits at a fixed x (a clip of
//! the scheduled deflection) is a breakpoint at every Mach, and in δ the cells move with M:
//! δ ∈ [b_k / g(M), b_{k+1} / g(M)].

pub use super::control_schedule::ControlSchedule;
use super::table::{TabularAero, FIRST_CONTROL_AXIS};

impl TabularAero {
    /// Number of cells: the product of the control axes' segment counts (1 without a
    /// control axis).
    pub fn cell_count(&self) -> usize {
        self.control_axes
            .iter()
            .map(|&a| self.bp(a).len() - 1)
            .product()
    }

    /// The columns of h (1 aileron, 2 elevator, 3 rudder) the cells divide, ascending.
    pub fn cell_controls(&self) -> Vec<usize> {
        self.control_axes
            .iter()
            .map(|&a| a - FIRST_CONTROL_AXIS + 1)
            .collect()
    }

    /// The schedule deflection `col` (1 aileron, 2 elevator, 3 rudder) is read through, if
    /// any.
    pub fn schedule(&self, col: usize) -> Option<&ControlSchedule> {
        self.schedules.get(col.wrapping_sub(1))?.as_ref()
    }

    /// The segment of control axis `a` that model cell `cell` lies on.
    pub(super) fn cell_on(&self, a: usize, cell: usize) -> usize {
        let mut stride = 1;
        for &b in &self.control_axes {
            let n = self.bp(b).len() - 1;
            if b == a {
                return (cell / stride) % n;
            }
            stride *= n;
        }
        0
    }

    /// The gain of control axis `a` at Mach `mach` and its derivative (1 and 0 unscheduled).
    pub(super) fn gain_of(&self, a: usize, mach: f64) -> (f64, f64) {
        match &self.schedules[a - FIRST_CONTROL_AXIS] {
            Some(s) => s.at(mach),
            None => (1.0, 0.0),
        }
    }

    /// Per deflection (aileron, elevator, rudder), its range on cell `cell` at Mach `mach`,
    /// rad: ±∞ for a deflection no cell divides and at the extrapolated ends.
    pub fn cell_ranges(&self, cell: usize, mach: f64) -> [(f64, f64); 3] {
        let mut out = [(f64::NEG_INFINITY, f64::INFINITY); 3];
        for &a in &self.control_axes {
            let bp = self.bp(a);
            let k = self.cell_on(a, cell);
            let lo = if k == 0 && self.extrapolate {
                f64::NEG_INFINITY
            } else {
                bp[k]
            };
            let hi = if k + 2 == bp.len() && self.extrapolate {
                f64::INFINITY
            } else {
                bp[k + 1]
            };
            let g = self.gain_of(a, mach).0;
            out[a - FIRST_CONTROL_AXIS] = (lo / g, hi / g);
        }
        out
    }

    /// The cell holding the deflections `[δa, δe, δr]` (rad) at Mach `mach` (end cells take
    /// what is beyond; at a breakpoint the cell above, where both give the same
    /// coefficients).
    pub fn cell_of(&self, deflections_rad: [f64; 3], mach: f64) -> usize {
        let mut cell = 0;
        let mut stride = 1;
        for &a in &self.control_axes {
            let bp = self.bp(a);
            let x = deflections_rad[a - FIRST_CONTROL_AXIS] * self.gain_of(a, mach).0;
            let k = bp.partition_point(|&b| b <= x).clamp(1, bp.len() - 1) - 1;
            cell += k * stride;
            stride *= bp.len() - 1;
        }
        cell
    }

    /// A control table's slope along its axis `a` (in x, with partials [v, ∂α, ∂β, ∂M]) as a
    /// slope in the deflection: times g(M), with ∂M by the product rule.
    #[inline(always)]
    pub(super) fn slope_in_deflection(&self, a: usize, slope: [f64; 4], mach: f64) -> [f64; 4] {
        if self.schedules[a - FIRST_CONTROL_AXIS].is_none() {
            return slope;
        }
        let (g, dg) = self.gain_of(a, mach);
        [
            slope[0] * g,
            slope[1] * g,
            slope[2] * g,
            slope[3] * g + slope[0] * dg,
        ]
    }
}

/// Cells that share their coefficients at one Mach number: where every table over a control
/// axis is affine across one of its breakpoints at that Mach (the f16's flaperon above
/// 250 KCAS is linear in the aileron, so its bends below are no bends there), the segments
/// on both sides are one function, and a solve of one of their cells is the solve of all.
/// [`CellRuns::canonical`] lists one cell per run; [`CellRuns::run_of`] maps every cell to
/// its run's canonical cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CellRuns {
    run_of: Vec<usize>,
    /// Scratch: per control axis, each segment's run's first segment.
    first: Vec<usize>,
}

impl CellRuns {
    /// Every cell its own run.
    pub fn single(cells: usize) -> Self {
        Self {
            run_of: (0..cells).collect(),
            first: Vec::new(),
        }
    }

    /// The canonical cell of cell `k`'s run.
    pub fn run_of(&self, k: usize) -> usize {
        self.run_of[k]
    }

    /// Whether cell `k` is its run's canonical cell (the one to solve).
    pub fn is_canonical(&self, k: usize) -> bool {
        self.run_of[k] == k
    }

    /// The canonical cells, ascending.
    pub fn canonical(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.run_of.len()).filter(|&k| self.is_canonical(k))
    }
}

impl TabularAero {
    /// The runs of cells with the same coefficients at Mach `mach` (see [`CellRuns`]).
    pub fn cell_runs(&self, mach: f64) -> CellRuns {
        let mut runs = CellRuns::single(0);
        self.fill_cell_runs(mach, &mut runs);
        runs
    }

    /// [`TabularAero::cell_runs`] into `runs`, its buffers reused (no allocation once they
    /// have grown: the Mach closed form calls it per point).
    pub fn fill_cell_runs(&self, mach: f64, runs: &mut CellRuns) {
        // Per control axis, each segment's run's first segment, the axes one after another.
        runs.first.clear();
        for &a in &self.control_axes {
            let base = runs.first.len();
            for j in 0..self.bp(a).len() - 1 {
                let f = if j > 0 && self.affine_across(a, j, mach) {
                    runs.first[base + j - 1]
                } else {
                    j
                };
                runs.first.push(f);
            }
        }
        runs.run_of.clear();
        for cell in 0..self.cell_count() {
            let (mut out, mut stride, mut base) = (0, 1, 0);
            for &a in &self.control_axes {
                let n = self.bp(a).len() - 1;
                out += runs.first[base + self.cell_on(a, cell)] * stride;
                stride *= n;
                base += n;
            }
            runs.run_of.push(out);
        }
    }

    /// Whether the runs can change with Mach: some table over a control axis has a Mach axis
    /// (else [`TabularAero::cell_runs`] is the same at every Mach).
    pub fn cell_runs_vary_with_mach(&self) -> bool {
        self.tables.iter().any(|t| {
            t.axes.contains(&super::table::MACH_AXIS)
                && t.axes.iter().any(|&a| a >= FIRST_CONTROL_AXIS)
        })
    }

    /// Whether every table over control axis `a` is affine across its breakpoint `j` (an
    /// interior one) at Mach `mach`: at every node of its other axes, its values at
    /// breakpoints j − 1, j, j + 1 (interpolated in Mach) on one line, to rounding. The
    /// tables are multilinear, so then they are affine across it at every α and β.
    fn affine_across(&self, a: usize, j: usize, mach: f64) -> bool {
        let bp = self.bp(a);
        let (x0, x1, x2) = (bp[j - 1], bp[j], bp[j + 1]);
        let w = (x1 - x0) / (x2 - x0);
        // Mach's interval and weight (clamped models hold the end values).
        let mbp = self.bp(super::table::MACH_AXIS);
        let m = if self.clamp && !mbp.is_empty() {
            mach.clamp(mbp[0], mbp[mbp.len() - 1])
        } else {
            mach
        };
        let (mi, mf) = if mbp.len() < 2 {
            (0, 0.0)
        } else {
            let i = mbp.partition_point(|&b| b <= m).clamp(1, mbp.len() - 1) - 1;
            (i, (m - mbp[i]) / (mbp[i + 1] - mbp[i]))
        };
        self.tables.iter().all(|t| {
            let Some(pos) = t.axes.iter().position(|&x| x == a) else {
                return true;
            };
            // Tables have one to three axes: their sizes and strides on the stack.
            let mut dims = [1usize; 3];
            for (d, &x) in dims.iter_mut().zip(&t.axes) {
                *d = self.bp(x).len().max(1);
            }
            let dims = &dims[..t.axes.len()];
            let mut strides = [1usize; 3];
            for k in (0..dims.len().saturating_sub(1)).rev() {
                strides[k] = strides[k + 1] * dims[k + 1];
            }
            let mpos = t.axes.iter().position(|&x| x == super::table::MACH_AXIS);
            let others: usize = (0..dims.len())
                .filter(|&k| k != pos && Some(k) != mpos)
                .map(|k| dims[k])
                .product();
            (0..others).all(|mut o| {
                // The flat offset of this node of the other axes.
                let mut base = 0;
                for k in (0..dims.len()).rev() {
                    if k == pos || Some(k) == mpos {
                        continue;
                    }
                    base += (o % dims[k]) * strides[k];
                    o /= dims[k];
                }
                let at = |xi: usize| {
                    let b = base + xi * strides[pos];
                    match mpos {
                        Some(mp) if dims[mp] > 1 => {
                            let lo = t.values[b + mi * strides[mp]];
                            let hi = t.values[b + (mi + 1) * strides[mp]];
                            lo + mf * (hi - lo)
                        }
                        _ => t.values[b],
                    }
                };
                let (v0, v1, v2) = (at(j - 1), at(j), at(j + 1));
                let line = v0 + w * (v2 - v0);
                (v1 - line).abs() <= 1e-12 * (v0.abs() + v1.abs() + v2.abs())
            })
        })
    }
}
