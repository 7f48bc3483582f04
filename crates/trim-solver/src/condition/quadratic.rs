//! Conditions of models with a term quadratic in a deflection (an induced drag k·C_L² whose
//! C_L holds an elevator term): the closed form takes the controls affinely, so each solve is
//! of the model with δ² replaced by its tangent 2p·δ − p² (`trim_model`'s
//! `table_quadratic.rs`), and each root is iterated p ← δ until the tangent is taken at the
//! root's own deflection, where the tangent model is the full one. Why no trim is lost, and
//! the hypothesis that takes: docs/paper-notes.md, "Terms quadratic in a deflection".

use super::{
    same_root, Condition, ConditionParams, ConditionRoot, ConditionSolution, ConditionSolver,
};
use crate::model::Aircraft;
use crate::tangent::{deflections, gap, is_followed, seed_of_cell, CONVERGED_RAD, MAX_STEPS};
use crate::trim::{Root, RootStatus};

/// The points the tangent is first taken at: one per control cell at Mach `mach`
/// ([`seed_of_cell`]), each once.
pub(crate) fn seeds(ac: &Aircraft, mach: f64) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = Vec::new();
    for cell in 0..ac.cell_count() {
        let s = seed_of_cell(ac, cell, mach);
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// A tangent solve: the tangent model at the deflections, over an α window, its counts added
/// to the running solution.
type TangentSolve<'s> =
    dyn Fn([f64; 3], (f64, f64), &mut ConditionSolution) -> ConditionSolution + 's;

impl ConditionSolver<'_> {
    /// Every trim at `c` of a model with quadratic terms: each seed's tangent model solved,
    /// then each of its roots followed through tangent solves at its own deflections until
    /// they agree to [`CONVERGED_RAD`]. Roots that do not converge in [`MAX_STEPS`] are kept
    /// among the rejected as [`RootStatus::ResidualTooLarge`].
    pub(super) fn solve_iterated(
        &mut self,
        c: &Condition,
        p: &ConditionParams,
    ) -> ConditionSolution {
        let sol = solve_iterated(self.mach.aircraft(), self.parallel, c, p);
        self.solves = sol.solves;
        sol
    }
}

fn solve_iterated(
    ac: &Aircraft,
    parallel: bool,
    c: &Condition,
    p: &ConditionParams,
) -> ConditionSolution {
    let mut out = ConditionSolution::empty(p);
    // `window`: the α range to search, the whole of `p`'s for the seeds.
    let solve_at = |at: [f64; 3], window: (f64, f64), out: &mut ConditionSolution| {
        let lin = ac.linearised_at(at);
        let params = ConditionParams {
            alpha_range_rad: window,
            ..*p
        };
        let sol = ConditionSolver::new(&lin)
            .parallel(parallel)
            .solve_affine(c, &params);
        out.solves += sol.solves;
        out.unresolved_rad = out.unresolved_rad.max(sol.unresolved_rad);
        out.unmatched_zeros += sol.unmatched_zeros;
        for f in &sol.folds {
            if !out
                .folds
                .iter()
                .any(|g| g.cell == f.cell && (g.alpha_rad - f.alpha_rad).abs() < 1e-6)
            {
                out.folds.push(*f);
            }
        }
        sol
    };
    for seed in seeds(ac, ac.mach(c.airspeed_mps)) {
        let sol = solve_at(seed, p.alpha_range_rad, &mut out);
        let roots: Vec<ConditionRoot> = sol.trims.iter().chain(&sol.rejected).copied().collect();
        for r0 in roots {
            if !is_followed(&r0.root) {
                out.keep(r0);
                continue;
            }
            follow(r0, seed, p.alpha_range_rad, &mut out, &solve_at);
        }
    }
    out.trims
        .sort_by(|a, b| a.root.alpha_rad.total_cmp(&b.root.alpha_rad));
    out
}

/// Half the α window a followed root is looked for in, rad: a step moves it by the change of
/// the tangent, (δ − p)² times the quadratic term (1e-5 rad on the 737 from a seed 0.15 rad
/// away). Where the window holds no root of the cell the whole range is searched.
const FOLLOW_WINDOW_RAD: f64 = 0.02;

/// Follows one root from the tangent model at `at`: the nearest root (same cell) of the
/// tangent model at its deflections, until they agree; then kept (a trim when its status on
/// the full model is real).
fn follow(
    mut r: ConditionRoot,
    mut at: [f64; 3],
    range: (f64, f64),
    out: &mut ConditionSolution,
    solve_at: &TangentSolve<'_>,
) {
    for _ in 0..MAX_STEPS {
        let d = deflections(&r.root);
        if gap(d, at) <= CONVERGED_RAD {
            if !out
                .trims
                .iter()
                .chain(&out.rejected)
                .any(|t| same_root(t, &r))
            {
                out.keep(r);
            }
            return;
        }
        // Already found from another seed: the same fixed point.
        if out.trims.iter().any(|t| near(&t.root, &r.root, 1e-6)) {
            return;
        }
        at = d;
        let a = r.root.alpha_rad;
        let window = (
            (a - FOLLOW_WINDOW_RAD).max(range.0),
            (a + FOLLOW_WINDOW_RAD).min(range.1),
        );
        let nearest = |sol: &ConditionSolution| {
            sol.trims
                .iter()
                .chain(&sol.rejected)
                .filter(|x| x.root.cell == r.root.cell && is_followed(&x.root))
                .min_by(|a, b| distance(&a.root, &r.root).total_cmp(&distance(&b.root, &r.root)))
                .copied()
        };
        let next =
            nearest(&solve_at(at, window, out)).or_else(|| nearest(&solve_at(at, range, out)));
        match next {
            Some(n) => r = n,
            None => return,
        }
    }
    let mut r = r;
    if r.root.status == RootStatus::Real {
        r.root.status = RootStatus::ResidualTooLarge;
    }
    out.keep(r);
}

/// Distance between two roots in α and e3.
fn distance(a: &Root, b: &Root) -> f64 {
    (a.alpha_rad - b.alpha_rad).powi(2) + (0..3).map(|k| (a.e3[k] - b.e3[k]).powi(2)).sum::<f64>()
}

fn near(a: &Root, b: &Root, tol: f64) -> bool {
    a.cell == b.cell && distance(a, b) < tol * tol
}
