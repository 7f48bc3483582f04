//! Deflections the aero reads through a Mach schedule. JSBSim's `scheduled_gain` multiplies a
//! surface command by a table over Mach (the f16's speed-compensated aileron, x = δa·g(M)),
//! and what clips x afterwards (the f16's flaperon, a sum of two clipped flaperons) bends at
//! fixed x, so at a δ that moves with Mach. Tabulated over δ, no set of breakpoints holds such
//! a kink at every Mach; tabulated over x, the control axis reading δ through the schedule
//! (`trim_model::table_cells`), one set does, and every cell is affine in δ at each Mach.
//!
//! Three steps, in the order the import takes them: clips the surface's stated range never
//! reaches are dropped ([`unclip`], exact over that range, so that the function of x is the
//! same at every Mach); the schedule is found ([`schedule_of`]); its kinks in x are read off
//! at the Mach nodes ([`kinks`]).

use trim_model::ControlSchedule;

use crate::expr::{Expr, State, Var};
use crate::grid;

/// A deflection's axis read through a Mach schedule.
#[derive(Debug, Clone)]
pub struct ScheduledAxis {
    /// The schedule (the table over Mach the functions multiply δ by).
    pub schedule: ControlSchedule,
    /// The deflection's range, rad (the surface's stated one, else the default travel).
    pub range: (f64, f64),
}

impl ScheduledAxis {
    /// The x the deflection's range reaches at some Mach: the axis's ends.
    pub fn reach(&self) -> (f64, f64) {
        let ends: Vec<f64> = self
            .schedule
            .gain()
            .iter()
            .flat_map(|g| [self.range.0 * g, self.range.1 * g])
            .collect();
        (
            ends.iter().copied().fold(f64::INFINITY, f64::min),
            ends.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }
}

/// `e` without the clips of k·δ (δ a deflection with a stated range) whose bounds the range
/// never reaches: each is δ itself over the range (the f16's aileron kinematic, ±1 at
/// ±0.375 rad). Exact for every deflection within its stated range.
pub fn unclip(e: Expr, ranges: &[Option<(f64, f64)>; 3]) -> Expr {
    let go = |x: Box<Expr>| Box::new(unclip(*x, ranges));
    let all = |xs: Vec<Expr>| xs.into_iter().map(|x| unclip(x, ranges)).collect();
    match e {
        Expr::Clip(x, lo, hi) => {
            let x = go(x);
            if let (Some((Var::Control(k), gain)), Expr::Const(lo), Expr::Const(hi)) =
                (grid::linear_in(&x), &*lo, &*hi)
            {
                if let Some((dlo, dhi)) = ranges[k] {
                    let (a, b) = (gain * dlo, gain * dhi);
                    let tol = 1e-12 * (lo.abs() + hi.abs()).max(1.0);
                    if a.min(b) >= lo - tol && a.max(b) <= hi + tol {
                        return *x;
                    }
                }
            }
            Expr::Clip(x, lo, hi)
        }
        Expr::Sum(xs) => Expr::Sum(all(xs)),
        Expr::Product(xs) => Expr::Product(all(xs)),
        Expr::Min(xs) => Expr::Min(all(xs)),
        Expr::Max(xs) => Expr::Max(all(xs)),
        Expr::Quotient(a, b) => Expr::Quotient(go(a), go(b)),
        Expr::Pow(a, b) => Expr::Pow(go(a), go(b)),
        Expr::Abs(a) => Expr::Abs(go(a)),
        Expr::Sin(a) => Expr::Sin(go(a)),
        Expr::Cos(a) => Expr::Cos(go(a)),
        Expr::ZeroCentered { x, up, down } => Expr::ZeroCentered { x: go(x), up, down },
        Expr::Table(mut t) => {
            t.inputs = all(std::mem::take(&mut t.inputs));
            Expr::Table(t)
        }
        Expr::Switch(tests, default) => Expr::Switch(
            tests
                .into_iter()
                .map(|(c, v)| (c, unclip(v, ranges)))
                .collect(),
            go(default),
        ),
        e => e,
    }
}

/// A table over Mach alone.
fn mach_table(e: &Expr) -> Option<&crate::expr::Table> {
    match e {
        Expr::Table(t) if t.inputs == [Expr::Var(Var::Mach)] && t.columns.is_empty() => Some(t),
        _ => None,
    }
}

/// Whether every path from the root of `e` to deflection `k` passes through a product that
/// has `g` as a factor and the deflection in exactly one other factor: `e` is then a
/// function of x = δ·g(M).
fn scaled_everywhere(e: &Expr, k: usize, g: &Expr) -> bool {
    let holds = |x: &Expr| x.vars().contains(&Var::Control(k));
    if !holds(e) {
        return true;
    }
    match e {
        Expr::Var(_) => false,
        Expr::Product(xs) if xs.contains(g) => xs.iter().filter(|x| holds(x)).count() == 1,
        // A switch on the deflection is no function of x.
        Expr::Switch(tests, _)
            if tests.iter().any(|(c, _)| {
                let mut on = false;
                c.visit(&mut |x| on |= *x == Expr::Var(Var::Control(k)));
                on
            }) =>
        {
            false
        }
        _ => {
            let mut ok = true;
            children(e, &mut |c| ok &= scaled_everywhere(c, k, g));
            ok
        }
    }
}

/// Calls `f` on each direct sub-expression (the values of a switch, not its conditions).
fn children(e: &Expr, f: &mut dyn FnMut(&Expr)) {
    match e {
        Expr::Const(_) | Expr::Var(_) => {}
        Expr::Table(t) => t.inputs.iter().for_each(f),
        Expr::Sum(xs) | Expr::Product(xs) | Expr::Min(xs) | Expr::Max(xs) => xs.iter().for_each(f),
        Expr::Quotient(a, b) | Expr::Pow(a, b) => {
            f(a);
            f(b);
        }
        Expr::Abs(a) | Expr::Sin(a) | Expr::Cos(a) => f(a),
        Expr::ZeroCentered { x, .. } => f(x),
        Expr::Clip(a, lo, hi) => {
            f(a);
            f(lo);
            f(hi);
        }
        Expr::Switch(tests, default) => {
            tests.iter().for_each(|(_, v)| f(v));
            f(default);
        }
    }
}

/// The Mach schedule every one of `factors` reads deflection `k` through, if there is one: a
/// table over Mach alone, positive, that multiplies the deflection on every path to it.
pub fn schedule_of(factors: &[&Expr], k: usize) -> Option<ControlSchedule> {
    let mut candidates: Vec<Expr> = Vec::new();
    for f in factors {
        f.visit(&mut |e| {
            if let Expr::Product(xs) = e {
                if xs.iter().any(|x| x.vars().contains(&Var::Control(k))) {
                    for x in xs {
                        if mach_table(x).is_some() && !candidates.contains(x) {
                            candidates.push(x.clone());
                        }
                    }
                }
            }
        });
    }
    candidates.into_iter().find_map(|g| {
        if !factors.iter().all(|f| scaled_everywhere(f, k, &g)) {
            return None;
        }
        let t = mach_table(&g)?;
        ControlSchedule::new(t.rows.clone(), t.data.clone()).ok()
    })
}

/// The points in x = δ·g(M) where `e` bends, read off at each Mach node: every clip, abs and
/// zero-centred scale whose input is affine in x there (and depends on nothing but x and
/// Mach) bends where its input crosses a bound. Every kink within what `range` reaches at
/// some Mach is kept, also at nodes where that deflection lies beyond the range (the f16's
/// flaperon above Mach 0.9 bends at x = ±0.3375, δa = ±1.4 rad there): each cell is then
/// affine at every node, and between nodes (where the function of x changes only at a
/// switch's ramp) too.
pub fn kinks(
    e: &Expr,
    k: usize,
    schedule: &ControlSchedule,
    mach_nodes: &[f64],
    vc_of_mach: &dyn Fn(f64) -> f64,
    reach: (f64, f64),
) -> Vec<f64> {
    let mut out = Vec::new();
    // Each bend's input and bounds (none: it bends at 0).
    let mut bends: Vec<(Expr, Vec<f64>)> = Vec::new();
    e.visit(&mut |x| match x {
        Expr::Clip(a, lo, hi) if lo.vars().is_empty() && hi.vars().is_empty() => {
            let zero = State::zero();
            bends.push(((**a).clone(), vec![lo.eval(&zero), hi.eval(&zero)]))
        }
        Expr::Abs(a) | Expr::ZeroCentered { x: a, .. } => bends.push(((**a).clone(), vec![0.0])),
        _ => {}
    });
    let airflow_only = |x: &Expr| {
        x.vars()
            .iter()
            .all(|v| matches!(v, Var::Mach | Var::VcKts) || *v == Var::Control(k))
    };
    let (xlo, xhi) = reach;
    for &m in mach_nodes {
        let g = schedule.at(m).0;
        let at = |x: &Expr, xv: f64| {
            let mut s = State::zero();
            s.mach = m;
            s.vc_kts = vc_of_mach(m);
            s.vt_fps = 1.0;
            s.controls[k] = xv / g;
            x.eval(&s)
        };
        for (input, bounds) in &bends {
            if !input.vars().contains(&Var::Control(k)) || !airflow_only(input) {
                continue;
            }
            let (c, s) = (at(input, 0.0), at(input, 1.0) - at(input, 0.0));
            // Affine in x at this node (else its kinks are not where a bound is crossed).
            if s == 0.0 || (at(input, 0.5) - (c + 0.5 * s)).abs() > 1e-12 * (c.abs() + s.abs()) {
                continue;
            }
            for b in bounds {
                let x = (b - c) / s;
                if x > xlo && x < xhi {
                    out.push(x);
                }
            }
        }
    }
    grid::merge(out)
}
