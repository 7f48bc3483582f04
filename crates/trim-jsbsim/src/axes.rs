//! The model's axes: which deflections the control cells divide (those a table is over and
//! those a function bends in), which of them are read through a Mach schedule
//! (`scheduled.rs`), and the breakpoints of every axis a factor uses.

use trim_model::{Axis, TabularAeroBuilder};

use crate::expr::{Expr, Var};
use crate::grid::{self, Hints};
use crate::normal::Factor;
use crate::scheduled::{self, ScheduledAxis};

/// What the grids are made from.
pub struct GridInputs<'a> {
    /// The distinct factors of the monomials.
    pub factors: &'a [Factor],
    /// Their points of interest.
    pub hints: &'a Hints,
    /// Per deflection, the Mach schedule its axis reads it through (its expression and
    /// values).
    pub schedules: &'a [Option<ScheduledAxis>; 3],
    /// Per deflection, its travel (the stated range, else the default).
    pub spans: &'a [(f64, f64); 3],
    /// Per deflection, the surface's stated range.
    pub ranges: &'a [Option<(f64, f64)>; 3],
    /// The calibrated airspeed (kt) at a Mach number, at the import's altitude.
    pub vc_of_mach: &'a dyn Fn(f64) -> f64,
}

/// The breakpoints of every axis some factor uses (its data, the switches' nodes, the physical
/// domain, a control's stated range; a scheduled control's kinks in x), given to the builder
/// with the data ranges and jumps.
#[allow(clippy::type_complexity)]
pub fn axis_grids(
    builder: &mut TabularAeroBuilder,
    g: &GridInputs<'_>,
) -> Result<([Vec<f64>; 7], Vec<(Axis, f64, f64)>), String> {
    let (factors, hints, spans, ranges) = (g.factors, g.hints, g.spans, g.ranges);
    let mut grids: [Vec<f64>; 7] = Default::default();
    let mut ramps = Vec::new();
    for axis in Axis::ALL {
        let i = axis as usize;
        let used = factors
            .iter()
            .any(|f| f.vars().into_iter().any(|v| grid::axis_of(v) == Some(axis)));
        if !used {
            continue;
        }
        let k = i.wrapping_sub(Axis::Aileron as usize);
        if let Some(Some(sa)) = g.schedules.get(k) {
            let xs = scheduled_grid(g, k, sa, &grids[Axis::Mach as usize]);
            builder
                .breakpoints(axis, xs.clone())
                .map_err(|e| e.to_string())?;
            grids[i] = xs;
            continue;
        }
        let mut xs = hints.data[i].clone();
        // The data's own range (what trims are marked extrapolated against; a switch's
        // threshold counts).
        let (dlo, dhi) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if dlo < dhi && grid::domain(axis).is_some() {
            builder.data_range(axis, dlo, dhi);
        }
        for &(lo, hi) in &hints.ramps[i] {
            xs.extend([lo, hi]);
            if !ramps.contains(&(axis, lo, hi)) {
                ramps.push((axis, lo, hi));
                // Within ε of the threshold, which side JSBSim takes is a matter of its last
                // rounding: no trim is claimed there.
                builder.jump(axis, lo, hi);
            }
        }
        if let Some((lo, hi)) = grid::domain(axis) {
            xs.retain(|x| *x >= lo && *x <= hi);
            xs.extend([lo, hi]);
        }
        // A control axis reaches the surface's stated range (the tables clamp beyond their
        // ends, so the cells added there are exact); a function bent in the deflection with
        // no stated range gets the default travel.
        if axis.is_control() {
            let k = axis as usize - Axis::Aileron as usize;
            match ranges[k] {
                Some((lo, hi)) => xs.extend([lo, hi]),
                None if xs.len() < 2 => xs.extend([spans[k].0, spans[k].1]),
                None => {}
            }
        }
        let xs = grid::merge(xs);
        if xs.len() < 2 {
            return Err(format!("no breakpoints for the {} axis", axis.name()));
        }
        builder
            .breakpoints(axis, xs.clone())
            .map_err(|e| e.to_string())?;
        grids[i] = xs;
    }
    Ok((grids, ramps))
}

/// A scheduled deflection's axis, x = δ·g(M): the kinks in x at the Mach nodes (`mach`, laid
/// before: Mach precedes the controls) of every factor over it, and the ends of what the
/// deflection's range reaches.
fn scheduled_grid(g: &GridInputs<'_>, k: usize, sa: &ScheduledAxis, mach: &[f64]) -> Vec<f64> {
    let reach = sa.reach();
    let mut xs = vec![reach.0, reach.1];
    for f in g.factors {
        if let Factor::Expr(e) = f {
            if e.vars().contains(&Var::Control(k)) {
                xs.extend(scheduled::kinks(
                    e,
                    k,
                    &sa.schedule,
                    mach,
                    g.vc_of_mach,
                    reach,
                ));
            }
        }
    }
    grid::merge(xs)
}

/// The deflections the control cells divide: those some table is over (the f16's elevator)
/// and those a function bends in (an elevator drag in |δe|, the f16's flaperon in δa).
pub struct CellControls {
    /// Per deflection, whether the cells divide it.
    pub divided: [bool; 3],
    /// Divided because some table is over the deflection (read directly, so no schedule).
    pub tabled: [bool; 3],
}

/// The deflections the cells divide in the functions `functions`.
pub fn cell_controls(functions: &[&Expr]) -> CellControls {
    let mut tabled = [false; 3];
    let mut bent = [false; 3];
    for f in functions {
        f.visit(&mut |e| {
            let vars = e.vars();
            let controls: Vec<usize> = vars
                .iter()
                .filter_map(|v| match v {
                    Var::Control(k) => Some(*k),
                    _ => None,
                })
                .collect();
            match e {
                Expr::Table(_) if controls.len() == 1 => tabled[controls[0]] = true,
                Expr::Abs(_)
                | Expr::Clip(..)
                | Expr::ZeroCentered { .. }
                | Expr::Min(_)
                | Expr::Max(_)
                    if controls.len() == 1 =>
                {
                    bent[controls[0]] = true
                }
                _ => {}
            }
        });
    }
    CellControls {
        divided: std::array::from_fn(|k| tabled[k] || bent[k]),
        tabled,
    }
}

/// Per deflection the cells divide but no table reads directly, the Mach schedule the
/// factors over it read it through, if they share one (`scheduled::schedule_of`).
pub fn schedules(
    factors: &[Factor],
    cells: &CellControls,
    ranges: &[Option<(f64, f64)>; 3],
    spans: &[(f64, f64); 3],
) -> [Option<ScheduledAxis>; 3] {
    std::array::from_fn(|k| {
        if !cells.divided[k] || cells.tabled[k] {
            return None;
        }
        let over: Vec<&Expr> = factors
            .iter()
            .filter_map(|f| match f {
                Factor::Expr(e) if e.vars().contains(&Var::Control(k)) => Some(e),
                _ => None,
            })
            .collect();
        if over.is_empty() {
            return None;
        }
        let schedule = scheduled::schedule_of(&over, k)?;
        Some(ScheduledAxis {
            schedule,
            range: ranges[k].unwrap_or(spans[k]),
        })
    })
}
