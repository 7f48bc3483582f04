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
    /// A polished zero: |γ − G| at most this, rad.
    pub climb_tol_rad: f64,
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
            climb_tol_rad: 1e-12,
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
        let mut sol = ConditionSolution {
            trims: Vec::new(),
            rejected: Vec::new(),
            folds: Vec::new(),
            params: *p,
            solves: 0,
        };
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

    /// The search on one control cell over samples `range` of the `n` steps of α.
    fn solve_cell(
        &mut self,
        c: &Condition,
        p: &ConditionParams,
        cell: usize,
        range: std::ops::RangeInclusive<usize>,
        n: usize,
    ) -> ConditionSolution {
        self.solves = 0;
        let mut sol = ConditionSolution {
            trims: Vec::new(),
            rejected: Vec::new(),
            folds: Vec::new(),
            params: *p,
            solves: 0,
        };
        let (lo, hi) = p.alpha_range_rad;
        let alpha_at = |i: usize| lo + (hi - lo) * i as f64 / n as f64;
        let (mut prev, mut cur) = (Vec::new(), Vec::new());
        let (first, last) = (*range.start(), *range.end());
        self.samples(c, alpha_at(first), cell, &mut prev);
        // Per sample of `prev`, its branch's sample one step before (for dips).
        let mut before: Vec<Option<(f64, Sample)>> = vec![None; prev.len()];
        for i in first + 1..=last {
            let (a0, a1) = (alpha_at(i - 1), alpha_at(i));
            self.samples(c, a1, cell, &mut cur);
            let mut next_before = vec![None; cur.len()];
            if cur.len() == prev.len() {
                for (p, q) in self.scan(c, cell, (a0, &prev), (a1, &cur), &mut sol) {
                    if let Some(b) = before[p] {
                        self.dip(c, cell, b, (a0, prev[p]), (a1, cur[q]), &mut sol);
                    }
                    next_before[q] = Some((a0, prev[p]));
                }
            } else {
                self.split_at_fold(c, cell, (a0, &prev), (a1, &cur), &mut sol);
            }
            std::mem::swap(&mut prev, &mut cur);
            before = next_before;
        }
        sol.solves = self.solves;
        sol
    }

    /// Pairs the samples at both ends of an interval (same count) and polishes every sign
    /// change of γ − G; returns the pairing.
    fn scan(
        &mut self,
        c: &Condition,
        cell: usize,
        (a0, s0): (f64, &[Sample]),
        (a1, s1): (f64, &[Sample]),
        sol: &mut ConditionSolution,
    ) -> Vec<(usize, usize)> {
        let pairs = pair(s0, s1);
        for &(i, j) in &pairs {
            self.bracket(c, cell, (a0, s0[i]), (a1, s1[j]), sol);
        }
        pairs
    }

    /// Polishes the zero of γ − G between two samples of one branch, if their signs differ.
    fn bracket(
        &mut self,
        c: &Condition,
        cell: usize,
        (a0, s0): (f64, Sample),
        (a1, s1): (f64, Sample),
        sol: &mut ConditionSolution,
    ) {
        let (g0, g1) = (s0.gamma - c.climb_angle_rad, s1.gamma - c.climb_angle_rad);
        if !(g0 == 0.0 || (g0 < 0.0) != (g1 < 0.0) && g1 != 0.0) {
            return;
        }
        if let Some(r) = self.polish(c, cell, (a0, s0, g0), (a1, s1, g1)) {
            let target = if r.root.is_real() {
                &mut sol.trims
            } else {
                &mut sol.rejected
            };
            if !target.iter().any(|t| same_root(t, &r)) {
                target.push(r);
            }
        }
    }

    /// The branch's root at `a`: the one nearest `near` in e3.
    fn follow(&mut self, c: &Condition, cell: usize, a: f64, near: &Root) -> Option<Sample> {
        let mut buf = Vec::new();
        self.samples(c, a, cell, &mut buf);
        buf.into_iter()
            .min_by(|x, y| dist(&x.root, near).total_cmp(&dist(&y.root, near)))
    }

    /// Three samples of one branch with γ − G of one sign, the middle one nearest zero: the
    /// branch may touch or cross G between the outer two (two zeros within a step, or a
    /// tangency, as the book's 130 ft/s F-16 trim). Golden-section search for the extremum of
    /// γ − G on [a_l, a_r]; if it crosses zero, polish both zeros.
    fn dip(
        &mut self,
        c: &Condition,
        cell: usize,
        (al, sl): (f64, Sample),
        (am, sm): (f64, Sample),
        (ar, sr): (f64, Sample),
        sol: &mut ConditionSolution,
    ) {
        let g = |s: &Sample| s.gamma - c.climb_angle_rad;
        let (gl, gm, gr) = (g(&sl), g(&sm), g(&sr));
        let same = (gl < 0.0) == (gm < 0.0) && (gm < 0.0) == (gr < 0.0) && gm != 0.0;
        if !(same && gm.abs() < gl.abs() && gm.abs() < gr.abs()) {
            return;
        }
        // Minimise |γ − G| (the branch keeps one sign until it crosses).
        const INV_PHI: f64 = 0.618_033_988_749_894_8;
        let (mut lo, mut hi) = (al, ar);
        let mut best = (am, sm);
        let mut x1 = hi - INV_PHI * (hi - lo);
        let mut x2 = lo + INV_PHI * (hi - lo);
        let (Some(mut f1), Some(mut f2)) = (
            self.follow(c, cell, x1, &sm.root),
            self.follow(c, cell, x2, &sm.root),
        ) else {
            return;
        };
        for _ in 0..25 {
            for (x, f) in [(x1, f1), (x2, f2)] {
                if (g(&f) < 0.0) != (gm < 0.0) {
                    // Crossed: a zero on each side of x.
                    self.bracket(c, cell, (al, sl), (x, f), sol);
                    self.bracket(c, cell, (x, f), (ar, sr), sol);
                    return;
                }
                if g(&f).abs() < g(&best.1).abs() {
                    best = (x, f);
                }
            }
            if hi - lo < 1e-7 {
                break;
            }
            if g(&f1).abs() < g(&f2).abs() {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - INV_PHI * (hi - lo);
                let Some(f) = self.follow(c, cell, x1, &f2.root) else {
                    return;
                };
                f1 = f;
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + INV_PHI * (hi - lo);
                let Some(f) = self.follow(c, cell, x2, &f1.root) else {
                    return;
                };
                f2 = f;
            }
        }
        let _ = best;
    }

    /// The count of real roots changes in (a0, a1): bisect to the change, scan the part on
    /// the side of `s0` with its own pairing, report the fold, and scan on.
    fn split_at_fold(
        &mut self,
        c: &Condition,
        cell: usize,
        (a0, s0): (f64, &[Sample]),
        (a1, s1): (f64, &[Sample]),
        sol: &mut ConditionSolution,
    ) {
        let (mut l, mut r) = (a0, a1);
        let (mut sl, mut sr) = (s0.to_vec(), s1.to_vec());
        let mut mid = Vec::new();
        for _ in 0..40 {
            if r - l < 1e-6 {
                break;
            }
            let m = 0.5 * (l + r);
            self.samples(c, m, cell, &mut mid);
            if mid.len() == sl.len() {
                l = m;
                std::mem::swap(&mut sl, &mut mid);
            } else if mid.len() == sr.len() {
                r = m;
                std::mem::swap(&mut sr, &mut mid);
            } else {
                // A third count: two events in the interval; keep the left one.
                r = m;
                std::mem::swap(&mut sr, &mut mid);
            }
        }
        let _ = self.scan(c, cell, (a0, s0), (l, &sl), sol);
        let _ = self.scan(c, cell, (r, &sr), (a1, s1), sol);
        // The merging pair: the roots of the richer side nearest each other.
        let left_rich = sl.len() > sr.len();
        let rich = if left_rich { &sl } else { &sr };
        let Some((i, j)) = closest_pair(rich) else {
            return;
        };
        let (ri, rj) = (rich[i], rich[j]);
        let in_cell = ri.root.status != RootStatus::OutsideCell;
        sol.folds.push(Fold {
            cell: cell as u8,
            alpha_rad: 0.5 * (l + r),
            alpha_bracket_rad: r - l,
            climb_angle_rad: 0.5 * (ri.gamma + rj.gamma),
            in_cell,
        });
        // γ − G of opposite signs on the merging pair next to the fold: one of the two
        // crosses G between there and the fold, where α is a poor parameter (the roots
        // separate like the square root of the distance to the fold). Straight and level
        // flight at small α sits there: θ = α ≈ 0 is where the pair ±θ meets.
        let g = |x: &Sample| x.gamma - c.climb_angle_rad;
        if (g(&ri) < 0.0) == (g(&rj) < 0.0) {
            return;
        }
        let lower = g(&ri) < g(&rj);
        let fold_sign = (g(&ri) + g(&rj)) < 0.0;
        // The member of the pair whose sign differs from the fold's crosses; bisect on α
        // between the real side (that member) and the fold (the fold's sign), taking the
        // member by its rank in γ within the merging pair.
        let crosses_lower = (g(if lower { &ri } else { &rj }) < 0.0) != fold_sign;
        let (mut near, mut far) = if left_rich { (l, r) } else { (r, l) };
        let mut found: Option<Sample> = None;
        let mut buf = Vec::new();
        for _ in 0..80 {
            let m = 0.5 * (near + far);
            if m == near || m == far {
                break;
            }
            self.samples(c, m, cell, &mut buf);
            let pair = (buf.len() == rich.len())
                .then(|| closest_pair(&buf))
                .flatten();
            let Some((p, q)) = pair else {
                far = m; // complex side: the fold's sign
                continue;
            };
            let (lo, hi) = if buf[p].gamma < buf[q].gamma {
                (p, q)
            } else {
                (q, p)
            };
            let s = buf[if crosses_lower { lo } else { hi }];
            if (g(&s) < 0.0) == fold_sign {
                far = m;
            } else {
                near = m;
            }
            found = Some(s);
            if g(&s).abs() <= c.climb_angle_rad.abs().max(1.0) * 1e-13 {
                break;
            }
        }
        if let Some(s) = found.filter(|s| g(s).abs() <= 1e-9) {
            let r = ConditionRoot {
                root: s.root,
                climb_angle_rad: s.gamma,
            };
            if r.root.is_real() {
                sol.trims.push(r);
            } else {
                sol.rejected.push(r);
            }
        }
    }

    /// Safeguarded regula falsi (Illinois) on α between two samples of one branch; each
    /// evaluation takes the root nearest the branch's last known e3.
    fn polish(
        &mut self,
        c: &Condition,
        cell: usize,
        (mut a0, mut s0, mut g0): (f64, Sample, f64),
        (mut a1, mut s1, mut g1): (f64, Sample, f64),
    ) -> Option<ConditionRoot> {
        let mut buf = Vec::new();
        let mut side = 0i32;
        let mut best = if g0.abs() < g1.abs() {
            (a0, s0, g0)
        } else {
            (a1, s1, g1)
        };
        for it in 0..100 {
            if best.2.abs() <= 1e-12 || (a1 - a0).abs() < 1e-14 {
                break;
            }
            let mut a = if it % 4 == 3 {
                0.5 * (a0 + a1)
            } else {
                a1 - g1 * (a1 - a0) / (g1 - g0)
            };
            if !(a > a0.min(a1) && a < a0.max(a1)) {
                a = 0.5 * (a0 + a1);
            }
            self.samples(c, a, cell, &mut buf);
            // The branch's root at `a`: nearest to the interpolated e3 of the bracket.
            let t = (a - a0) / (a1 - a0);
            let guess: [f64; 3] =
                std::array::from_fn(|k| s0.root.e3[k] * (1.0 - t) + s1.root.e3[k] * t);
            let s = *buf.iter().min_by(|x, y| {
                let dx: f64 = (0..3).map(|k| (x.root.e3[k] - guess[k]).powi(2)).sum();
                let dy: f64 = (0..3).map(|k| (y.root.e3[k] - guess[k]).powi(2)).sum();
                dx.total_cmp(&dy)
            })?;
            let g = s.gamma - c.climb_angle_rad;
            if g.abs() < best.2.abs() {
                best = (a, s, g);
            }
            if (g < 0.0) == (g1 < 0.0) {
                (a1, s1, g1) = (a, s, g);
                if side == 1 {
                    g0 *= 0.5;
                }
                side = 1;
            } else {
                (a0, s0, g0) = (a, s, g);
                if side == -1 {
                    g1 *= 0.5;
                }
                side = -1;
            }
        }
        let (_, s, g) = best;
        (g.abs() <= 1e-9).then_some(ConditionRoot {
            root: s.root,
            climb_angle_rad: s.gamma,
        })
    }
}

/// One root found twice (by neighbouring intervals or overlapping tasks).
fn same_root(a: &ConditionRoot, b: &ConditionRoot) -> bool {
    a.root.cell == b.root.cell
        && (a.root.alpha_rad - b.root.alpha_rad).abs() < 1e-9
        && dist(&a.root, &b.root) < 1e-12
}

/// The two samples nearest each other in e3.
fn closest_pair(s: &[Sample]) -> Option<(usize, usize)> {
    let mut best = (f64::INFINITY, 0, 0);
    for i in 0..s.len() {
        for j in 0..i {
            let d = dist(&s[i].root, &s[j].root);
            if d < best.0 {
                best = (d, i, j);
            }
        }
    }
    best.0.is_finite().then_some((best.1, best.2))
}

/// Pairs the samples of two neighbouring α by nearest e3 (greedy on sorted distances).
fn pair(s0: &[Sample], s1: &[Sample]) -> Vec<(usize, usize)> {
    let mut d: Vec<(f64, usize, usize)> = Vec::with_capacity(s0.len() * s1.len());
    for (i, a) in s0.iter().enumerate() {
        for (j, b) in s1.iter().enumerate() {
            d.push((dist(&a.root, &b.root), i, j));
        }
    }
    d.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut u0, mut u1) = (vec![false; s0.len()], vec![false; s1.len()]);
    let mut out = Vec::new();
    for (_, i, j) in d {
        if !u0[i] && !u1[j] {
            u0[i] = true;
            u1[j] = true;
            out.push((i, j));
        }
    }
    out
}
