//! An aero function as a sum of monomials of the form the closed form takes (eqs 1–3):
//! `coef · q̄ · [one rate · 1/V | one deflection | nothing] · f₁(α, β, M, δ) · f₂ · …`,
//! each fᵢ a function of the airflow (and, through a table, of at most one deflection:
//! piecewise linear in it, the control cells). Everything else is refused with the reason.

use crate::expr::{Expr, Var};

/// A factor of a monomial, a function of α, β, M (and possibly one deflection).
#[derive(Debug, Clone, PartialEq)]
pub enum Factor {
    /// The expression itself.
    Expr(Expr),
    /// A function affine in deflection `control` (checked numerically by the import's
    /// comparison against the functions): its intercept (δ = 0) or its slope.
    Affine {
        /// The function.
        expr: Expr,
        /// Which deflection (0 aileron, 1 elevator, 2 rudder).
        control: usize,
        /// The slope (true) or the intercept.
        slope: bool,
        /// The deflection range the slope is taken over (the surface's, where the FCS
        /// states it): a function affine over it is exact there.
        span: (f64, f64),
    },
}

impl Factor {
    /// The variables it depends on (an affine part no longer depends on its deflection).
    pub fn vars(&self) -> Vec<Var> {
        match self {
            Factor::Expr(e) => e.vars(),
            Factor::Affine { expr, control, .. } => expr
                .vars()
                .into_iter()
                .filter(|v| *v != Var::Control(*control))
                .collect(),
        }
    }

    /// Its value at a state.
    pub fn eval(&self, s: &crate::expr::State) -> f64 {
        match self {
            Factor::Expr(e) => e.eval(s),
            Factor::Affine {
                expr,
                control,
                slope,
                span,
            } => {
                let at = |d: f64| {
                    let mut t = *s;
                    t.controls[*control] = d;
                    expr.eval(&t)
                };
                if *slope {
                    // The secant over the surface's range: exact where the function is
                    // affine, which the import's comparison against the functions measures.
                    (at(span.1) - at(span.0)) / (span.1 - span.0)
                } else {
                    at(0.0)
                }
            }
        }
    }
}

/// One monomial.
#[derive(Debug, Clone, PartialEq)]
pub struct Monomial {
    /// Constant factor (JSBSim units: lbf or lbf·ft per unit of the rest).
    pub coef: f64,
    /// Power of q̄.
    pub qbar: i32,
    /// Power of the true airspeed.
    pub vt: i32,
    /// Body rates multiplied in (indices 0 p, 1 q, 2 r).
    pub rates: Vec<usize>,
    /// Deflections multiplied in.
    pub controls: Vec<usize>,
    /// Functions of the airflow.
    pub factors: Vec<Factor>,
}

impl Monomial {
    fn constant(c: f64) -> Self {
        Self {
            coef: c,
            qbar: 0,
            vt: 0,
            rates: Vec::new(),
            controls: Vec::new(),
            factors: Vec::new(),
        }
    }

    fn factor(f: Factor) -> Self {
        Self {
            factors: vec![f],
            ..Self::constant(1.0)
        }
    }

    fn times(&self, o: &Monomial) -> Monomial {
        let mut m = self.clone();
        m.coef *= o.coef;
        m.qbar += o.qbar;
        m.vt += o.vt;
        m.rates.extend(&o.rates);
        m.controls.extend(&o.controls);
        m.factors.extend(o.factors.iter().cloned());
        m
    }
}

fn is_airflow(v: &Var) -> bool {
    matches!(v, Var::Alpha | Var::Beta | Var::Mach | Var::VcKts)
}

/// The inverse of a denominator: a constant times powers of q̄ and V, or a function of the
/// airflow (a factor); anything else is refused.
fn inverse(b: &Expr, spans: &[(f64, f64); 3], cells: [bool; 3]) -> Result<Monomial, String> {
    let bv = b.vars();
    let den_m = expand(b, spans, cells)?;
    let den = if let [m] = den_m.as_slice().filter_simple() {
        // A constant times powers of q̄ and V: its inverse.
        Monomial {
            coef: 1.0 / m.coef,
            qbar: -m.qbar,
            vt: -m.vt,
            ..Monomial::constant(1.0)
        }
    } else if bv.is_empty() {
        Monomial::constant(1.0 / b.eval(&crate::expr::State::zero()))
    } else if *b == Expr::Var(Var::Vt) {
        Monomial {
            vt: -1,
            ..Monomial::constant(1.0)
        }
    } else if bv.iter().all(is_airflow) {
        Monomial::factor(Factor::Expr(Expr::Quotient(
            Box::new(Expr::Const(1.0)),
            Box::new(b.clone()),
        )))
    } else {
        return Err(format!(
            "a quotient by a function of {} (only by constants, the airspeed or functions of α, β, Mach)",
            names(&bv)
        ));
    };
    Ok(den)
}

/// A table over the airflow and at most one deflection (its control axis: piecewise linear
/// in it), as one factor.
fn table_factor(e: &Expr, t: &crate::expr::Table, vars: &[Var]) -> Result<Vec<Monomial>, String> {
    let (controls, others) = split_controls(vars);
    if !others.is_empty() {
        return Err(format!(
            "a table over {} (only over α, β, Mach and one deflection)",
            names(&others)
        ));
    }
    if controls.len() > 1 {
        let c: Vec<Var> = controls.iter().map(|&k| Var::Control(k)).collect();
        return Err(format!("a table over two deflections ({})", names(&c)));
    }
    // Piecewise linear in the deflection: a control axis, if the deflection is the
    // table's input itself (or a multiple of it).
    for input in &t.inputs {
        if !input.vars().iter().any(|v| matches!(v, Var::Control(_))) {
            continue;
        }
        if crate::grid::linear_in(input).is_none() {
            return Err(
                "a table over a function of a deflection (only over the deflection itself)".into(),
            );
        }
    }
    Ok(vec![Monomial::factor(Factor::Expr(e.clone()))])
}

/// A nonlinear function (abs, min, max, clip, switch, sin, cos, pow) of the airflow and one
/// deflection: tabulated over the cells' deflection, or split into an intercept and a slope.
fn bent(
    e: &Expr,
    vars: &[Var],
    spans: &[(f64, f64); 3],
    cells: [bool; 3],
) -> Result<Vec<Monomial>, String> {
    let (controls, others) = split_controls(vars);
    if !others.is_empty() || controls.len() != 1 {
        return Err(format!(
            "a nonlinear function (abs, min, max, clip, switch, sin, cos, pow) of {}: only of α, β, Mach and at most one deflection, in which it must be affine",
            names(vars)
        ));
    }
    let control = controls[0];
    if cells[control] {
        // Piecewise linear in a deflection the cells divide (abs, clips of it): a table
        // over its control axis, its kinks among the axis's breakpoints.
        return Ok(vec![Monomial::factor(Factor::Expr(e.clone()))]);
    }
    let part = |slope| Factor::Affine {
        expr: e.clone(),
        control,
        slope,
        span: spans[control],
    };
    Ok(vec![
        Monomial::factor(part(false)),
        Monomial {
            controls: vec![control],
            ..Monomial::factor(part(true))
        },
    ])
}

/// The deflections among `vars`, and the variables that are neither airflow nor deflection.
fn split_controls(vars: &[Var]) -> (Vec<usize>, Vec<Var>) {
    let controls = vars
        .iter()
        .filter_map(|v| match v {
            Var::Control(k) => Some(*k),
            _ => None,
        })
        .collect();
    let others = vars
        .iter()
        .copied()
        .filter(|v| !is_airflow(v) && !matches!(v, Var::Control(_)))
        .collect();
    (controls, others)
}

fn product(a: Vec<Monomial>, b: &[Monomial]) -> Vec<Monomial> {
    let mut out = Vec::with_capacity(a.len() * b.len());
    for x in &a {
        for y in b {
            out.push(x.times(y));
        }
    }
    out
}

/// Expands `e` into monomials; `Err` says why it cannot be.
/// `spans`: per deflection, the range the secant of an affine part is taken over;
/// `cells`: the deflections the model's control cells divide (a function of one of them,
/// however bent, is tabulated over it: piecewise linear, exact per cell).
pub fn expand(
    e: &Expr,
    spans: &[(f64, f64); 3],
    cells: [bool; 3],
) -> Result<Vec<Monomial>, String> {
    let vars = e.vars();
    // A function of the airflow alone is one factor, whatever its shape.
    if !vars.is_empty() && vars.iter().all(is_airflow) {
        return Ok(vec![Monomial::factor(Factor::Expr(e.clone()))]);
    }
    Ok(match e {
        Expr::Const(c) => vec![Monomial::constant(*c)],
        Expr::Var(v) => {
            let mut m = Monomial::constant(1.0);
            match v {
                Var::Qbar => m.qbar = 1,
                Var::Vt => m.vt = 1,
                Var::Rate(k) => m.rates.push(*k),
                Var::Control(k) => m.controls.push(*k),
                Var::Throttle => {
                    return Err(
                        "a term in the throttle command (thrust belongs to the engine)".into(),
                    )
                }
                _ => unreachable!("airflow variables are factors"),
            }
            vec![m]
        }
        Expr::Sum(xs) => {
            let mut out = Vec::new();
            for x in xs {
                out.extend(expand(x, spans, cells)?);
            }
            out
        }
        Expr::Product(xs) => {
            let mut acc = vec![Monomial::constant(1.0)];
            for x in xs {
                acc = product(acc, &expand(x, spans, cells)?);
            }
            acc
        }
        Expr::Quotient(a, b) => {
            let num = expand(a, spans, cells)?;
            product(num, &[inverse(b, spans, cells)?])
        }
        Expr::Pow(a, b) if b.vars().is_empty() => {
            let n = b.eval(&crate::expr::State::zero());
            if n.fract() != 0.0 || !(0.0..=4.0).contains(&n) {
                return Err(format!(
                    "a power {n} of a function of {} (only whole powers 0–4 of them)",
                    names(&a.vars())
                ));
            }
            let base = expand(a, spans, cells)?;
            let mut acc = vec![Monomial::constant(1.0)];
            for _ in 0..n as usize {
                acc = product(acc, &base);
            }
            acc
        }
        Expr::Table(t) => table_factor(e, t, &vars)?,
        _ => bent(e, &vars, spans, cells)?,
    })
}

/// A single monomial of only a constant and powers of q̄ and V.
trait FilterSimple {
    fn filter_simple(&self) -> &[Monomial];
}

impl FilterSimple for [Monomial] {
    fn filter_simple(&self) -> &[Monomial] {
        match self {
            [m] if m.rates.is_empty()
                && m.controls.is_empty()
                && m.factors.is_empty()
                && m.coef != 0.0 =>
            {
                self
            }
            _ => &[],
        }
    }
}

/// Variable names for messages.
pub fn names(vars: &[Var]) -> String {
    let name = |v: &Var| match v {
        Var::Alpha => "α".to_string(),
        Var::Beta => "β".to_string(),
        Var::Mach => "Mach".to_string(),
        Var::Qbar => "q̄".to_string(),
        Var::Vt => "the airspeed".to_string(),
        Var::VcKts => "the calibrated airspeed".to_string(),
        Var::Rate(k) => ["p", "q", "r"][*k].to_string(),
        Var::Control(k) => ["the aileron", "the elevator", "the rudder"][*k].to_string(),
        Var::Throttle => "the throttle".to_string(),
    };
    vars.iter().map(name).collect::<Vec<_>>().join(", ")
}
