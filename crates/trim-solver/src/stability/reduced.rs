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
//!
//! The Jacobian is the chain rule written out on the states' structure: the aerodynamic
//! force and torque with their exact partials (the coefficients' partials in α, β and M from
//! [`Aircraft::coeffs_with_partials`], [`aero_component`]), then the kinematics, where most
//! partials vanish (the airflow depends on ‖v‖, α, β only, the attitude on a, b only, the rates
//! on p, q, r only). The same dynamics evaluated on [`Dual<8>`] numbers throughout, the
//! Jacobian's first form, is kept as the tests' oracle (reduced_oracle.rs): the two agree to
//! rounding, and central differences of the independent EOM check both (tests/it/stability.rs).

use nalgebra::{Matrix3, Matrix3x4, Vector3};

use super::dual::Dual;
use crate::model::{AeroCoeffs, Aircraft, ModelError};
use crate::trim::Root;

pub(super) type D = Dual<8>;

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

/// What both forms of the Jacobian start from: the trim's state, the chart's tangents, and
/// the aerodynamic force and torque with their partials in (‖v‖, α, β, p, q, r).
pub(super) struct Setup {
    /// ‖v‖ (m/s), α, β (rad).
    pub(super) v0: f64,
    pub(super) a0: f64,
    pub(super) b0: f64,
    /// Body rates at the trim, ω = ψ̇ e3₀, rad/s.
    pub(super) omega: [f64; 3],
    /// The trim's e3 and the chart's tangents t_θ, t_φ.
    pub(super) e30: Vector3<f64>,
    pub(super) t1: Vector3<f64>,
    pub(super) t2: Vector3<f64>,
    /// Aerodynamic and thrust force, N, and torque, N·m, body axes, with partials.
    pub(super) force: [D; 3],
    pub(super) torque: [D; 3],
}

/// The trim's [`Setup`]: its chart, and the force and torque from the coefficients of its own
/// control cell (deflections held) with their partials.
pub(super) fn setup(ac: &Aircraft, r: &Root) -> Result<Setup, ModelError> {
    let (v0, a0, b0, w) = (r.airspeed_mps, r.alpha_rad, r.beta_rad, r.turn_rate_radps);
    let e30 = Vector3::from(r.e3);
    let (th, ph) = (r.theta_rad, r.phi_rad);
    let t1 = Vector3::new(-th.cos(), -th.sin() * ph.sin(), -th.sin() * ph.cos());
    let t2 = Vector3::new(0.0, ph.cos(), -ph.sin());
    let omega = [w * e30.x, w * e30.y, w * e30.z];
    let p = &ac.mass;
    // Coefficients of the trim's own control cell (deflections are held).
    let a_sound = ac.air.speed_of_sound_mps;
    let u_ctl = r.controls();
    let defl = [u_ctl.aileron_rad, u_ctl.elevator_rad, u_ctl.rudder_rad];
    // Quadratic terms at the trim's own deflections: the full model's partials.
    let c = ac.coeffs_with_partials_at(a0, b0, v0 / a_sound, r.cell as usize, defl)?;
    // Thrust and its ‖v‖-slope: held throttle (the engine tables' Mach slope at the trim's
    // power, thrust following Mach) or held thrust.
    let t0 = u_ctl.thrust_n;
    let dt = ac
        .engine
        .as_ref()
        .and_then(|e| e.mach_slope_at_thrust(t0, v0 / a_sound, ac.altitude_m))
        .map_or(0.0, |dt_dm| dt_dm / a_sound);
    let half_rho_s = 0.5 * ac.air.density_kgpm3 * p.wing_area_m2;
    let b = p.b_diag();
    let fac = Factors {
        q_s: v0 * v0 * half_rho_s,
        rate_s: v0 * (0.5 * half_rho_s),
        dq_s: 2.0 * v0 * half_rho_s,
        drate_s: 0.5 * half_rho_s,
        thrust: t0,
        dthrust: dt,
        bw: std::array::from_fn(|i| omega[i] * b[i]),
        b: b.into(),
        defl,
        a_sound,
    };
    let force: [D; 3] = std::array::from_fn(|i| {
        aero_component(&c, &fac, |k| (k.cf0[i], row3(&k.cfw, i), row4(&k.cfh, i)))
    });
    let torque: [D; 3] = std::array::from_fn(|i| {
        aero_component(&c, &fac, |k| (k.ct0[i], row3(&k.ctw, i), row4(&k.cth, i))) * b[i]
    });
    Ok(Setup {
        v0,
        a0,
        b0,
        omega,
        e30,
        t1,
        t2,
        force,
        torque,
    })
}

type V = [f64; 3];

fn cross(a: &V, b: &V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &V, b: &V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn mat_vec(m: &Matrix3<f64>, v: &V) -> V {
    std::array::from_fn(|i| m[(i, 0)] * v[0] + m[(i, 1)] * v[1] + m[(i, 2)] * v[2])
}

/// Unit vector k.
fn unit(k: usize) -> V {
    std::array::from_fn(|i| (i == k) as u8 as f64)
}

/// The 8×8 Jacobian (row i: d ẋ_i / d x_j) and the reduced dynamics at the trim (zero to
/// rounding for a real trim). Each row is the derivative of one line of the dynamics, below,
/// by the chain rule (product and quotient rules as dual numbers would apply them, so the
/// terms with the trim's tiny residual ẋ stay in).
///
/// One piece: row by row the derivative of the dynamics' lines in their order, to be read side
/// by side with them (docs/paper-notes.md, "Stability").
pub(crate) fn jacobian(ac: &Aircraft, r: &Root) -> Result<([[f64; 8]; 8], [f64; 8]), ModelError> {
    let st = setup(ac, r)?;
    let p = &ac.mass;
    let (v0, w) = (st.v0, st.omega);
    // e3 on the chart at (a, b) = (0, 0): e3 = u/‖u‖ with u = e3₀ + a t_θ + b t_φ, so
    // ∂e3/∂a = (t_θ − e3 ∂‖u‖/∂a)/‖u‖ with ∂‖u‖/∂a = u·t_θ/‖u‖ (zero to rounding).
    let u: V = st.e30.into();
    let norm = dot(&u, &u).sqrt();
    let e3: V = u.map(|c| c / norm);
    let de3 = [st.t1, st.t2].map(|t| {
        let t: V = t.into();
        let dn = dot(&u, &t) / norm;
        std::array::from_fn::<f64, 3, _>(|i| (t[i] - e3[i] * dn) / norm)
    });
    // Airflow v = ‖v‖ (cos α cos β, sin β, sin α cos β) and its partials: dv[j] = ∂v/∂x_j for
    // x_j = ‖v‖, α, β (the other states do not move it).
    let (sa, ca) = st.a0.sin_cos();
    let (sb, cb) = st.b0.sin_cos();
    let v: V = [v0 * ca * cb, v0 * sb, v0 * sa * cb];
    let dv: [V; 3] = [
        [ca * cb, sb, sa * cb],
        [-v0 * sa * cb, 0.0, v0 * ca * cb],
        [-v0 * ca * sb, v0 * cb, -v0 * sa * sb],
    ];
    // v̇ = −ω × v + g e3 + F/m (eq 1), and its partials: dvdot[i][j] = ∂v̇_i/∂x_j.
    let g = p.gravity_mps2;
    let inv_m = 1.0 / p.mass_kg;
    let wxv = cross(&w, &v);
    let vdot: V = std::array::from_fn(|i| -wxv[i] + e3[i] * g + st.force[i].re * inv_m);
    let mut dvdot = [[0.0; 8]; 3];
    for (i, row) in dvdot.iter_mut().enumerate() {
        for (x, d) in row.iter_mut().zip(&st.force[i].du) {
            *x = d * inv_m;
        }
    }
    for j in 0..3 {
        // −ω × ∂v/∂x_j for ‖v‖, α, β; −e_k × v for ω_k; g ∂e3/∂a, g ∂e3/∂b.
        let a = cross(&w, &dv[j]);
        let b = cross(&unit(j), &v);
        for i in 0..3 {
            dvdot[i][j] -= a[i];
            dvdot[i][3 + j] -= b[i];
        }
    }
    for (k, d) in de3.iter().enumerate() {
        for i in 0..3 {
            dvdot[i][6 + k] += d[i] * g;
        }
    }
    // ω̇ = J⁻¹ (T − ω × (Jω + h_eng)) (eq 2); the torque does not depend on the attitude.
    let jm = &p.inertia_kgm2;
    let jw = mat_vec(jm, &w);
    let he = ac.engine_momentum_kgm2ps;
    let h: V = std::array::from_fn(|i| jw[i] + he[i]);
    let wxh = cross(&w, &h);
    let rhs: V = std::array::from_fn(|i| st.torque[i].re - wxh[i]);
    let jinv = jm.try_inverse().ok_or_else(|| ModelError::Invalid {
        field: "inertia_kgm2".into(),
        expected: "an invertible matrix".into(),
    })?;
    let wdot = mat_vec(&jinv, &rhs);
    let mut drhs = [[0.0; 8]; 3];
    for (i, row) in drhs.iter_mut().enumerate() {
        row.copy_from_slice(&st.torque[i].du);
    }
    for k in 0..3 {
        // ∂(ω × h)/∂ω_k = e_k × h + ω × (J e_k).
        let ek = unit(k);
        let a = cross(&ek, &h);
        let b = cross(&w, &mat_vec(jm, &ek));
        for i in 0..3 {
            drhs[i][3 + k] -= a[i] + b[i];
        }
    }
    let dwdot: [[f64; 8]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            jinv[(i, 0)] * drhs[0][j] + jinv[(i, 1)] * drhs[1][j] + jinv[(i, 2)] * drhs[2][j]
        })
    });
    // ∂v/∂x_j, zero beyond (‖v‖, α, β).
    let dv_at = |i: usize, j: usize| if j < 3 { dv[j][i] } else { 0.0 };
    let mut jac = [[0.0; 8]; 8];
    // ‖v‖˙ = v·v̇/‖v‖.
    let vt_dot = dot(&v, &vdot) / v0;
    for j in 0..8 {
        let dnum: f64 = (0..3)
            .map(|i| dv_at(i, j) * vdot[i] + v[i] * dvdot[i][j])
            .sum();
        let dden = (j == 0) as u8 as f64;
        jac[0][j] = (dnum - vt_dot * dden) / v0;
    }
    // α̇ = (v_x v̇_z − v_z v̇_x)/(v_x² + v_z²).
    let den = v[0] * v[0] + v[2] * v[2];
    let alpha_dot = (v[0] * vdot[2] - v[2] * vdot[0]) / den;
    for j in 0..8 {
        let dnum = dv_at(0, j) * vdot[2] + v[0] * dvdot[2][j]
            - (dv_at(2, j) * vdot[0] + v[2] * dvdot[0][j]);
        let dden = 2.0 * (v[0] * dv_at(0, j) + v[2] * dv_at(2, j));
        jac[1][j] = (dnum - alpha_dot * dden) / den;
    }
    // β̇ = (v̇_y ‖v‖ − v_y ‖v‖˙)/(‖v‖² cos β).
    let den = v0 * v0 * cb;
    let beta_dot = (vdot[1] * v0 - v[1] * vt_dot) / den;
    for j in 0..8 {
        let ds = (j == 0) as u8 as f64;
        let dnum = dvdot[1][j] * v0 + vdot[1] * ds - (dv_at(1, j) * vt_dot + v[1] * jac[0][j]);
        let dden = 2.0 * v0 * ds * cb - v0 * v0 * sb * ((j == 2) as u8 as f64);
        jac[2][j] = (dnum - beta_dot * dden) / den;
    }
    jac[3..6].copy_from_slice(&dwdot);
    // The chart: ė3 = e3 × ω, u̇ = ė3/s − e3 ṡ/s² with s = e3₀·e3, ȧ = t_θ·u̇, ḃ = t_φ·u̇.
    let e30: V = st.e30.into();
    let e3dot = cross(&e3, &w);
    let s = dot(&e30, &e3);
    let sdot = dot(&e30, &e3dot);
    let udot: V = std::array::from_fn(|i| e3dot[i] / s - e3[i] * sdot / (s * s));
    // Partials of ė3, e3 and s: ė3 in ω_k (e3 × e_k) and in a, b (∂e3 × ω).
    let mut de3dot = [[0.0; 8]; 3];
    let mut de3_full = [[0.0; 8]; 3];
    let mut ds = [0.0; 8];
    for k in 0..3 {
        let c = cross(&e3, &unit(k));
        for i in 0..3 {
            de3dot[i][3 + k] = c[i];
        }
    }
    for (k, d) in de3.iter().enumerate() {
        let c = cross(d, &w);
        for i in 0..3 {
            de3dot[i][6 + k] = c[i];
            de3_full[i][6 + k] = d[i];
        }
        ds[6 + k] = dot(&e30, d);
    }
    let (t1, t2): (V, V) = (st.t1.into(), st.t2.into());
    let (s2, e3dot_s) = (s * s, e3dot.map(|c| c / s));
    let term2: V = std::array::from_fn(|i| e3[i] * sdot / s2);
    for j in 0..8 {
        let dsdot: f64 = (0..3).map(|i| e30[i] * de3dot[i][j]).sum();
        let du: V = std::array::from_fn(|i| {
            let d1 = (de3dot[i][j] - e3dot_s[i] * ds[j]) / s;
            let dp = de3_full[i][j] * sdot + e3[i] * dsdot;
            let d2 = (dp - term2[i] * (2.0 * s * ds[j])) / s2;
            d1 - d2
        });
        jac[6][j] = dot(&t1, &du);
        jac[7][j] = dot(&t2, &du);
    }
    let f = [
        vt_dot,
        alpha_dot,
        beta_dot,
        wdot[0],
        wdot[1],
        wdot[2],
        dot(&t1, &udot),
        dot(&t2, &udot),
    ];
    Ok((jac, f))
}

#[cfg(test)]
#[path = "reduced_oracle.rs"]
mod oracle;
