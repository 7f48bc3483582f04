//! The expressions of a JSBSim model after its properties are resolved: what an aero
//! `<function>` or an FCS component computes, over the flight-state variables of [`Var`].
//! [`Expr::eval`] is the direct evaluation (JSBSim's arithmetic: tables clamp at their ends,
//! switches take the first test that holds), used to tabulate factors and to check the
//! imported model against the functions themselves.

/// A flight-state variable an expression may read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Var {
    /// `aero/alpha-rad`.
    Alpha,
    /// `aero/beta-rad`.
    Beta,
    /// `velocities/mach`.
    Mach,
    /// `aero/qbar-psf`, lbf/ft².
    Qbar,
    /// `velocities/vt-fps` (true airspeed), ft/s.
    Vt,
    /// `velocities/vc-kts`: calibrated airspeed, a function of Mach at the import's altitude.
    VcKts,
    /// Body rates relative to the air, rad/s: p, q, r (`velocities/p-aero-rad_sec` ...).
    Rate(usize),
    /// A control surface position: 0 aileron, 1 elevator, 2 rudder (rad).
    Control(usize),
    /// `fcs/throttle-cmd-norm` (the engines' gearing reads it; the aero may not).
    Throttle,
}

/// One variable's values at a state (everything [`Expr::eval`] reads).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// α, rad.
    pub alpha: f64,
    /// β, rad.
    pub beta: f64,
    /// Mach number.
    pub mach: f64,
    /// Dynamic pressure, lbf/ft².
    pub qbar_psf: f64,
    /// True airspeed, ft/s.
    pub vt_fps: f64,
    /// Calibrated airspeed, kt.
    pub vc_kts: f64,
    /// p, q, r, rad/s.
    pub rates: [f64; 3],
    /// Aileron, elevator, rudder, rad.
    pub controls: [f64; 3],
    /// Throttle command, 0–1.
    pub throttle: f64,
}

impl State {
    fn get(&self, v: Var) -> f64 {
        match v {
            Var::Alpha => self.alpha,
            Var::Beta => self.beta,
            Var::Mach => self.mach,
            Var::Qbar => self.qbar_psf,
            Var::Vt => self.vt_fps,
            Var::VcKts => self.vc_kts,
            Var::Rate(i) => self.rates[i],
            Var::Control(i) => self.controls[i],
            Var::Throttle => self.throttle,
        }
    }
}

/// A comparison of a switch test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmp {
    /// `lt`, `<`.
    Lt,
    /// `le`, `<=`.
    Le,
    /// `gt`, `>`.
    Gt,
    /// `ge`, `>=`.
    Ge,
    /// `eq`, `==`.
    Eq,
    /// `ne`, `!=`.
    Ne,
}

impl Cmp {
    /// The operator named in a JSBSim condition.
    pub fn parse(s: &str) -> Option<Cmp> {
        Some(match s {
            "lt" | "LT" | "<" => Cmp::Lt,
            "le" | "LE" | "<=" => Cmp::Le,
            "gt" | "GT" | ">" => Cmp::Gt,
            "ge" | "GE" | ">=" => Cmp::Ge,
            "eq" | "EQ" | "==" => Cmp::Eq,
            "ne" | "NE" | "!=" => Cmp::Ne,
            _ => return None,
        })
    }

    fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
            Cmp::Eq => a == b,
            Cmp::Ne => a != b,
        }
    }
}

/// A switch test: comparisons joined by AND or OR, possibly nested.
#[derive(Debug, Clone, PartialEq)]
pub enum Cond {
    /// `lhs op rhs`.
    Compare(Box<Expr>, Cmp, Box<Expr>),
    /// Every part holds.
    All(Vec<Cond>),
    /// Some part holds.
    Any(Vec<Cond>),
}

impl Cond {
    fn holds(&self, s: &State) -> bool {
        match self {
            Cond::Compare(a, op, b) => op.holds(a.eval(s), b.eval(s)),
            Cond::All(cs) => cs.iter().all(|c| c.holds(s)),
            Cond::Any(cs) => cs.iter().any(|c| c.holds(s)),
        }
    }

    pub(crate) fn visit(&self, f: &mut dyn FnMut(&Expr)) {
        match self {
            Cond::Compare(a, _, b) => {
                a.visit(f);
                b.visit(f);
            }
            Cond::All(cs) | Cond::Any(cs) => cs.iter().for_each(|c| c.visit(f)),
        }
    }
}

/// A JSBSim table of one to three independent variables. One and two: `rows` (and
/// `columns`); three: one 2-D table per `layers` breakpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Row, column and layer inputs, in that order.
    pub inputs: Vec<Expr>,
    /// Row breakpoints.
    pub rows: Vec<f64>,
    /// Column breakpoints (empty for 1-D).
    pub columns: Vec<f64>,
    /// Layer breakpoints (empty below 3-D).
    pub layers: Vec<f64>,
    /// Values: layer outer, then row, then column.
    pub data: Vec<f64>,
}

/// Linear interpolation on breakpoints, clamped at the ends (FGTable).
fn lerp_clamped(bp: &[f64], x: f64) -> (usize, f64) {
    if bp.len() == 1 || x <= bp[0] {
        return (0, 0.0);
    }
    let n = bp.len();
    if x >= bp[n - 1] {
        return (n - 2, 1.0);
    }
    let i = bp.partition_point(|&b| b <= x).clamp(1, n - 1) - 1;
    (i, (x - bp[i]) / (bp[i + 1] - bp[i]))
}

impl Table {
    /// The table at (row, column, layer) keys.
    pub fn value(&self, keys: [f64; 3]) -> f64 {
        let nc = self.columns.len().max(1);
        let nr = self.rows.len();
        let layer = |l: usize| {
            let base = l * nr * nc;
            let (i, fi) = lerp_clamped(&self.rows, keys[0]);
            let at = |r: usize, c: usize| self.data[base + r.min(nr - 1) * nc + c.min(nc - 1)];
            if self.columns.is_empty() {
                return at(i, 0) * (1.0 - fi) + at(i + 1, 0) * fi;
            }
            let (j, fj) = lerp_clamped(&self.columns, keys[1]);
            let lo = at(i, j) * (1.0 - fj) + at(i, j + 1) * fj;
            let hi = at(i + 1, j) * (1.0 - fj) + at(i + 1, j + 1) * fj;
            lo * (1.0 - fi) + hi * fi
        };
        if self.layers.is_empty() {
            return layer(0);
        }
        let (k, fk) = lerp_clamped(&self.layers, keys[2]);
        let k1 = (k + 1).min(self.layers.len() - 1);
        layer(k) * (1.0 - fk) + layer(k1) * fk
    }

    /// The breakpoints of input `i`.
    pub fn breakpoints(&self, i: usize) -> &[f64] {
        match i {
            0 => &self.rows,
            1 => &self.columns,
            _ => &self.layers,
        }
    }
}

/// An expression over the flight state.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number (a `<value>`, a frozen property, a folded constant).
    Const(f64),
    /// A flight-state variable.
    Var(Var),
    /// A table over inputs.
    Table(Box<Table>),
    /// Sum of the parts.
    Sum(Vec<Expr>),
    /// Product of the parts.
    Product(Vec<Expr>),
    /// a / b.
    Quotient(Box<Expr>, Box<Expr>),
    /// a ^ b.
    Pow(Box<Expr>, Box<Expr>),
    /// |a|.
    Abs(Box<Expr>),
    /// sin a.
    Sin(Box<Expr>),
    /// cos a.
    Cos(Box<Expr>),
    /// The smallest part.
    Min(Vec<Expr>),
    /// The largest part.
    Max(Vec<Expr>),
    /// a held within [lo, hi] (a component's `<clipto>`).
    Clip(Box<Expr>, Box<Expr>, Box<Expr>),
    /// The value of the first test that holds, else the default (FGSwitch).
    Switch(Vec<(Cond, Expr)>, Box<Expr>),
    /// A zero-centred aerosurface_scale: x·out_max/in_max above 0, x·out_min/in_min below.
    ZeroCentered {
        /// The input.
        x: Box<Expr>,
        /// out_max / in_max.
        up: f64,
        /// out_min / in_min.
        down: f64,
    },
}

impl Expr {
    /// The expression's value at a state.
    pub fn eval(&self, s: &State) -> f64 {
        match self {
            Expr::Const(c) => *c,
            Expr::Var(v) => s.get(*v),
            Expr::Table(t) => {
                let mut keys = [0.0; 3];
                for (k, e) in keys.iter_mut().zip(&t.inputs) {
                    *k = e.eval(s);
                }
                t.value(keys)
            }
            Expr::Sum(xs) => xs.iter().map(|x| x.eval(s)).sum(),
            Expr::Product(xs) => xs.iter().map(|x| x.eval(s)).product(),
            Expr::Quotient(a, b) => a.eval(s) / b.eval(s),
            Expr::Pow(a, b) => a.eval(s).powf(b.eval(s)),
            Expr::Abs(a) => a.eval(s).abs(),
            Expr::Sin(a) => a.eval(s).sin(),
            Expr::Cos(a) => a.eval(s).cos(),
            Expr::Min(xs) => xs.iter().map(|x| x.eval(s)).fold(f64::INFINITY, f64::min),
            Expr::Max(xs) => xs
                .iter()
                .map(|x| x.eval(s))
                .fold(f64::NEG_INFINITY, f64::max),
            Expr::Clip(a, lo, hi) => {
                let (x, lo, hi) = (a.eval(s), lo.eval(s), hi.eval(s));
                // FGFCSComponent::Clip: min first, then max.
                if x < lo {
                    lo
                } else if x > hi {
                    hi
                } else {
                    x
                }
            }
            Expr::Switch(tests, default) => tests
                .iter()
                .find(|(c, _)| c.holds(s))
                .map_or_else(|| default.eval(s), |(_, v)| v.eval(s)),
            Expr::ZeroCentered { x, up, down } => {
                let v = x.eval(s);
                if v > 0.0 {
                    v * up
                } else if v < 0.0 {
                    v * down
                } else {
                    0.0
                }
            }
        }
    }

    /// Calls `f` on this expression and every sub-expression.
    pub fn visit(&self, f: &mut dyn FnMut(&Expr)) {
        f(self);
        match self {
            Expr::Const(_) | Expr::Var(_) => {}
            Expr::Table(t) => t.inputs.iter().for_each(|e| e.visit(f)),
            Expr::Sum(xs) | Expr::Product(xs) | Expr::Min(xs) | Expr::Max(xs) => {
                xs.iter().for_each(|e| e.visit(f))
            }
            Expr::Quotient(a, b) | Expr::Pow(a, b) => {
                a.visit(f);
                b.visit(f);
            }
            Expr::Abs(a) | Expr::Sin(a) | Expr::Cos(a) => a.visit(f),
            Expr::ZeroCentered { x, .. } => x.visit(f),
            Expr::Clip(a, lo, hi) => {
                a.visit(f);
                lo.visit(f);
                hi.visit(f);
            }
            Expr::Switch(tests, default) => {
                for (c, v) in tests {
                    c.visit(f);
                    v.visit(f);
                }
                default.visit(f);
            }
        }
    }

    /// The variables it reads, sorted, each once.
    pub fn vars(&self) -> Vec<Var> {
        let mut out = Vec::new();
        self.visit(&mut |e| {
            if let Expr::Var(v) = e {
                if !out.contains(v) {
                    out.push(*v);
                }
            }
        });
        out.sort();
        out
    }

    /// Sub-expressions without variables replaced by their values.
    pub fn fold(self) -> Expr {
        let constant = |e: &Expr| matches!(e, Expr::Const(_));
        let folded = match self {
            Expr::Sum(xs) => Expr::Sum(xs.into_iter().map(Expr::fold).collect()),
            Expr::Product(xs) => Expr::Product(xs.into_iter().map(Expr::fold).collect()),
            Expr::Min(xs) => Expr::Min(xs.into_iter().map(Expr::fold).collect()),
            Expr::Max(xs) => Expr::Max(xs.into_iter().map(Expr::fold).collect()),
            Expr::Quotient(a, b) => Expr::Quotient(Box::new(a.fold()), Box::new(b.fold())),
            Expr::Pow(a, b) => Expr::Pow(Box::new(a.fold()), Box::new(b.fold())),
            Expr::Abs(a) => Expr::Abs(Box::new(a.fold())),
            Expr::Sin(a) => Expr::Sin(Box::new(a.fold())),
            Expr::Cos(a) => Expr::Cos(Box::new(a.fold())),
            Expr::Clip(a, lo, hi) => {
                Expr::Clip(Box::new(a.fold()), Box::new(lo.fold()), Box::new(hi.fold()))
            }
            Expr::ZeroCentered { x, up, down } => Expr::ZeroCentered {
                x: Box::new(x.fold()),
                up,
                down,
            },
            Expr::Table(mut t) => {
                t.inputs = std::mem::take(&mut t.inputs)
                    .into_iter()
                    .map(Expr::fold)
                    .collect();
                Expr::Table(t)
            }
            Expr::Switch(tests, default) => {
                // Tests that cannot hold are dropped; the first that always holds ends the
                // list (its value becomes the default).
                let zero = State::zero();
                let mut kept = Vec::new();
                let mut default = default.fold();
                for (c, v) in tests {
                    let mut has_var = false;
                    c.visit(&mut |e| has_var |= matches!(e, Expr::Var(_)));
                    if has_var {
                        kept.push((c, v.fold()));
                    } else if c.holds(&zero) {
                        default = v.fold();
                        break;
                    }
                }
                if kept.is_empty() {
                    return default;
                }
                Expr::Switch(kept, Box::new(default))
            }
            e => e,
        };
        if folded.vars().is_empty() && !constant(&folded) {
            return Expr::Const(folded.eval(&State::zero()));
        }
        folded
    }
}

impl State {
    /// Every variable zero.
    pub fn zero() -> State {
        State {
            alpha: 0.0,
            beta: 0.0,
            mach: 0.0,
            qbar_psf: 0.0,
            vt_fps: 0.0,
            vc_kts: 0.0,
            rates: [0.0; 3],
            controls: [0.0; 3],
            throttle: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_clamp_and_switches_take_the_first_test() {
        let t = Table {
            inputs: vec![Expr::Var(Var::Alpha)],
            rows: vec![0.0, 1.0],
            columns: vec![],
            layers: vec![],
            data: vec![2.0, 4.0],
        };
        let e = Expr::Table(Box::new(t));
        let mut s = State::zero();
        for (a, want) in [(-1.0, 2.0), (0.25, 2.5), (3.0, 4.0)] {
            s.alpha = a;
            assert_eq!(e.eval(&s), want);
        }
        let sw = Expr::Switch(
            vec![
                (
                    Cond::Compare(
                        Box::new(Expr::Var(Var::Alpha)),
                        Cmp::Gt,
                        Box::new(Expr::Const(0.5)),
                    ),
                    Expr::Const(1.0),
                ),
                (
                    Cond::Compare(
                        Box::new(Expr::Var(Var::Alpha)),
                        Cmp::Gt,
                        Box::new(Expr::Const(0.1)),
                    ),
                    Expr::Const(2.0),
                ),
            ],
            Box::new(Expr::Const(0.0)),
        );
        for (a, want) in [(0.6, 1.0), (0.3, 2.0), (0.1, 0.0)] {
            s.alpha = a;
            assert_eq!(sw.eval(&s), want);
        }
        // A constant test folds away.
        let c = Expr::Switch(
            vec![(
                Cond::Compare(
                    Box::new(Expr::Const(0.0)),
                    Cmp::Eq,
                    Box::new(Expr::Const(1.0)),
                ),
                Expr::Var(Var::Alpha),
            )],
            Box::new(Expr::Const(7.0)),
        );
        assert_eq!(c.fold(), Expr::Const(7.0));
    }
}
