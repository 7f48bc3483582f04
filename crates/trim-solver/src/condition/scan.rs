//! The search on one control cell over one smooth piece of α: the condition function R(α)
//! (`resultant.rs`) resolved by a Chebyshev series, every zero of the series isolated with a
//! margin (`cheb.rs`), each suspect examined on R itself, and each zero of R matched to the
//! closed form's root there (docs/paper-notes.md, "solve condition").

use super::cheb::{coefficients, lobatto, Cheb, MAX_DEGREE};
use super::circle_match::common_points;
use super::resultant::{circle_rows, condition_function};
use super::straight::straight_function;
use super::{climb_angle, is_affine_root, Condition, ConditionRoot, ConditionSolution, Fold};
use super::{ConditionParams, ConditionSolver};
use crate::model::{AeroCoeffs, CellRuns};
use crate::trim::RootStatus;

/// A zero of R is a trim when the closed form's root there has |γ − G| at most this, rad.
const ACCEPTED_RAD: f64 = 1e-9;
/// Relative size of the last quarter of the Chebyshev coefficients at which R is resolved.
const RESOLVED_REL: f64 = 1e-11;
/// Noise floor of R's evaluation, relative to its largest coefficient on the piece.
const NOISE_REL: f64 = 1e-12;
/// A piece that R cannot be resolved on is split down to this width, rad.
const MIN_SPLIT_RAD: f64 = 1e-3;
/// Suspect intervals are refined down to this width, rad.
const MIN_SUSPECT_RAD: f64 = 1e-8;
/// Samples of R on a piece that no series resolves (the fallback: sign changes only).
const FALLBACK_SAMPLES: usize = 64;

impl ConditionSolver<'_> {
    fn r(&mut self, c: &Condition, alpha: f64, cell: usize) -> Option<f64> {
        self.solves += 1;
        let coeffs = match &self.affine {
            // Between breakpoints a table model's coefficients are affine in α: interpolated
            // from the piece's ends (checked at its middle when the piece was opened).
            Some((a, b, ca, cb)) if alpha >= *a && alpha <= *b => {
                ca.lerp(cb, (alpha - a) / (b - a))
            }
            _ => self.coeffs(c, alpha, cell)?,
        };
        let (v, scale) = if c.turn_rate_radps == 0.0 {
            straight_function(&self.mach, c, alpha, &coeffs)?
        } else {
            condition_function(&self.mach, c, alpha, &coeffs)?
        };
        // One scale for the whole task (resultant.rs): the one at its first point.
        let scale = *self
            .scale
            .get_or_insert(if scale > 0.0 && scale.is_finite() {
                scale
            } else {
                1.0
            });
        let v = v / scale;
        v.is_finite().then_some(v)
    }

    fn coeffs(&self, c: &Condition, alpha: f64, cell: usize) -> Option<AeroCoeffs> {
        let ac = self.mach.aircraft();
        ac.coeffs_in_cell(alpha, c.beta_rad, ac.mach(c.airspeed_mps), cell)
            .ok()
    }

    /// Whether the model's coefficients are affine in α on [a, b] (a tabular model between
    /// breakpoints): the middle's coefficients are the mean of the ends' to 1e-13.
    fn open_piece(&mut self, c: &Condition, cell: usize, (a, b): (f64, f64)) {
        self.affine = None;
        self.scale = None;
        if self.mach.aircraft().tabular().is_none() {
            return;
        }
        let (Some(ca), Some(cm), Some(cb)) = (
            self.coeffs(c, a, cell),
            self.coeffs(c, 0.5 * (a + b), cell),
            self.coeffs(c, b, cell),
        ) else {
            return;
        };
        let (d, m) = cm.max_difference(&ca.lerp(&cb, 0.5));
        if d <= 1e-13 * m.max(1e-300) {
            self.affine = Some((a, b, ca, cb));
        }
    }

    /// Every trim (and rejected root) of `cell` at `c` with α in [a, b].
    pub(super) fn solve_piece(
        &mut self,
        c: &Condition,
        p: &ConditionParams,
        cell: usize,
        (a, b): (f64, f64),
        runs: &CellRuns,
    ) -> ConditionSolution {
        self.solves = 0;
        self.open_piece(c, cell, (a, b));
        let mut sol = ConditionSolution::empty(p);
        let mut zeros: Vec<(f64, f64)> = Vec::new(); // (α, bracket width)
        let mut tangencies: Vec<(f64, f64)> = Vec::new();
        self.piece(c, cell, (a, b), &mut zeros, &mut tangencies, &mut sol);
        for &(alpha, width) in &zeros {
            self.match_roots(c, (cell, runs), alpha, width, false, &mut sol);
        }
        for &(alpha, width) in &tangencies {
            self.match_roots(c, (cell, runs), alpha, width, true, &mut sol);
        }
        sol.solves = self.solves;
        sol
    }

    /// Resolves R on [a, b] (splitting where a series of degree 32, or [`MAX_DEGREE`] in
    /// straight flight, does not) and collects its zeros.
    fn piece(
        &mut self,
        c: &Condition,
        cell: usize,
        (a, b): (f64, f64),
        zeros: &mut Vec<(f64, f64)>,
        tangencies: &mut Vec<(f64, f64)>,
        sol: &mut ConditionSolution,
    ) {
        // The first degree, doubled until resolved: straight flight's function (`straight.rs`)
        // resolves at 12 on most of the F-16's pieces, the turning one at 16, so straight
        // flight starts at 12 (13 points, not 9 + 8), turns at 8 (9 points, then 17). Only the
        // cost depends on it (the criterion is the same), and the cap is four doublings' worth.
        let (first, max_degree) = if c.turn_rate_radps == 0.0 {
            (12, MAX_DEGREE)
        } else {
            (8, 32)
        };
        let mut n = first;
        let mut values: Vec<f64> = Vec::with_capacity(max_degree + 1);
        let mut defined = true;
        for j in 0..=n {
            match self.r(c, lobatto(a, b, n, j), cell) {
                Some(v) => values.push(v),
                None => defined = false,
            }
        }
        let mut coeffs = if defined {
            coefficients(&values)
        } else {
            Vec::new()
        };
        while defined && !Cheb::resolved(&coeffs, RESOLVED_REL) && n < max_degree {
            // Degree 2n: the old points are its even points.
            let mut next = vec![0.0; 2 * n + 1];
            for j in 0..=2 * n {
                if j % 2 == 0 {
                    next[j] = values[j / 2];
                } else {
                    match self.r(c, lobatto(a, b, 2 * n, j), cell) {
                        Some(v) => next[j] = v,
                        None => defined = false,
                    }
                }
            }
            n *= 2;
            values = next;
            if defined {
                coeffs = coefficients(&values);
            }
        }
        let resolved = defined && Cheb::resolved(&coeffs, RESOLVED_REL);
        if !resolved && b - a > MIN_SPLIT_RAD {
            let m = 0.5 * (a + b);
            self.piece(c, cell, (a, m), zeros, tangencies, sol);
            self.piece(c, cell, (m, b), zeros, tangencies, sol);
            return;
        }
        if !resolved {
            // Not smooth on a millirad (or undefined in places): its sign changes only.
            sol.unresolved_rad += b - a;
            self.fallback(c, cell, (a, b), zeros);
            return;
        }
        let series = Cheb::new(a, b, coeffs, NOISE_REL);
        for (s, t) in series.suspects(MIN_SUSPECT_RAD) {
            self.examine(c, cell, (s, t), series.error, zeros, tangencies);
        }
    }

    /// Sign changes of R on a grid of [a, b].
    fn fallback(
        &mut self,
        c: &Condition,
        cell: usize,
        (a, b): (f64, f64),
        zeros: &mut Vec<(f64, f64)>,
    ) {
        let mut prev: Option<(f64, f64)> = None;
        for k in 0..=FALLBACK_SAMPLES {
            let x = a + (b - a) * k as f64 / FALLBACK_SAMPLES as f64;
            let Some(v) = self.r(c, x, cell) else {
                prev = None;
                continue;
            };
            if let Some((x0, v0)) = prev {
                if (v0 < 0.0) != (v < 0.0) || v == 0.0 {
                    if let Some(z) = self.bisect(c, cell, (x0, v0), (x, v)) {
                        zeros.push(z);
                    }
                }
            }
            prev = Some((x, v));
        }
    }

    /// A suspect interval of the series: R's sign changes on it are bracketed and refined;
    /// where R keeps its sign but comes within `error` of zero, the least |R| is located (two
    /// trims about to merge, or merged: a tangency).
    fn examine(
        &mut self,
        c: &Condition,
        cell: usize,
        (s, t): (f64, f64),
        error: f64,
        zeros: &mut Vec<(f64, f64)>,
        tangencies: &mut Vec<(f64, f64)>,
    ) {
        const K: usize = 6;
        let mut pts: Vec<(f64, f64)> = Vec::with_capacity(K + 1);
        for k in 0..=K {
            let x = s + (t - s) * k as f64 / K as f64;
            if let Some(v) = self.r(c, x, cell) {
                pts.push((x, v));
            }
        }
        let mut crossed = false;
        for w in pts.windows(2) {
            let ((x0, v0), (x1, v1)) = (w[0], w[1]);
            if v0 == 0.0 || (v0 < 0.0) != (v1 < 0.0) {
                crossed = true;
                if let Some(z) = self.bisect(c, cell, (x0, v0), (x1, v1)) {
                    zeros.push(z);
                }
            }
        }
        if crossed || pts.len() < 3 {
            return;
        }
        // One sign throughout: golden-section search for the least |R|.
        let sign = pts[0].1.signum();
        let (mut lo, mut hi) = (s, t);
        const INV_PHI: f64 = 0.618_033_988_749_894_8;
        let mut x1 = hi - INV_PHI * (hi - lo);
        let mut x2 = lo + INV_PHI * (hi - lo);
        let (Some(mut f1), Some(mut f2)) = (self.r(c, x1, cell), self.r(c, x2, cell)) else {
            return;
        };
        for _ in 0..60 {
            for (x, f) in [(x1, f1), (x2, f2)] {
                if f.signum() != sign {
                    // It crosses after all: a zero on each side of x.
                    let (l, r) = (pts[0], *pts.last().unwrap_or(&pts[0]));
                    for (u, v) in [(l, (x, f)), ((x, f), r)] {
                        if let Some(z) = self.bisect(c, cell, u, v) {
                            zeros.push(z);
                        }
                    }
                    return;
                }
            }
            if hi - lo < 1e-13 {
                break;
            }
            if f1.abs() < f2.abs() {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - INV_PHI * (hi - lo);
                let Some(f) = self.r(c, x1, cell) else { return };
                f1 = f;
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + INV_PHI * (hi - lo);
                let Some(f) = self.r(c, x2, cell) else { return };
                f2 = f;
            }
        }
        let (x, f) = if f1.abs() < f2.abs() {
            (x1, f1)
        } else {
            (x2, f2)
        };
        if f.abs() <= error {
            tangencies.push((x, hi - lo));
        }
    }

    /// The zero of R between two samples of opposite signs (Illinois regula falsi with a
    /// bisection every fourth step) to the last bits of α.
    fn bisect(
        &mut self,
        c: &Condition,
        cell: usize,
        (mut a0, mut v0): (f64, f64),
        (mut a1, mut v1): (f64, f64),
    ) -> Option<(f64, f64)> {
        if v0 == 0.0 {
            return Some((a0, 0.0));
        }
        if v1 == 0.0 {
            return Some((a1, 0.0));
        }
        let mut side = 0;
        for it in 0..200 {
            let mut m = if it % 4 == 3 {
                0.5 * (a0 + a1)
            } else {
                a1 - v1 * (a1 - a0) / (v1 - v0)
            };
            if !(m > a0.min(a1) && m < a0.max(a1)) {
                m = 0.5 * (a0 + a1);
            }
            if m == a0 || m == a1 {
                break;
            }
            let v = self.r(c, m, cell)?;
            if v == 0.0 {
                return Some((m, 0.0));
            }
            if (v < 0.0) == (v1 < 0.0) {
                (a1, v1) = (m, v);
                if side == 1 {
                    v0 *= 0.5;
                }
                side = 1;
            } else {
                (a0, v0) = (m, v);
                if side == -1 {
                    v1 *= 0.5;
                }
                side = -1;
            }
            if (a1 - a0).abs() <= 4.0 * f64::EPSILON * a0.abs().max(1e-3) {
                break;
            }
        }
        // The end with the smaller |R|, and the bracket's width.
        let (a, b) = if v0.abs() < v1.abs() {
            (a0, a1)
        } else {
            (a1, a0)
        };
        Some((a, (b - a).abs()))
    }

    /// The closed form's roots at a zero of R: those whose climb angle is G are the trims (or
    /// rejected roots) there. A tangency is also reported as a fold of the trim set. A zero
    /// that no root of the closed form matches is looked for on the circle itself
    /// (`circle_match.rs`: where two of the closed form's roots nearly coincide it can report
    /// a real pair as complex); a point found there is kept when the closed form's checks make
    /// it a trim or a root outside its cell.
    fn match_roots(
        &mut self,
        c: &Condition,
        (cell, runs): (usize, &CellRuns),
        alpha: f64,
        width: f64,
        tangency: bool,
        sol: &mut ConditionSolution,
    ) {
        if self.match_at(c, (cell, runs), alpha, width, tangency, sol) || tangency {
            return;
        }
        let mut matched = false;
        if let Some((rows, ci)) = self
            .coeffs(c, alpha, cell)
            .and_then(|k| circle_rows(&self.mach, c, alpha, &k))
        {
            let w2 = c.turn_rate_radps * c.turn_rate_radps;
            for p in common_points(rows, w2, &ci) {
                self.solves += 1;
                let point = [c.airspeed_mps, alpha, c.beta_rad, c.turn_rate_radps];
                let mut root = self.mach.root_at(point, cell, p);
                self.mach.rehome(&mut root, runs);
                let gamma = climb_angle(&root);
                if matches!(root.status, RootStatus::Real | RootStatus::OutsideCell)
                    && (gamma - c.climb_angle_rad).abs() <= ACCEPTED_RAD
                {
                    matched = true;
                    sol.keep(ConditionRoot {
                        root,
                        climb_angle_rad: gamma,
                    });
                }
            }
        }
        if !matched {
            sol.unmatched_zeros += 1;
        }
    }

    /// [`Self::match_roots`] at one α: whether a root there has the climb angle.
    fn match_at(
        &mut self,
        c: &Condition,
        (cell, runs): (usize, &CellRuns),
        alpha: f64,
        width: f64,
        tangency: bool,
        sol: &mut ConditionSolution,
    ) -> bool {
        self.solves += 1;
        let roots = self
            .mach
            .solve_affine_cell(c.airspeed_mps, alpha, c.beta_rad, c.turn_rate_radps, cell)
            .roots;
        let mut matched = false;
        for r in roots.iter().filter(|r| is_affine_root(r)) {
            let mut r = *r;
            self.mach.rehome(&mut r, runs);
            let r = &r;
            let gamma = climb_angle(r);
            if (gamma - c.climb_angle_rad).abs() <= ACCEPTED_RAD {
                matched = true;
                if tangency {
                    sol.folds.push(Fold {
                        cell: r.cell,
                        alpha_rad: alpha,
                        alpha_bracket_rad: width,
                        climb_angle_rad: gamma,
                        in_cell: r.status != RootStatus::OutsideCell,
                    });
                }
                sol.keep(ConditionRoot {
                    root: *r,
                    climb_angle_rad: gamma,
                });
            }
        }
        matched
    }
}
