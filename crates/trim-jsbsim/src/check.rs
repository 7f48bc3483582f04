//! The imported model against the functions it came from: forces and moments computed
//! directly from the resolved JSBSim functions (tables clamped, switches, clips) and from
//! the coefficient tables, at random states, in coefficient units. And the calibrated
//! airspeed as JSBSim computes it from Mach (FGAuxiliary::VcalibratedFromMach).

use trim_model::TabularAero;

use crate::assemble::{AeroAxis, AxisFunction, Reference};
use crate::expr::State;

/// Largest difference accepted, coefficient units (q̄S, q̄Sb, q̄Sc̄). Tables reproduce
/// JSBSim's tables, switches and clips to rounding, bends in a deflection among its axis's
/// breakpoints (in δ·g(M) where a Mach schedule moves them: the f16's flaperon); what they
/// cannot is a bend that moves with α or β, or a deflection through sin, cos or a power
/// (taken as its secant over the surface's range), reported with the difference measured
/// here.
pub const TOLERANCE: f64 = 1e-3;

/// Below this, the model is exact (to rounding).
pub const EXACT: f64 = 1e-9;

/// Ratio of specific heats.
const GAMMA: f64 = 1.4;
/// JSBSim's standard sea-level pressure, lbf/ft².
const P_SL_PSF: f64 = 2116.228;

/// JSBSim's standard sea-level speed of sound, ft/s: √(γ R T₀) with R = R*/M_air in ft²/(s² °R)
/// (8.31432 J/(mol K), 28.9645 g/mol, 1.8 °R/K, 0.3048 m/ft) and T₀ = 518.67 °R.
fn a_sl_fps() -> f64 {
    let r = 8.31432 / (1.8 * 0.3048 * 0.3048 * 0.028_964_5);
    (GAMMA * r * 518.67).sqrt()
}

/// Total pressure behind a pitot (normal shock above Mach 1: the Rayleigh formula).
fn pitot_total(mach: f64, p: f64) -> f64 {
    let a = (GAMMA - 1.0) / 2.0;
    let b = GAMMA / (GAMMA - 1.0);
    let c = 2.0 * b;
    let d = 1.0 / (GAMMA - 1.0);
    let coeff = (0.5 * (GAMMA + 1.0)).powf(b) * ((GAMMA + 1.0) / (GAMMA - 1.0)).powf(d);
    if mach < 0.0 {
        p
    } else if mach < 1.0 {
        p * (1.0 + a * mach * mach).powf(b)
    } else {
        p * coeff * mach.powf(c) / (c * mach * mach - 1.0).powf(d)
    }
}

/// The Mach number of an impact pressure (eqs 4.12 and 4.17 of JSBSim's source).
fn mach_from_impact(qc: f64, p: f64) -> f64 {
    let a = 2.0 / (GAMMA - 1.0);
    let b = (GAMMA - 1.0) / GAMMA;
    let c = 2.0 / b;
    let d = 0.5 * a;
    let coeff =
        (0.5 * (GAMMA + 1.0)).powf(-0.25 * c) * (0.5 * (GAMMA + 1.0) / GAMMA).powf(-0.5 * d);
    let big_a = qc / p + 1.0;
    let mut m = (a * (big_a.powf(b) - 1.0)).sqrt();
    if m > 1.0 {
        for _ in 0..10 {
            m = coeff * (big_a * (1.0 - 1.0 / (c * m * m)).powf(d)).sqrt();
        }
    }
    m
}

/// Calibrated airspeed, kt, at Mach `mach` and static pressure `p_psf`.
pub fn vc_of_mach(mach: f64, p_psf: f64) -> f64 {
    let qc = pitot_total(mach, p_psf) - p_psf;
    a_sl_fps() * mach_from_impact(qc, P_SL_PSF) / 1.687_809_857_101_195_6
}

/// The Mach number at which the calibrated airspeed is `vc_kts` (bisection; it rises with
/// Mach).
pub fn mach_of_vc(vc_kts: f64, p_psf: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 10.0);
    if vc_kts <= 0.0 {
        return 0.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if vc_of_mach(mid, p_psf) < vc_kts {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The worst difference found, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Worst {
    /// Coefficient units.
    pub error: f64,
    /// The state, for the message.
    pub at: String,
    /// How many states were compared.
    pub states: usize,
}

/// A small deterministic generator (the comparison must be the same on every run).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Compares at 2 000 random states: α from −0.6 to 1.6 rad, β within ±0.6 rad, Mach 0–2, the
/// rates ±0.2 in b/2V and c̄/2V units, the deflections over the ranges the FCS states (±0.6
/// rad where it states none), the cell control within its tables.
///
/// One piece: at each random state the JSBSim functions and the imported model are evaluated
/// side by side from the same derived quantities, and the largest difference kept.
pub fn compare(
    functions: &[AxisFunction],
    aero: &TabularAero,
    r: Reference,
    p_psf: f64,
    ranges: [Option<(f64, f64)>; 3],
) -> Result<Worst, String> {
    let mut rng = Lcg(0x5eed);
    let mut worst = Worst {
        error: 0.0,
        at: String::new(),
        states: 0,
    };
    let vt = 400.0;
    let qbar = 150.0;
    let b = [r.span_ft, r.chord_ft, r.span_ft];
    let vc_at = |m: f64| vc_of_mach(m, p_psf);
    let cell_controls = aero.cell_controls();
    let last_cell = aero.cell_count() - 1;
    for _ in 0..2000 {
        let (alpha, beta, mach) = (
            rng.range(-0.6, 1.6),
            rng.range(-0.6, 0.6),
            rng.range(0.0, 2.0),
        );
        let rates = std::array::from_fn(|k| rng.range(-0.2, 0.2) * 2.0 * vt / b[k]);
        // The cells' deflections within the tables' range at this Mach (JSBSim clamps the
        // tables beyond it, where the model's end cells are outside_cell).
        let (first, last) = (aero.cell_ranges(0, mach), aero.cell_ranges(last_cell, mach));
        let controls = std::array::from_fn(|k| {
            let (lo, hi) = ranges[k].unwrap_or((-0.6, 0.6));
            if cell_controls.contains(&(k + 1)) {
                rng.range(lo.max(first[k].0), hi.min(last[k].1))
            } else {
                rng.range(lo, hi)
            }
        });
        let s = State {
            alpha,
            beta,
            mach,
            qbar_psf: qbar,
            vt_fps: vt,
            vc_kts: 0.0,
            rates,
            controls,
            throttle: 0.0,
        };
        let s = State {
            vc_kts: vc_at(s.mach),
            ..s
        };
        // Direct: the functions summed per axis, then forces to body axes as JSBSim does.
        let mut native = [0.0; 6];
        let mut wind = false;
        for f in functions {
            let v = f.expr.eval(&s);
            let (i, sign) = match f.axis {
                AeroAxis::Drag => {
                    wind = true;
                    (0, -1.0)
                }
                AeroAxis::Side | AeroAxis::Y => (1, 1.0),
                AeroAxis::Lift => {
                    wind = true;
                    (2, -1.0)
                }
                AeroAxis::X => (0, 1.0),
                AeroAxis::Z => (2, 1.0),
                AeroAxis::Axial => (0, -1.0),
                AeroAxis::Normal => (2, -1.0),
                AeroAxis::Roll => (3, 1.0),
                AeroAxis::Pitch => (4, 1.0),
                AeroAxis::Yaw => (5, 1.0),
            };
            native[i] += sign * v;
        }
        let mut force = [native[0], native[1], native[2]];
        if wind {
            let (sa, ca) = s.alpha.sin_cos();
            let (sb, cb) = s.beta.sin_cos();
            let t = [
                [ca * cb, -ca * sb, -sa],
                [sb, cb, 0.0],
                [sa * cb, -sa * sb, ca],
            ];
            force = std::array::from_fn(|i| (0..3).map(|k| t[i][k] * native[k]).sum());
        }
        // The model: C^{f0} + C^{fω} ω̂ + C^{fh} (0, δ), moments alike, times q̄S (B); the
        // quadratic terms linearised at δ itself, where the tangent is the term.
        let defl = s.controls;
        let cell = aero.cell_of(defl, s.mach);
        let c = aero
            .coeffs(s.alpha, s.beta, s.mach, cell, defl)
            .map_err(|e| format!("the imported tables at α {:.3}: {e}", s.alpha))?;
        let w_hat: [f64; 3] = std::array::from_fn(|k| s.rates[k] * b[k] / (2.0 * vt));
        let h = [0.0, defl[0], defl[1], defl[2]];
        for i in 0..6 {
            let (c0, cw, ch, len) = if i < 3 {
                (
                    c.cf0[i],
                    c.cfw.row(i).into_owned(),
                    c.cfh.row(i).into_owned(),
                    1.0,
                )
            } else {
                (
                    c.ct0[i - 3],
                    c.ctw.row(i - 3).into_owned(),
                    c.cth.row(i - 3).into_owned(),
                    b[i - 3],
                )
            };
            let model = c0
                + (0..3).map(|k| cw[k] * w_hat[k]).sum::<f64>()
                + (1..4).map(|k| ch[k] * h[k]).sum::<f64>();
            let direct = if i < 3 { force[i] } else { native[i] } / (qbar * r.area_ft2 * len);
            let e = (model - direct).abs();
            if e > worst.error {
                worst.error = e;
                worst.at = format!(
                    "α {:.4}, β {:.4}, Mach {:.3}, deflections {:?}, {} ({} direct, {} model)",
                    s.alpha,
                    s.beta,
                    s.mach,
                    defl,
                    ["force x", "force y", "force z", "roll", "pitch", "yaw"][i],
                    direct,
                    model
                );
            }
        }
        worst.states += 1;
    }
    Ok(worst)
}
