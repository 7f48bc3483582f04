//! What each property the aero reads is at a trim: a flight-state variable, a control
//! surface (the trim's unknowns), a constant of the aircraft, an aero `<function>`, the
//! steady output of an FCS component (expanded, so FCS-scheduled surfaces such as the f16's
//! leading-edge flap are computed as JSBSim computes them), or a property frozen at a
//! documented default (overridable with `--set`).

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};

use roxmltree::Node;

use crate::error::ImportError;
use crate::expr::{Expr, Var};
use crate::{fcs, function, xml};

/// Where a property's definition lives.
#[derive(Clone, Copy)]
pub struct Def<'a, 'i> {
    /// The file it is in.
    pub file: &'a str,
    /// The `<function>` or the FCS component.
    pub node: Node<'a, 'i>,
}

/// How a property a trim reads was taken, for the import report.
#[derive(Debug, Clone, PartialEq)]
pub enum Taken {
    /// Frozen at a value (a default or `--set`).
    Frozen(f64),
    /// The steady output of an FCS component, evaluated from the flight state.
    Scheduled,
}

/// The properties of one aircraft, resolved on demand and remembered.
pub struct Resolver<'a, 'i> {
    /// Aero and system `<function>`s by property.
    pub functions: HashMap<String, Def<'a, 'i>>,
    /// FCS components by every property they write.
    pub components: HashMap<String, Def<'a, 'i>>,
    /// Properties that are a control surface times a factor (the surfaces the aero reads
    /// and the FCS nodes a surface is a linear image of).
    pub controls: HashMap<String, Expr>,
    /// Constants of the aircraft (metrics) and of the flight condition (altitude, air).
    pub constants: HashMap<String, f64>,
    /// `--set PROPERTY=VALUE`: wins over every definition.
    pub set: BTreeMap<String, f64>,
    /// Defaults for properties nothing defines (gear up, flaps and speed brake retracted,
    /// out of ground effect, weight off wheels).
    pub defaults: BTreeMap<String, f64>,
    /// Wing span and chord, ft (for bi2vel and ci2vel).
    pub span_ft: f64,
    /// Mean aerodynamic chord, ft.
    pub chord_ft: f64,
    /// Wing area, ft² (for `aero/cl-squared`).
    pub area_ft2: f64,
    /// The functions of the LIFT axis (for `aero/cl-squared`, which FGAerodynamics computes
    /// from their sum).
    pub lift_functions: Vec<String>,
    memo: RefCell<HashMap<String, Expr>>,
    stack: RefCell<Vec<String>>,
    /// What was frozen or scheduled, for the report.
    pub taken: RefCell<BTreeMap<String, Taken>>,
    /// The entries of `controls` some definition read.
    pub used_controls: RefCell<std::collections::BTreeSet<String>>,
    /// `fcs/mag-…` properties read, with the surface each is the magnitude of.
    pub magnitudes: RefCell<BTreeMap<String, String>>,
}

/// The flight-state properties JSBSim's aero functions read, as variables.
fn state_property(name: &str, span_ft: f64, chord_ft: f64) -> Option<Expr> {
    let deg = 180.0 / std::f64::consts::PI;
    let v = |v: Var| Expr::Var(v);
    let times = |k: f64, e: Expr| Expr::Product(vec![Expr::Const(k), e]);
    Some(match name {
        "aero/alpha-rad" => v(Var::Alpha),
        "aero/alpha-deg" => times(deg, v(Var::Alpha)),
        "aero/beta-rad" => v(Var::Beta),
        "aero/beta-deg" => times(deg, v(Var::Beta)),
        "aero/mag-beta-rad" => Expr::Abs(Box::new(v(Var::Beta))),
        "aero/mag-beta-deg" => times(deg, Expr::Abs(Box::new(v(Var::Beta)))),
        "velocities/mach" => v(Var::Mach),
        "aero/qbar-psf" => v(Var::Qbar),
        "velocities/vt-fps" | "velocities/vtrue-fps" => v(Var::Vt),
        "velocities/vtrue-kts" => times(1.0 / 1.687_809_857_101_195_6, v(Var::Vt)),
        "velocities/vc-kts" => v(Var::VcKts),
        "velocities/vc-fps" => times(1.687_809_857_101_195_6, v(Var::VcKts)),
        "velocities/p-aero-rad_sec" | "velocities/p-rad_sec" => v(Var::Rate(0)),
        "velocities/q-aero-rad_sec" | "velocities/q-rad_sec" => v(Var::Rate(1)),
        "velocities/r-aero-rad_sec" | "velocities/r-rad_sec" => v(Var::Rate(2)),
        "aero/bi2vel" => Expr::Quotient(Box::new(Expr::Const(span_ft / 2.0)), Box::new(v(Var::Vt))),
        "aero/ci2vel" => {
            Expr::Quotient(Box::new(Expr::Const(chord_ft / 2.0)), Box::new(v(Var::Vt)))
        }
        _ => return None,
    })
}

/// Properties JSBSim computes from the flight state: never frozen silently.
const STATE_PREFIXES: [&str; 11] = [
    "aero/",
    "velocities/",
    "accelerations/",
    "attitude/",
    "flight-path/",
    "propulsion/",
    "inertia/",
    "atmosphere/",
    "position/",
    "forces/",
    "moments/",
];

/// Properties the closed form cannot take: rates of change and the attitude, which no
/// steady aero depends on.
fn refused_property(name: &str) -> Option<&'static str> {
    if name.starts_with("aero/alphadot") || name.starts_with("aero/betadot") {
        return Some("α̇ and β̇ are zero at a trim but enter the stability Jacobian, which does not take them yet; `--set aero/alphadot-rad_sec=0` (and betadot) trims without them, the stability then lacking their terms");
    }
    if name.starts_with("attitude/") {
        return Some("the aero of a trim cannot depend on the attitude");
    }
    None
}

impl<'a, 'i> Resolver<'a, 'i> {
    /// An empty resolver for an aircraft of this span and chord (ft).
    pub fn new(span_ft: f64, chord_ft: f64, area_ft2: f64) -> Self {
        Self {
            functions: HashMap::new(),
            components: HashMap::new(),
            controls: HashMap::new(),
            constants: HashMap::new(),
            set: BTreeMap::new(),
            defaults: BTreeMap::new(),
            span_ft,
            chord_ft,
            area_ft2,
            lift_functions: Vec::new(),
            memo: RefCell::new(HashMap::new()),
            stack: RefCell::new(Vec::new()),
            taken: RefCell::new(BTreeMap::new()),
            used_controls: RefCell::new(Default::default()),
            magnitudes: RefCell::new(BTreeMap::new()),
        }
    }

    /// The expression of property `name`, read at `at` (for errors).
    pub fn resolve(&self, file: &str, name: &str, at: Node<'_, '_>) -> Result<Expr, ImportError> {
        if let Some(&x) = self.set.get(name) {
            self.taken
                .borrow_mut()
                .insert(name.to_string(), Taken::Frozen(x));
            return Ok(Expr::Const(x));
        }
        if let Some(e) = self.controls.get(name) {
            self.used_controls.borrow_mut().insert(name.to_string());
            return Ok(e.clone());
        }
        if let Some(e) = state_property(name, self.span_ft, self.chord_ft) {
            return Ok(e);
        }
        // FGFCS's own `fcs/mag-…-pos-rad`: the magnitude of a surface the trim solves for.
        if let Some(base) = name.strip_prefix("fcs/mag-") {
            let base = format!("fcs/{base}");
            if self.controls.contains_key(&base) {
                let e = self.resolve(file, &base, at)?;
                self.magnitudes.borrow_mut().insert(name.to_string(), base);
                return Ok(Expr::Abs(Box::new(e)));
            }
        }
        if let Some(reason) = refused_property(name) {
            return Err(ImportError::Refused {
                file: file.to_string(),
                part: format!("property {name} at {}", xml::path(at)),
                reason: reason.into(),
            });
        }
        if let Some(&c) = self.constants.get(name) {
            return Ok(Expr::Const(c));
        }
        if name == "aero/cl-squared" {
            // FGAerodynamics: (lift / (q̄ S))², the lift being the LIFT axis's sum.
            let mut lift = Vec::new();
            for f in &self.lift_functions {
                lift.push(self.resolve(file, f, at)?);
            }
            let cl = Expr::Quotient(
                Box::new(Expr::Sum(lift)),
                Box::new(Expr::Product(vec![
                    Expr::Var(Var::Qbar),
                    Expr::Const(self.area_ft2),
                ])),
            );
            return Ok(Expr::Pow(Box::new(cl), Box::new(Expr::Const(2.0))));
        }
        if let Some(e) = self.memo.borrow().get(name) {
            return Ok(e.clone());
        }
        if self.stack.borrow().iter().any(|s| s == name) {
            let chain = self.stack.borrow().join(" → ");
            return Err(ImportError::Refused {
                file: file.to_string(),
                part: format!("property {name}"),
                reason: format!("it depends on itself ({chain} → {name}): a loop has no steady value the import can compute"),
            });
        }
        self.stack.borrow_mut().push(name.to_string());
        let out = self.define(file, name);
        self.stack.borrow_mut().pop();
        let e = out?.fold();
        self.memo.borrow_mut().insert(name.to_string(), e.clone());
        Ok(e)
    }

    fn define(&self, reader: &str, name: &str) -> Result<Expr, ImportError> {
        if let Some(d) = self.functions.get(name) {
            let mut resolve = |n: &str, at: Node<'_, '_>| self.resolve(d.file, n, at);
            return function::function(d.file, d.node, &mut resolve);
        }
        if let Some(d) = self.components.get(name) {
            let mut resolve = |n: &str, at: Node<'_, '_>| self.resolve(d.file, n, at);
            let e = fcs::component(d.file, d.node, &mut resolve)?;
            self.taken
                .borrow_mut()
                .insert(name.to_string(), Taken::Scheduled);
            return Ok(e);
        }
        let x = match self.defaults.get(name) {
            Some(&x) => x,
            // Configuration (fcs/, gear/, ...) nothing defines is frozen at 0; a flight-state
            // quantity JSBSim computes that the import does not know is refused, not guessed.
            None if STATE_PREFIXES.iter().any(|p| name.starts_with(p)) => {
                return Err(ImportError::Refused {
                    file: reader.to_string(),
                    part: format!("property {name}"),
                    reason: "a flight-state quantity JSBSim computes that the import does not know (set it with --set to freeze it)".into(),
                })
            }
            None => 0.0,
        };
        self.taken
            .borrow_mut()
            .insert(name.to_string(), Taken::Frozen(x));
        Ok(Expr::Const(x))
    }
}
