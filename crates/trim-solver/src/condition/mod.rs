//! Every trim at a flight condition an engineer names: airspeed, altitude (in the aircraft's
//! air), climb angle γ, turn rate ψ̇ and sideslip β.
//!
//! At fixed (‖v‖, β, ψ̇) the Mach closed form ([`crate::mach`]) gives, for each α, every e3 of
//! each control cell; the climb angle of a root is γ = asin(−v̂(α, β)·e3) (e3 points down, so
//! the vertical speed is −v·e3). The trims at the condition are the zeros of γ(α) − G along
//! every branch of real roots. We sample α on a grid over the model's range, pair the real
//! roots of neighbouring samples by nearest e3, bracket each change of sign of γ − G on a
//! branch, and polish it by safeguarded regula falsi on α (each evaluation a closed-form
//! solve), then check the trim on the full equations of motion.
//!
//! Where the number of real roots changes between two samples, two roots meet (a fold of this
//! one-parameter family): the change is located by bisection and reported, and the two roots
//! that meet are kept apart up to it, so a zero of γ − G between the last sample and the fold
//! is still bracketed. What guarantees completeness, and what does not, is in
//! docs/paper-notes.md ("solve condition"): every zero is found whose branch has a sign change
//! between two samples on which the branch exists; two zeros closer than one grid step on the
//! same branch (an even number of sign changes) can be missed, and so can a branch that is
//! born and dies between two samples.

use nalgebra::Vector3;

mod scan;

use crate::mach::MachSolver;
use crate::model::{airflow_direction, Aircraft};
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

/// How α is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConditionParams {
    /// α range searched, rad.
    pub alpha_range_rad: (f64, f64),
    /// Sample spacing, rad.
    pub step_rad: f64,
}

/// Degrees beyond a tabular model's end breakpoints that the search goes (the book's 130 ft/s
/// trim has α = 45.6°, past the F-16's last breakpoint at 45°).
pub const EXTRAPOLATION_MARGIN_DEG: f64 = 5.0;

impl ConditionParams {
    /// The model's α range: its α breakpoints (widened by [`EXTRAPOLATION_MARGIN_DEG`] when
    /// its tables extrapolate), or [−0.6, 1.6] rad for the paper's analytic fighters (their
    /// tabulated range). Samples every 1°.
    pub fn for_model(ac: &Aircraft) -> Self {
        let margin = EXTRAPOLATION_MARGIN_DEG.to_radians();
        let range = match ac
            .tabular()
            .and_then(|t| t.alpha_breakpoints().map(|bp| (t, bp)))
        {
            Some((t, bp)) if t.extrapolates() => (bp[0] - margin, bp[bp.len() - 1] + margin),
            Some((_, bp)) => (bp[0], bp[bp.len() - 1]),
            None => (-0.6, 1.6),
        };
        Self {
            alpha_range_rad: range,
            step_rad: 1f64.to_radians(),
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

/// Where two real roots of one cell meet as α varies (a fold of the family at this
/// condition): real on one side, a complex pair on the other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fold {
    /// Control cell.
    pub cell: u8,
    /// α of the fold (midpoint of the final bracket), rad.
    pub alpha_rad: f64,
    /// Width of the final bracket, rad.
    pub alpha_bracket_rad: f64,
    /// Climb angle of the merging roots there, rad.
    pub climb_angle_rad: f64,
    /// Whether the merging roots' deflection lies in their cell (a fold of the model itself).
    pub in_cell: bool,
}

/// Everything found at a condition.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionSolution {
    /// Trims (status real), by α.
    pub trims: Vec<ConditionRoot>,
    /// Roots with γ = G that are no trims, each with its status.
    pub rejected: Vec<ConditionRoot>,
    /// Folds met along α.
    pub folds: Vec<Fold>,
    /// The α range searched.
    pub params: ConditionParams,
    /// Closed-form solves spent.
    pub solves: usize,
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
        }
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

/// A real root of a cell's affine model (in the cell or not) with its climb angle.
#[derive(Debug, Clone, Copy)]
struct Sample {
    root: Root,
    gamma: f64,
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
}

impl<'a> ConditionSolver<'a> {
    /// A solver for `ac` (its air is the altitude's: see [`Aircraft::at_altitude`]).
    pub fn new(ac: &'a Aircraft) -> Self {
        Self {
            mach: MachSolver::new(ac),
            solves: 0,
        }
    }

    fn samples(&mut self, c: &Condition, alpha: f64, cell: usize, out: &mut Vec<Sample>) {
        self.solves += 1;
        let sol = self
            .mach
            .solve_cell(c.airspeed_mps, alpha, c.beta_rad, c.turn_rate_radps, cell);
        out.clear();
        for r in sol.roots.iter().filter(|r| is_affine_root(r)) {
            out.push(Sample {
                root: *r,
                gamma: climb_angle(r),
            });
        }
    }

    /// Every trim at `c` over `p`'s α range.
    pub fn solve(&mut self, c: &Condition, p: &ConditionParams) -> ConditionSolution {
        self.solves = 0;
        let mut sol = ConditionSolution::empty(p);
        let (lo, hi) = p.alpha_range_rad;
        let valid = [
            c.airspeed_mps,
            c.climb_angle_rad,
            c.turn_rate_radps,
            c.beta_rad,
            lo,
            hi,
            p.step_rad,
        ]
        .iter()
        .all(|x| x.is_finite())
            && c.airspeed_mps > 0.0
            && hi > lo
            && p.step_rad > 0.0;
        if !valid {
            return sol;
        }
        // The cells are independent: each on its own thread when there are several (each
        // thread with its own closed-form solver), merged in cell order.
        let ac = self.mach.aircraft();
        let cells = ac.cell_count();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        // Tasks: each cell's α range in `pieces` parts that overlap by one sample (so a dip at
        // a joint is seen; what two tasks both find is kept once below).
        let (lo, hi) = p.alpha_range_rad;
        let n = ((hi - lo) / p.step_rad).ceil().max(1.0) as usize;
        let pieces = if threads > 1 { (2 * threads).min(n) } else { 1 };
        let tasks: Vec<(usize, usize, usize)> = (0..cells)
            .flat_map(|cell| {
                (0..pieces).map(move |k| {
                    let (a, b) = (k * n / pieces, (k + 1) * n / pieces);
                    (cell, a.saturating_sub(1), b)
                })
            })
            .collect();
        let parts: Vec<ConditionSolution> = if tasks.len() > 1 && threads > 1 {
            let next = std::sync::atomic::AtomicUsize::new(0);
            let (next, tasks) = (&next, &tasks);
            let mut parts: Vec<(usize, ConditionSolution)> = std::thread::scope(|scope| {
                let handles: Vec<_> = (0..threads.min(tasks.len()))
                    .map(|_| {
                        scope.spawn(move || {
                            let mut solver = ConditionSolver::new(ac);
                            let mut done = Vec::new();
                            loop {
                                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                                let Some(&(cell, a, b)) = tasks.get(i) else {
                                    break;
                                };
                                done.push((i, solver.solve_cell(c, p, cell, a..=b, n)));
                            }
                            done
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| h.join().expect("a condition thread does not panic"))
                    .collect()
            });
            parts.sort_by_key(|(i, _)| *i);
            parts.into_iter().map(|(_, s)| s).collect()
        } else {
            tasks
                .iter()
                .map(|&(cell, a, b)| self.solve_cell(c, p, cell, a..=b, n))
                .collect()
        };
        let mut solves = 0;
        for part in parts {
            for (from, to) in [
                (part.trims, &mut sol.trims),
                (part.rejected, &mut sol.rejected),
            ] {
                for r in from {
                    if !to.iter().any(|t| same_root(t, &r)) {
                        to.push(r);
                    }
                }
            }
            for f in part.folds {
                if !sol
                    .folds
                    .iter()
                    .any(|g| g.cell == f.cell && (g.alpha_rad - f.alpha_rad).abs() < 1e-6)
                {
                    sol.folds.push(f);
                }
            }
            solves += part.solves;
        }
        self.solves = solves;
        sol.trims
            .sort_by(|a, b| a.root.alpha_rad.total_cmp(&b.root.alpha_rad));
        sol.solves = self.solves;
        sol
    }
}

/// One root found twice (by neighbouring intervals or overlapping tasks).
fn same_root(a: &ConditionRoot, b: &ConditionRoot) -> bool {
    a.root.cell == b.root.cell
        && (a.root.alpha_rad - b.root.alpha_rad).abs() < 1e-9
        && dist(&a.root, &b.root) < 1e-12
}
