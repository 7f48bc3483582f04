//! Every trim at a flight condition an engineer names: airspeed, altitude (in the aircraft's
//! air), climb angle γ, turn rate ψ̇ and sideslip β.
//!
//! At fixed (‖v‖, β, ψ̇, α) the Mach closed form's equations are two quadratics on the unit
//! sphere of e3 ([`crate::mach`]); the climb angle G cuts the sphere in a circle, and the two
//! quadratics have a common root on that circle exactly where a resultant vanishes. So the
//! trims of a control cell at the condition are the zeros of one scalar function R(α)
//! (`resultant.rs`; in straight flight the simpler `straight.rs`), smooth between the model's
//! α breakpoints: no branches to follow, no
//! folds of a one-parameter family to find. On each smooth piece R is resolved by a Chebyshev
//! series (its coefficients decay to the noise floor, or the piece is split); every point
//! where the series is not proven to stay away from zero by more than its error bound is
//! examined on R itself (`cheb.rs`): sign changes are refined to the last bits of α, and
//! where R keeps its sign but comes within the bound of zero its least |R| is located (a
//! tangency: two trims merging). Each zero is matched to the closed form's root at that α
//! (climb angle G within 1e-9 rad), which is checked on its cell and the full equations of
//! motion. What this guarantees is in docs/paper-notes.md ("solve condition").

use nalgebra::Vector3;

mod cheb;
mod circle_match;
mod quadratic;
mod resultant;
mod scan;
mod straight;

use crate::mach::MachSolver;
use crate::model::{airflow_direction, AeroCoeffs, Aircraft};
use crate::trim::{Root, RootStatus};

/// The condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    /// ‖v‖, m/s.
    pub airspeed_mps: f64,
    /// Climb angle γ (flight-path angle, positive up), rad.
    pub climb_angle_rad: f64,
    /// Heading rate ψ̇, rad/s (positive turning right).
    pub turn_rate_radps: f64,
    /// Sideslip β, rad.
    pub beta_rad: f64,
}

/// Where α is searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConditionParams {
    /// α range searched, rad.
    pub alpha_range_rad: (f64, f64),
    /// Widest piece of α one Chebyshev series covers, rad (the model's α breakpoints split
    /// the range too). Smaller pieces cost more evaluations, never completeness: a piece the
    /// series does not resolve is split anyway.
    pub piece_rad: f64,
}

/// Degrees beyond a tabular model's end breakpoints that the search goes (the book's 130 ft/s
/// trim has α = 45.6°, past the F-16's last breakpoint at 45°).
pub const EXTRAPOLATION_MARGIN_DEG: f64 = 5.0;

impl ConditionParams {
    /// The model's α range: its α breakpoints (widened by [`EXTRAPOLATION_MARGIN_DEG`] when
    /// its tables extrapolate), or [−0.6, 1.6] rad for the paper's analytic fighters (their
    /// tabulated range). Pieces of at most 0.1 rad.
    pub fn for_model(ac: &Aircraft) -> Self {
        let margin = EXTRAPOLATION_MARGIN_DEG.to_radians();
        // The α the data cover (an imported model's clamped tables reach the whole circle),
        // widened where the tables answer beyond it.
        let range = match ac.tabular().and_then(|t| t.axis_range(0).map(|r| (t, r))) {
            Some((t, (lo, hi))) if t.extrapolates() => (lo - margin, hi + margin),
            Some((_, r)) => r,
            None => (-0.6, 1.6),
        };
        Self {
            alpha_range_rad: range,
            piece_rad: 0.1,
        }
    }
}

/// One root found at the condition: a trim when its status is [`RootStatus::Real`], otherwise
/// a root with γ = G that is no trim (outside its control cell, or not confirmed by the EOM).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConditionRoot {
    /// The root of the closed form at the polished α.
    pub root: Root,
    /// Its climb angle, rad.
    pub climb_angle_rad: f64,
}

/// Where two trims of one cell at this condition merge: a tangency of the climb angle, γ − G
/// touching zero without crossing (a fold of the trim set as the condition varies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fold {
    /// Control cell.
    pub cell: u8,
    /// α of the tangency, rad.
    pub alpha_rad: f64,
    /// Width of the final golden-section bracket, rad.
    pub alpha_bracket_rad: f64,
    /// Climb angle of the merged root there, rad.
    pub climb_angle_rad: f64,
    /// Whether the merged root's deflection lies in its cell (a fold of the model itself).
    pub in_cell: bool,
}

/// Everything found at a condition.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionSolution {
    /// Trims (status real), by α.
    pub trims: Vec<ConditionRoot>,
    /// Roots with γ = G that are no trims, each with its status.
    pub rejected: Vec<ConditionRoot>,
    /// Tangencies met along α.
    pub folds: Vec<Fold>,
    /// The α range searched.
    pub params: ConditionParams,
    /// Closed-form evaluations spent (of the condition function and of the Mach solve).
    pub solves: usize,
    /// Total width of α (rad) where no Chebyshev series resolved the condition function
    /// (pieces of 1e-3 rad on which the model is not smooth, or not defined in places): there
    /// only its sign changes on a grid of 64 samples were searched. Zero for the built-in
    /// models on every condition the tests try.
    pub unresolved_rad: f64,
    /// Zeros of the condition function at which the closed form has no root with the climb
    /// angle (a common root of the quadratics off the circle, or a root the closed form did
    /// not converge on).
    pub unmatched_zeros: usize,
}

impl ConditionSolution {
    /// Nothing found yet, over `params`.
    pub fn empty(params: &ConditionParams) -> Self {
        Self {
            trims: Vec::new(),
            rejected: Vec::new(),
            folds: Vec::new(),
            params: *params,
            solves: 0,
            unresolved_rad: 0.0,
            unmatched_zeros: 0,
        }
    }

    /// Adds what one (cell, piece) task found: each root and fold once (neighbouring pieces
    /// can find one at their common end), the counts summed.
    fn absorb(&mut self, part: ConditionSolution) {
        for (from, to) in [
            (part.trims, &mut self.trims),
            (part.rejected, &mut self.rejected),
        ] {
            for r in from {
                if !to.iter().any(|t| same_root(t, &r)) {
                    to.push(r);
                }
            }
        }
        for f in part.folds {
            if !self
                .folds
                .iter()
                .any(|g| g.cell == f.cell && (g.alpha_rad - f.alpha_rad).abs() < 1e-6)
            {
                self.folds.push(f);
            }
        }
        self.solves += part.solves;
        self.unresolved_rad += part.unresolved_rad;
        self.unmatched_zeros += part.unmatched_zeros;
    }

    /// Keeps a root found at the condition: among the trims when it is one, else among the
    /// rejected; once (neighbouring intervals and overlapping tasks can find it twice).
    pub(crate) fn keep(&mut self, r: ConditionRoot) {
        let target = if r.root.is_real() {
            &mut self.trims
        } else {
            &mut self.rejected
        };
        if !target.iter().any(|t| same_root(t, &r)) {
            target.push(r);
        }
    }
}

fn is_affine_root(r: &Root) -> bool {
    matches!(
        r.status,
        RootStatus::Real | RootStatus::OutsideCell | RootStatus::ResidualTooLarge
    )
}

fn climb_angle(r: &Root) -> f64 {
    let v = airflow_direction(r.alpha_rad, r.beta_rad);
    (-v.dot(&Vector3::from(r.e3))).clamp(-1.0, 1.0).asin()
}

fn dist(a: &Root, b: &Root) -> f64 {
    (0..3).map(|k| (a.e3[k] - b.e3[k]).powi(2)).sum::<f64>()
}

/// Solves one condition.
pub struct ConditionSolver<'a> {
    mach: MachSolver<'a>,
    solves: usize,
    /// The current piece [a, b] and the coefficients at its ends, when they are affine in α
    /// there.
    affine: Option<(f64, f64, AeroCoeffs, AeroCoeffs)>,
    /// The divisor of every value of R on the current task (`resultant.rs`): the power of
    /// the coefficients' norm at its first point.
    scale: Option<f64>,
    /// Whether one solve spreads its (cell, piece) tasks over the rayon pool.
    parallel: bool,
}

impl<'a> ConditionSolver<'a> {
    /// A solver for `ac` (its air is the altitude's: see [`Aircraft::at_altitude`]) that
    /// spreads each solve over the current rayon pool.
    pub fn new(ac: &'a Aircraft) -> Self {
        Self {
            mach: MachSolver::new(ac),
            solves: 0,
            affine: None,
            scale: None,
            parallel: true,
        }
    }

    /// The same solver, each solve on the calling thread alone when `parallel` is false (for
    /// callers that already run conditions in parallel, such as a sweep's lines) or spread
    /// over the current rayon pool (the default). The answer does not depend on it: the tasks
    /// are merged in the same order.
    pub fn parallel(mut self, parallel: bool) -> Self {
        self.parallel = parallel;
        self
    }

    /// Every trim at `c` over `p`'s α range. A model with terms quadratic in a deflection is
    /// solved through tangent models iterated to each root's deflections (`quadratic.rs`).
    pub fn solve(&mut self, c: &Condition, p: &ConditionParams) -> ConditionSolution {
        if self.mach.aircraft().has_quadratic_terms() {
            return self.solve_iterated(c, p);
        }
        self.solve_affine(c, p)
    }

    /// Every trim at `c` of the model as the closed form takes it (quadratic terms as their
    /// tangent at [`Aircraft::linearised_at_rad`]).
    fn solve_affine(&mut self, c: &Condition, p: &ConditionParams) -> ConditionSolution {
        self.solves = 0;
        let mut sol = ConditionSolution::empty(p);
        // α is an angle: a range wider than a turn (a model whose breakpoints run to ±1e6)
        // is searched over one turn.
        let (lo, hi) = p.alpha_range_rad;
        let (lo, hi) = (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI));
        let valid = [
            c.airspeed_mps,
            c.climb_angle_rad,
            c.turn_rate_radps,
            c.beta_rad,
            lo,
            hi,
            p.piece_rad,
        ]
        .iter()
        .all(|x| x.is_finite())
            && c.airspeed_mps > 0.0
            && c.climb_angle_rad.abs() <= MAX_CLIMB_ANGLE_RAD
            && hi > lo
            && p.piece_rad >= MIN_PIECE_RAD;
        if !valid {
            return sol;
        }
        // The cells are independent, and so are the pieces: each (cell, piece) a task, taken
        // by the rayon pool's threads (each with its own closed-form solver), merged in task
        // order.
        // One cell per run of cells that share their coefficients at this Mach (the rest
        // would find the same roots); a root lying in another cell of its run is that cell's.
        let ac = self.mach.aircraft();
        let runs = ac.cell_runs(ac.mach(c.airspeed_mps));
        let pieces = pieces(ac, (lo, hi), p.piece_rad);
        let tasks: Vec<(usize, (f64, f64))> = runs
            .canonical()
            .flat_map(|cell| pieces.iter().map(move |&piece| (cell, piece)))
            .collect();
        let runs = &runs;
        let groups = (2 * rayon::current_num_threads()).min(tasks.len());
        let parts: Vec<ConditionSolution> = if groups > 1 && self.parallel {
            use rayon::prelude::*;
            // Interleaved groups of tasks (neighbouring pieces cost alike), one closed-form
            // solver each: setting one up costs about as much as a task.
            let tasks = &tasks;
            let mut parts: Vec<(usize, ConditionSolution)> = (0..groups)
                .into_par_iter()
                .flat_map_iter(|g| {
                    let mut solver = ConditionSolver::new(ac).parallel(false);
                    (g..tasks.len())
                        .step_by(groups)
                        .map(|i| {
                            let (cell, piece) = tasks[i];
                            (i, solver.solve_piece(c, p, cell, piece, runs))
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            parts.sort_by_key(|(i, _)| *i);
            parts.into_iter().map(|(_, s)| s).collect()
        } else {
            tasks
                .iter()
                .map(|&(cell, piece)| self.solve_piece(c, p, cell, piece, runs))
                .collect()
        };
        for part in parts {
            sol.absorb(part);
        }
        sol.trims
            .sort_by(|a, b| a.root.alpha_rad.total_cmp(&b.root.alpha_rad));
        self.solves = sol.solves;
        sol
    }
}

/// Steepest climb or dive searched, rad: within 1e-4 rad of vertical the circle of attitudes
/// with that climb angle shrinks to a point and the condition function loses its precision
/// (at 1e-4 it still finds the F-16's two steep trims; at 3e-7 it finds none).
pub const MAX_CLIMB_ANGLE_RAD: f64 = std::f64::consts::FRAC_PI_2 - 1e-4;

/// Narrowest piece a caller may ask for, rad.
pub const MIN_PIECE_RAD: f64 = 1e-3;

/// [lo, hi] cut at the model's α breakpoints (where its tables have corners), each part in
/// equal pieces of at most `piece_rad`.
fn pieces(ac: &Aircraft, (lo, hi): (f64, f64), piece_rad: f64) -> Vec<(f64, f64)> {
    let mut cuts = vec![lo];
    if let Some(bp) = ac.tabular().and_then(|t| t.alpha_breakpoints()) {
        cuts.extend(bp.iter().copied().filter(|&x| x > lo && x < hi));
    }
    cuts.push(hi);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let k = ((b - a) / piece_rad).ceil().max(1.0) as usize;
        for i in 0..k {
            let x0 = a + (b - a) * i as f64 / k as f64;
            let x1 = if i + 1 == k {
                b
            } else {
                a + (b - a) * (i + 1) as f64 / k as f64
            };
            out.push((x0, x1));
        }
    }
    out
}

/// One root found twice (by neighbouring intervals or overlapping tasks).
fn same_root(a: &ConditionRoot, b: &ConditionRoot) -> bool {
    a.root.cell == b.root.cell
        && (a.root.alpha_rad - b.root.alpha_rad).abs() < 1e-9
        && dist(&a.root, &b.root) < 1e-12
}
