//! The search along α on one control cell: samples paired by nearest e3, sign changes of
//! γ − G polished, dips of |γ − G| searched, folds located (docs/paper-notes.md).

use super::{
    dist, Condition, ConditionParams, ConditionRoot, ConditionSolution, ConditionSolver, Fold,
    Sample,
};
use crate::trim::{Root, RootStatus};

/// Polishing stops once |γ − G| is this small, rad.
const POLISHED_RAD: f64 = 1e-12;
/// A zero is kept when |γ − G| is at most this after polishing, rad (the trim's EOM check
/// follows).
const ACCEPTED_RAD: f64 = 1e-9;

impl ConditionSolver<'_> {
    /// The search on one control cell over samples `range` of the `n` steps of α.
    pub(super) fn solve_cell(
        &mut self,
        c: &Condition,
        p: &ConditionParams,
        cell: usize,
        range: std::ops::RangeInclusive<usize>,
        n: usize,
    ) -> ConditionSolution {
        self.solves = 0;
        let mut sol = ConditionSolution::empty(p);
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
            sol.keep(r);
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
        if let Some(s) = found.filter(|s| g(s).abs() <= ACCEPTED_RAD) {
            sol.keep(ConditionRoot {
                root: s.root,
                climb_angle_rad: s.gamma,
            });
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
            if best.2.abs() <= POLISHED_RAD || (a1 - a0).abs() < 1e-14 {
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
        (g.abs() <= ACCEPTED_RAD).then_some(ConditionRoot {
            root: s.root,
            climb_angle_rad: s.gamma,
        })
    }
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
