//! The aero functions of the six axes, expanded into monomials, as the coefficient arrays of
//! eqs (1)–(2) through [`TabularAeroBuilder`]: each monomial one term, its factors tables on
//! the union grid of [`crate::grid`], normalised by q̄S (and b, c̄ for the moments; b/2V,
//! c̄/2V for the rates) in JSBSim's units (the coefficients are dimensionless).

use std::collections::HashMap;

use trim_model::{Axis, CoeffArray, TableId, TabularAero, TabularAeroBuilder, TermSpec};

use crate::axes;
use crate::expr::{Expr, State, Var};
use crate::grid::{self, Hints};
use crate::normal::{self, Factor, Monomial};
use crate::scheduled::{self, ScheduledAxis};

/// A JSBSim aero axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AeroAxis {
    /// DRAG (wind axes, positive aft).
    Drag,
    /// SIDE (wind or body y).
    Side,
    /// LIFT (wind axes, positive up).
    Lift,
    /// X (body).
    X,
    /// Y (body).
    Y,
    /// Z (body).
    Z,
    /// AXIAL (−X).
    Axial,
    /// NORMAL (−Z).
    Normal,
    /// ROLL (body, about the aero reference point).
    Roll,
    /// PITCH.
    Pitch,
    /// YAW.
    Yaw,
}

impl AeroAxis {
    /// The axis named `name` in `<axis name=…>`.
    pub fn parse(name: &str) -> Option<AeroAxis> {
        Some(match name {
            "DRAG" => AeroAxis::Drag,
            "SIDE" => AeroAxis::Side,
            "LIFT" => AeroAxis::Lift,
            "X" => AeroAxis::X,
            "Y" => AeroAxis::Y,
            "Z" => AeroAxis::Z,
            "AXIAL" => AeroAxis::Axial,
            "NORMAL" => AeroAxis::Normal,
            "ROLL" => AeroAxis::Roll,
            "PITCH" => AeroAxis::Pitch,
            "YAW" => AeroAxis::Yaw,
            _ => return None,
        })
    }

    /// (is a moment, row, sign): forces in the frame the model states ((−D, S, −L) in wind
    /// axes, or body axes), moments in body axes.
    fn place(self) -> (bool, usize, f64) {
        match self {
            AeroAxis::Drag => (false, 0, -1.0),
            AeroAxis::Side | AeroAxis::Y => (false, 1, 1.0),
            AeroAxis::Lift => (false, 2, -1.0),
            AeroAxis::X => (false, 0, 1.0),
            AeroAxis::Z => (false, 2, 1.0),
            AeroAxis::Axial => (false, 0, -1.0),
            AeroAxis::Normal => (false, 2, -1.0),
            AeroAxis::Roll => (true, 0, 1.0),
            AeroAxis::Pitch => (true, 1, 1.0),
            AeroAxis::Yaw => (true, 2, 1.0),
        }
    }
}

/// One aero function and its axis.
#[derive(Debug, Clone)]
pub struct AxisFunction {
    /// The axis it adds to.
    pub axis: AeroAxis,
    /// Its property name (`aero/coefficient/CDq`).
    pub name: String,
    /// What it computes (force lbf or moment lbf·ft).
    pub expr: Expr,
}

/// Wing area ft², span ft, chord ft.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    /// S, ft².
    pub area_ft2: f64,
    /// b, ft.
    pub span_ft: f64,
    /// c̄, ft.
    pub chord_ft: f64,
}

/// What assembling gave: the coefficient model and what the report says about it.
#[derive(Debug)]
pub struct Assembled {
    /// The coefficient tables.
    pub aero: TabularAero,
    /// Number of terms (monomials) and of tables.
    pub terms: usize,
    /// Number of tables.
    pub tables: usize,
    /// The ramps standing for switch jumps: (axis, lo, hi).
    pub ramps: Vec<(Axis, f64, f64)>,
}

/// A function that cannot be assembled, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    /// The function's property name.
    pub function: String,
    /// Why.
    pub reason: String,
}

/// Builds the coefficient model of `functions`. Forces are in wind axes when any function
/// is on DRAG or LIFT (JSBSim's rule), else in body axes.
///
/// One piece: the assembly's steps in order (frame, placed functions, factors, their grids,
/// tables, terms), each a call or a short loop over the previous step's output.
pub fn assemble(
    functions: &[AxisFunction],
    reference: Reference,
    mach_of_vc: &dyn Fn(f64) -> f64,
    vc_of_mach: &dyn Fn(f64) -> f64,
    extra: &dyn Fn(&mut TabularAeroBuilder) -> Result<(), trim_model::TableBuildError>,
    spans: &[(f64, f64); 3],
    ranges: &[Option<(f64, f64)>; 3],
) -> Result<Assembled, Refusal> {
    let wind = wind_frame(functions)?;
    // Clips the surfaces' stated ranges never reach are no bends (`scheduled::unclip`).
    let functions: Vec<AxisFunction> = functions
        .iter()
        .map(|f| AxisFunction {
            expr: scheduled::unclip(f.expr.clone(), ranges),
            ..f.clone()
        })
        .collect();
    let exprs: Vec<&Expr> = functions.iter().map(|f| &f.expr).collect();
    let cells = axes::cell_controls(&exprs);
    let placed = place_functions(&functions, reference, spans, cells.divided)?;
    // Factors, deduplicated, and the grid they need.
    let (keys, factors, hints) = unique_factors(&placed, mach_of_vc);
    let schedules = axes::schedules(&factors, &cells, ranges, spans);
    let mut builder = TabularAeroBuilder::new();
    builder.clamp(true).wind_axis_forces(wind);
    let grid_in = axes::GridInputs {
        factors: &factors,
        hints: &hints,
        schedules: &schedules,
        spans,
        ranges,
        vc_of_mach,
    };
    let (grids, ramps) = axes::axis_grids(&mut builder, &grid_in).map_err(|reason| Refusal {
        function: "aerodynamics".into(),
        reason,
    })?;
    for (k, s) in schedules.iter().enumerate() {
        if let Some(s) = s {
            builder
                .schedule(Axis::ALL[Axis::Aileron as usize + k], s.schedule.clone())
                .map_err(|e| Refusal {
                    function: "aerodynamics".into(),
                    reason: e.to_string(),
                })?;
        }
    }
    // Tabulate each factor that is not a power of β.
    let mut ids: Vec<Option<TableId>> = vec![None; factors.len()];
    // Factors that depend on nothing tabulated (an affine part of a function of a deflection
    // alone) are numbers: they join the term's scale.
    let mut constant: Vec<Option<f64>> = vec![None; factors.len()];
    for (k, f) in factors.iter().enumerate() {
        if *f == Factor::Expr(Expr::Var(Var::Beta)) {
            continue;
        }
        let mut axes: Vec<Axis> = f.vars().into_iter().filter_map(grid::axis_of).collect();
        axes.sort();
        axes.dedup();
        if axes.is_empty() && f.vars().is_empty() {
            let mut s = State::zero();
            s.vt_fps = 1.0;
            constant[k] = Some(f.eval(&s));
            continue;
        }
        if axes.is_empty() || axes.len() > 3 {
            return Err(Refusal {
                function: format!("factor {k}"),
                reason: format!("a function of {} variables (one to three)", axes.len()),
            });
        }
        let values = tabulate(f, &axes, &grids, vc_of_mach, &schedules);
        let id = builder
            .table(&format!("f{k}"), &axes, values)
            .map_err(|e| Refusal {
                function: format!("factor {k}"),
                reason: e.to_string(),
            })?;
        ids[k] = Some(id);
    }
    let mut terms = 0;
    for p in placed {
        let mut tables: Vec<TableId> = p
            .factors
            .iter()
            .filter_map(|f| ids[keys[&format!("{f:?}")]])
            .collect();
        let scale_k: f64 = p
            .factors
            .iter()
            .filter_map(|f| constant[keys[&format!("{f:?}")]])
            .product();
        let mut beta_poly = vec![0.0; p.beta_power + 1];
        beta_poly[p.beta_power] = 1.0;
        let term = TermSpec {
            table: if tables.is_empty() {
                None
            } else {
                Some(tables.remove(0))
            },
            times: tables,
            scale: p.scale * scale_k,
            beta_poly: if p.beta_power == 0 {
                Vec::new()
            } else {
                beta_poly
            },
            odd_in_beta: false,
        };
        builder
            .term(p.array, p.row, p.col, term)
            .map_err(|e| Refusal {
                function: format!("{}[{}][{}]", p.array.name(), p.row, p.col),
                reason: e.to_string(),
            })?;
        terms += 1;
    }
    extra(&mut builder).map_err(|e| Refusal {
        function: "thrust".into(),
        reason: e.to_string(),
    })?;
    let n_tables = ids.iter().flatten().count();
    let aero = builder.build().map_err(|e| Refusal {
        function: "aerodynamics".into(),
        reason: e.to_string(),
    })?;
    Ok(Assembled {
        aero,
        terms,
        tables: n_tables,
        ramps,
    })
}

/// Whether the forces are in wind axes (a function on DRAG or LIFT, JSBSim's rule); forces on
/// both wind and body axes are refused.
fn wind_frame(functions: &[AxisFunction]) -> Result<bool, Refusal> {
    let wind = functions
        .iter()
        .any(|f| matches!(f.axis, AeroAxis::Drag | AeroAxis::Lift));
    let body = functions.iter().any(|f| {
        matches!(
            f.axis,
            AeroAxis::X | AeroAxis::Y | AeroAxis::Z | AeroAxis::Axial | AeroAxis::Normal
        )
    });
    if wind && body {
        return Err(Refusal {
            function: "aerodynamics".into(),
            reason: "forces on both wind (DRAG, LIFT) and body (X, Y, Z, AXIAL, NORMAL) axes"
                .into(),
        });
    }
    Ok(wind)
}

/// Every function's monomials, placed in the arrays.
fn place_functions(
    functions: &[AxisFunction],
    reference: Reference,
    spans: &[(f64, f64); 3],
    cells: [bool; 3],
) -> Result<Vec<PlacedTerm>, Refusal> {
    let b = [reference.span_ft, reference.chord_ft, reference.span_ft];
    let mut placed = Vec::new();
    for f in functions {
        let refuse = |reason: String| Refusal {
            function: f.name.clone(),
            reason,
        };
        let monomials = normal::expand(&f.expr, spans, cells).map_err(refuse)?;
        let (moment, row, sign) = f.axis.place();
        // A monomial with a zero factor (a property frozen at 0) adds nothing.
        for m in monomials.into_iter().filter(|m| m.coef != 0.0) {
            placed.push(place(&m, moment, row, sign, reference, &b).map_err(refuse)?);
        }
    }
    Ok(placed)
}

/// The distinct factors (by their printed form), each with its index, and the points of
/// interest they give the grid.
fn unique_factors(
    placed: &[PlacedTerm],
    mach_of_vc: &dyn Fn(f64) -> f64,
) -> (HashMap<String, usize>, Vec<Factor>, Hints) {
    let mut hints = Hints::default();
    let mut keys: HashMap<String, usize> = HashMap::new();
    let mut factors: Vec<Factor> = Vec::new();
    for p in placed {
        for f in &p.factors {
            let key = format!("{f:?}");
            if let std::collections::hash_map::Entry::Vacant(slot) = keys.entry(key) {
                let e = match f {
                    Factor::Expr(e) | Factor::Affine { expr: e, .. } => e,
                };
                hints.collect(e, mach_of_vc);
                slot.insert(factors.len());
                factors.push(f.clone());
            }
        }
    }
    (keys, factors, hints)
}

/// Where a monomial goes and its normalised scale. The forms of eqs (1)–(3): q̄ once; then a
/// constant, one rate with 1/V (the rotary columns, ω̂ = Bω/2V), or one deflection.
#[allow(clippy::too_many_arguments)]
fn place(
    m: &Monomial,
    moment: bool,
    row: usize,
    sign: f64,
    r: Reference,
    b: &[f64; 3],
) -> Result<PlacedTerm, String> {
    if m.qbar != 1 {
        return Err(format!(
            "a term with q̄ to the power {} (exactly one: coefficients times q̄S)",
            m.qbar
        ));
    }
    let len = if moment { b[row] } else { 1.0 };
    let base = sign * m.coef / (r.area_ft2 * len);
    let (array, col, scale) = match (m.rates.as_slice(), m.controls.as_slice(), m.vt) {
        ([], [], 0) => (if moment { CoeffArray::Ct0 } else { CoeffArray::Cf0 }, 0, base),
        ([k], [], -1) => (
            if moment { CoeffArray::Ctw } else { CoeffArray::Cfw },
            *k,
            base * 2.0 / b[*k],
        ),
        ([], [k], 0) => (if moment { CoeffArray::Cth } else { CoeffArray::Cfh }, 1 + *k, base),
        // The square of one deflection (k·CL² with CL holding an elevator term): its own
        // arrays, which the solvers take as a tangent iterated to the trim's deflection.
        ([], [k, l], 0) if k == l => (if moment { CoeffArray::Cthh } else { CoeffArray::Cfhh }, 1 + *k, base),
        (_, controls, _) if controls.len() > 1 => {
            let names: Vec<&str> = controls.iter().map(|&k| ["aileron", "elevator", "rudder"][k]).collect();
            return Err(format!(
                "a term in a product of deflections ({}): the closed form takes terms affine in each control per cell, or the square of one deflection; not yet taken",
                names.join(" × ")
            ));
        }
        (rates, controls, vt) => {
            return Err(format!(
                "a term in {} rate(s), {} deflection(s) and the airspeed to the power {vt}: the closed form takes one rate times b/2V or c̄/2V, or one deflection, not both and nothing else",
                rates.len(),
                controls.len()
            ))
        }
    };
    let beta_power = m
        .factors
        .iter()
        .filter(|f| **f == Factor::Expr(Expr::Var(Var::Beta)))
        .count();
    let array_row = row;
    Ok(PlacedTerm {
        array,
        row: array_row,
        col,
        scale,
        factors: m.factors.clone(),
        beta_power,
    })
}

/// A monomial's place in the arrays.
struct PlacedTerm {
    array: CoeffArray,
    row: usize,
    col: usize,
    scale: f64,
    factors: Vec<Factor>,
    beta_power: usize,
}

/// A factor's values on the grid of `axes` (first outermost), the calibrated airspeed
/// following Mach.
fn tabulate(
    f: &Factor,
    axes: &[Axis],
    grids: &[Vec<f64>; 7],
    vc_of_mach: &dyn Fn(f64) -> f64,
    schedules: &[Option<ScheduledAxis>; 3],
) -> Vec<f64> {
    let dims: Vec<&[f64]> = axes.iter().map(|a| grids[*a as usize].as_slice()).collect();
    let n: usize = dims.iter().map(|d| d.len()).product();
    let mut out = Vec::with_capacity(n);
    let mut idx = vec![0usize; dims.len()];
    for _ in 0..n {
        let mut s = State::zero();
        s.vt_fps = 1.0;
        for (k, a) in axes.iter().enumerate() {
            let x = dims[k][idx[k]];
            match a {
                Axis::Alpha => s.alpha = x,
                Axis::Beta => s.beta = x,
                Axis::Mach => {
                    s.mach = x;
                    s.vc_kts = vc_of_mach(x);
                }
                Axis::Aileron => s.controls[0] = x,
                Axis::Elevator => s.controls[1] = x,
                Axis::Rudder => s.controls[2] = x,
                Axis::AbsBeta => s.beta = x,
            }
        }
        if !axes.contains(&Axis::Mach) {
            s.vc_kts = vc_of_mach(0.0);
        }
        // A scheduled axis holds x = δ·g(M) (a factor is over one deflection at most).
        let scheduled = schedules.iter().enumerate().find_map(|(k, sc)| {
            let sc = sc.as_ref()?;
            axes.contains(&Axis::ALL[Axis::Aileron as usize + k])
                .then_some((k, sc))
        });
        if let Some((k, sc)) = scheduled {
            s.controls[k] /= sc.schedule.at(s.mach).0;
        }
        out.push(f.eval(&s));
        // Last axis fastest.
        for k in (0..idx.len()).rev() {
            idx[k] += 1;
            if idx[k] < dims[k].len() {
                break;
            }
            idx[k] = 0;
        }
    }
    out
}
