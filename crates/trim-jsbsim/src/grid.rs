//! The breakpoints a factor is exact on. JSBSim's tables are piecewise linear between their
//! own breakpoints and clamp beyond them; a switch jumps at its threshold; a clip, an abs or
//! a zero-centred scale bends where its input crosses a bound. Tabulated on the union of
//! those points (and the ends of the physical domain), a factor built of these is reproduced
//! exactly by multilinear interpolation — except across a switch's jump, which the table
//! replaces by a ramp [t − ε, t + ε] (recorded, so that a root on it is not called a trim).

use trim_model::Axis;

use crate::expr::{Cmp, Cond, Expr, Var};

/// Width of the ramp that stands for a switch's jump, relative to the threshold.
pub const RAMP: f64 = 1e-9;

/// `e` as k · variable, if it is one.
pub fn linear_in(e: &Expr) -> Option<(Var, f64)> {
    match e {
        Expr::Var(v) => Some((*v, 1.0)),
        Expr::Product(xs) => {
            let mut k = 1.0;
            let mut var = None;
            for x in xs {
                match x {
                    Expr::Const(c) => k *= c,
                    other => {
                        let (v, kk) = linear_in(other)?;
                        if var.replace(v).is_some() {
                            return None;
                        }
                        k *= kk;
                    }
                }
            }
            var.map(|v| (v, k))
        }
        _ => None,
    }
}

/// The model axis a variable is tabulated on (the calibrated airspeed is a function of Mach
/// at the import's altitude).
pub fn axis_of(v: Var) -> Option<Axis> {
    Some(match v {
        Var::Alpha => Axis::Alpha,
        Var::Beta => Axis::Beta,
        Var::Mach | Var::VcKts => Axis::Mach,
        Var::Control(0) => Axis::Aileron,
        Var::Control(1) => Axis::Elevator,
        Var::Control(2) => Axis::Rudder,
        _ => return None,
    })
}

/// Points of interest of a factor, per model axis, and the ramps that stand for jumps.
#[derive(Debug, Default, Clone)]
pub struct Hints {
    /// Per axis (index `Axis as usize`): breakpoints of the data (tables, clips, kinks).
    pub data: [Vec<f64>; 7],
    /// Per axis: switch thresholds, each as its ramp's (lo, hi).
    pub ramps: [Vec<(f64, f64)>; 7],
}

impl Hints {
    /// Collects the points of `e`; `mach_of_vc` converts a calibrated airspeed (kt) to Mach.
    pub fn collect(&mut self, e: &Expr, mach_of_vc: &dyn Fn(f64) -> f64) {
        let add = |hints: &mut Hints, input: &Expr, xs: &[f64], ramp: Option<i8>| {
            let (abs, inner) = match input {
                Expr::Abs(x) => (true, &**x),
                x => (false, x),
            };
            let Some((v, k)) = linear_in(inner) else {
                return;
            };
            let Some(axis) = axis_of(v) else {
                return;
            };
            for &x in xs {
                let mut pts = vec![x / k];
                if abs {
                    pts = vec![x / k, -x / k, 0.0];
                }
                for p in pts {
                    let p = if v == Var::VcKts { mach_of_vc(p) } else { p };
                    if !p.is_finite() {
                        continue;
                    }
                    match ramp {
                        // Nodes at t − ε, t and t + ε: exact on both sides and at the threshold
                        // itself (whichever side JSBSim's rounding puts it on); the ramps
                        // between stand for the jump.
                        Some(_) => {
                            let eps = RAMP * p.abs().max(1.0);
                            hints.ramps[axis as usize].push((p - eps, p + eps));
                            hints.data[axis as usize].push(p);
                        }
                        None => hints.data[axis as usize].push(p),
                    }
                }
            }
        };
        let mut pending: Vec<(Expr, Vec<f64>, Option<i8>)> = Vec::new();
        e.visit(&mut |x| match x {
            Expr::Table(t) => {
                for (i, input) in t.inputs.iter().enumerate() {
                    pending.push((input.clone(), t.breakpoints(i).to_vec(), None));
                }
            }
            Expr::Switch(tests, _) => {
                for (c, _) in tests {
                    thresholds(c, &mut pending);
                }
            }
            Expr::ZeroCentered { x, .. } | Expr::Abs(x) => {
                pending.push(((**x).clone(), vec![0.0], None))
            }
            Expr::Clip(x, lo, hi) => {
                if let (Expr::Const(lo), Expr::Const(hi)) = (&**lo, &**hi) {
                    pending.push(((**x).clone(), vec![*lo, *hi], None));
                }
            }
            _ => {}
        });
        for (input, xs, ramp) in pending {
            add(self, &input, &xs, ramp);
        }
    }
}

/// A condition's comparisons of a variable with a constant, each with the side of the
/// threshold its value changes on (+1 above: `gt`, `le`; −1 below: `lt`, `ge`; 0 both).
fn thresholds(c: &Cond, out: &mut Vec<(Expr, Vec<f64>, Option<i8>)>) {
    let side = |op: Cmp| match op {
        Cmp::Gt | Cmp::Le => 1,
        Cmp::Lt | Cmp::Ge => -1,
        Cmp::Eq | Cmp::Ne => 0,
    };
    match c {
        Cond::Compare(a, op, b) => match (&**a, &**b) {
            (x, Expr::Const(t)) => out.push((x.clone(), vec![*t], Some(side(*op)))),
            // `t op x` is `x op' t` with the sides swapped.
            (Expr::Const(t), x) => out.push((x.clone(), vec![*t], Some(-side(*op)))),
            _ => {}
        },
        Cond::All(cs) | Cond::Any(cs) => cs.iter().for_each(|c| thresholds(c, out)),
    }
}

/// The physical domain of each airflow axis, added to every grid so that the clamped tables
/// are exact everywhere: α ∈ [−π, π], β ∈ [−π/2, π/2], Mach ∈ [0, 4].
pub fn domain(axis: Axis) -> Option<(f64, f64)> {
    use std::f64::consts::{FRAC_PI_2, PI};
    match axis {
        Axis::Alpha => Some((-PI, PI)),
        Axis::Beta => Some((-FRAC_PI_2, FRAC_PI_2)),
        Axis::Mach => Some((0.0, 4.0)),
        _ => None,
    }
}

/// Sorted, each point once (points closer than 1e-12 merged).
pub fn merge(mut xs: Vec<f64>) -> Vec<f64> {
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    xs
}
