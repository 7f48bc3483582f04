//! The reduced dynamics in which a trim is a true equilibrium, and their exact Jacobian.
//!
//! A steady helix is a relative equilibrium: heading and position are cyclic, and altitude is
//! too with the air frozen at the trim's altitude (the usual convention, spins included). What
//! remains is eight states: x = [‖v‖, α, β, p, q, r, a, b], where (a, b) are gnomonic
//! coordinates of e3 on the unit sphere about the trim's e3₀,
//! e3 = (e3₀ + a·t_θ + b·t_φ)/‖…‖, with t_θ = ∂e3/∂θ and t_φ = (0, cos φ, −sin φ) (both unit
//! and orthogonal to e3₀ at every attitude, vertical included), so to first order a = δθ and
//! b = cos θ·δφ. Keeping e3 as a 3-vector would add a zero eigenvalue (its length is
//! conserved); two coordinates on the sphere do not.
//!
//! Controls are held: deflections fixed; for a model with an engine the *throttle* is held,
//! so thrust follows Mach (altitude frozen) through the engine tables; otherwise the thrust.
//! Everything is evaluated once on [`Dual<8>`], the coefficients entering with their exact
//! partials in α, β and M ([`Aircraft::coeffs_with_partials`]).

use nalgebra::{Matrix3, Matrix3x4, Vector3};

use super::dual::{cross, dot, mat_vec, Dual, V3};
use crate::model::{AeroCoeffs, Aircraft, ModelError};
use crate::trim::Root;

type D = Dual<8>;

/// State names, in order.
pub const STATE_NAMES: [&str; 8] = ["airspeed", "alpha", "beta", "p", "q", "r", "theta", "phi"];

/// The trim's factors of eqs (1)–(2) and their ‖v‖-slopes.
struct Factors {
    /// q̄S = ½ρS‖v‖².
    q_s: f64,
    /// d(q̄S)/d‖v‖.
    dq_s: f64,
    /// r_s = ¼ρS‖v‖, the rate terms' factor (q̄S times 1/(2‖v‖) of Bω/(2‖v‖)).
    rate_s: f64,
    /// dr_s/d‖v‖.
    drate_s: f64,
    /// Thrust, N.
    thrust: f64,
    /// dT/d‖v‖ (through Mach, throttle held; zero for a held thrust).
    dthrust: f64,
    /// Bω at the trim.
    bw: [f64; 3],
    /// B's diagonal.
    b: [f64; 3],
    /// Aileron, elevator, rudder, rad.
    defl: [f64; 3],
    /// Speed of sound, m/s (M = ‖v‖/a).
    a_sound: f64,
}

/// One component of the force or of torque/B (eqs 1–2), as a dual over the eight states.
/// `row` picks that component's coefficients from an array: (C^{·0}_i, row i of C^{·ω}, row i
/// of C^{·h}). The component is linear in the coefficients,
///   F(c) = q̄S c₀ + r_s c^ω·Bω + c^h₀ T + q̄S c^h_{1..3}·δ,
/// so its α-, β- and M-partials are F of the coefficients' partials with the factors at the
/// trim, and its ‖v‖- and ω-partials those of the factors at fixed coefficients: plain
/// arithmetic instead of duals through 16 coefficient products.
fn aero_component(
    c: &[AeroCoeffs; 4],
    f: &Factors,
    row: impl Fn(&AeroCoeffs) -> (f64, [f64; 3], [f64; 4]),
) -> D {
    // (c₀, c^ω·Bω, c^h₀, c^h_{1..3}·δ, c^ω) of one coefficient array.
    let parts = |k: &AeroCoeffs| {
        let (c0, cw, ch) = row(k);
        let w = cw[0] * f.bw[0] + cw[1] * f.bw[1] + cw[2] * f.bw[2];
        let d = ch[1] * f.defl[0] + ch[2] * f.defl[1] + ch[3] * f.defl[2];
        (c0, w, ch[0], d, cw)
    };
    let value = |k: &AeroCoeffs| {
        let (c0, w, h0, d, _) = parts(k);
        f.q_s * c0 + f.rate_s * w + h0 * f.thrust + f.q_s * d
    };
    let (c0, w, h0, d, cw) = parts(&c[0]);
    let mut out = D::cst(value(&c[0]));
    // ‖v‖: through M = ‖v‖/a in the coefficients, and through q̄S, r_s and T.
    out.du[0] =
        value(&c[3]) / f.a_sound + f.dq_s * c0 + f.drate_s * w + h0 * f.dthrust + f.dq_s * d;
    out.du[1] = value(&c[1]);
    out.du[2] = value(&c[2]);
    for j in 0..3 {
        out.du[3 + j] = f.rate_s * cw[j] * f.b[j];
    }
    out
}

fn row3(m: &Matrix3<f64>, i: usize) -> [f64; 3] {
    [m[(i, 0)], m[(i, 1)], m[(i, 2)]]
}

fn row4(m: &Matrix3x4<f64>, i: usize) -> [f64; 4] {
    [m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)]]
}

/// The 8×8 Jacobian (row i: d ẋ_i / d x_j) and the reduced dynamics at the trim (zero to
/// rounding for a real trim).
pub(crate) fn jacobian(ac: &Aircraft, r: &Root) -> Result<([[f64; 8]; 8], [f64; 8]), ModelError> {
    let (v0, a0, b0, w) = (r.airspeed_mps, r.alpha_rad, r.beta_rad, r.turn_rate_radps);
    let e30 = Vector3::from(r.e3);
    let (th, ph) = (r.theta_rad, r.phi_rad);
    let t1 = Vector3::new(-th.cos(), -th.sin() * ph.sin(), -th.sin() * ph.cos());
    let t2 = Vector3::new(0.0, ph.cos(), -ph.sin());
    let x: [D; 8] = [
        D::var(v0, 0),
        D::var(a0, 1),
        D::var(b0, 2),
        D::var(w * e30.x, 3),
        D::var(w * e30.y, 4),
        D::var(w * e30.z, 5),
        D::var(0.0, 6),
        D::var(0.0, 7),
    ];
    let p = &ac.mass;
    let (speed, alpha, beta) = (x[0], x[1], x[2]);
    let omega: V3<8> = [x[3], x[4], x[5]];
    // e3 from the chart.
    let u: V3<8> = std::array::from_fn(|i| x[6] * t1[i] + x[7] * t2[i] + e30[i]);
    let norm = dot(&u, &u).sqrt();
    let e3: V3<8> = u.map(|c| c / norm);
    // Airflow and coefficients (the trim's own control cell: deflections are held).
    let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
    let v: V3<8> = [speed * ca * cb, speed * sb, speed * sa * cb];
    let a_sound = p.speed_of_sound_mps;
    let c = ac.coeffs_with_partials(a0, b0, v0 / a_sound, r.cell as usize)?;
    let u_ctl = r.controls();
    let defl = [u_ctl.aileron_rad, u_ctl.elevator_rad, u_ctl.rudder_rad];
    // Thrust and its ‖v‖-slope: held throttle (the engine tables' Mach slope at the trim's
    // power, thrust following Mach) or held thrust.
    let t0 = u_ctl.thrust_n;
    let dt = ac
        .engine
        .as_ref()
        .and_then(|e| e.mach_slope_at_thrust(t0, v0 / a_sound, ac.altitude_m))
        .map_or(0.0, |dt_dm| dt_dm / a_sound);
    let half_rho_s = 0.5 * p.air_density_kgpm3 * p.wing_area_m2;
    let b = p.b_diag();
    let fac = Factors {
        q_s: v0 * v0 * half_rho_s,
        rate_s: v0 * (0.5 * half_rho_s),
        dq_s: 2.0 * v0 * half_rho_s,
        drate_s: 0.5 * half_rho_s,
        thrust: t0,
        dthrust: dt,
        bw: std::array::from_fn(|i| omega[i].re * b[i]),
        b: b.into(),
        defl,
        a_sound,
    };
    let force: V3<8> = std::array::from_fn(|i| {
        aero_component(&c, &fac, |k| (k.cf0[i], row3(&k.cfw, i), row4(&k.cfh, i)))
    });
    let torque_b: V3<8> = std::array::from_fn(|i| {
        aero_component(&c, &fac, |k| (k.ct0[i], row3(&k.ctw, i), row4(&k.cth, i)))
    });
    let torque: V3<8> = std::array::from_fn(|i| torque_b[i] * b[i]);
    let g = p.gravity_mps2;
    let wxv = cross(&omega, &v);
    let vdot: V3<8> = std::array::from_fn(|i| -wxv[i] + e3[i] * g + force[i] * (1.0 / p.mass_kg));
    let j = &p.inertia_kgm2;
    let jw = mat_vec(j, &omega);
    let he = ac.engine_momentum_kgm2ps;
    let h: V3<8> = std::array::from_fn(|i| jw[i] + he[i]);
    let wxh = cross(&omega, &h);
    let rhs: V3<8> = std::array::from_fn(|i| torque[i] - wxh[i]);
    let jinv = j.try_inverse().ok_or_else(|| ModelError::Invalid {
        field: "inertia_kgm2".into(),
        expected: "an invertible matrix".into(),
    })?;
    let wdot = mat_vec(&jinv, &rhs);
    // (‖v‖, α, β) rates.
    let vt_dot = dot(&v, &vdot) / speed;
    let alpha_dot = (v[0] * vdot[2] - v[2] * vdot[0]) / (v[0] * v[0] + v[2] * v[2]);
    let beta_dot = (vdot[1] * speed - v[1] * vt_dot) / (speed * speed * cb);
    // ė3 = −ω × e3, through the chart: u = e3 / (e3₀·e3), ȧ = t_θ·u̇, ḃ = t_φ·u̇.
    let e3dot = cross(&e3, &omega);
    let e30d: V3<8> = [D::cst(e30.x), D::cst(e30.y), D::cst(e30.z)];
    let s = dot(&e30d, &e3);
    let sdot = dot(&e30d, &e3dot);
    let udot: V3<8> = std::array::from_fn(|i| e3dot[i] / s - e3[i] * sdot / (s * s));
    let t1d: V3<8> = [D::cst(t1.x), D::cst(t1.y), D::cst(t1.z)];
    let t2d: V3<8> = [D::cst(t2.x), D::cst(t2.y), D::cst(t2.z)];
    let f = [
        vt_dot,
        alpha_dot,
        beta_dot,
        wdot[0],
        wdot[1],
        wdot[2],
        dot(&t1d, &udot),
        dot(&t2d, &udot),
    ];
    let mut jac = [[0.0; 8]; 8];
    for (row, fi) in jac.iter_mut().zip(&f) {
        *row = fi.du;
    }
    Ok((jac, f.map(|d| d.re)))
}
