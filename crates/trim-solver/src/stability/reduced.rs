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

use nalgebra::Vector3;

use super::dual::{cross, dot, mat_vec, Dual, V3};
use crate::model::{AeroCoeffs, Aircraft, ModelError};
use crate::trim::Root;

type D = Dual<8>;

/// State names, in order.
pub const STATE_NAMES: [&str; 8] = ["airspeed", "alpha", "beta", "p", "q", "r", "theta", "phi"];

/// An aero coefficient array element with its partials as a dual in (α, β, M).
fn coef(c: &[AeroCoeffs; 4], get: impl Fn(&AeroCoeffs) -> f64, da: &D, db: &D, dm: &D) -> D {
    let mut out = D::cst(get(&c[0]));
    let (ga, gb, gm) = (get(&c[1]), get(&c[2]), get(&c[3]));
    for k in 0..8 {
        out.du[k] = ga * da.du[k] + gb * db.du[k] + gm * dm.du[k];
    }
    out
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
    let mach = speed * (1.0 / a_sound);
    let c = ac.coeffs_with_partials(a0, b0, v0 / a_sound, r.cell as usize)?;
    let (da, db, dm) = (alpha + (-a0), beta + (-b0), mach + (-(v0 / a_sound)));
    let u_ctl = r.controls();
    let defl = [u_ctl.aileron_rad, u_ctl.elevator_rad, u_ctl.rudder_rad];
    // Thrust: held throttle (engine tables at the trim's power) or held thrust.
    let thrust = match (&ac.engine, ac.throttle_for(u_ctl.thrust_n, v0)) {
        (Some(e), Some(set)) => {
            let (t, dt) = e.thrust_and_mach_slope(set.power, v0 / a_sound, ac.altitude_m);
            // The tables' thrust at the trim's power is the trim's thrust (to rounding).
            let mut d = D::cst(t);
            d.du = dm.du.map(|g| g * dt);
            d
        }
        _ => D::cst(u_ctl.thrust_n),
    };
    let half_rho_s = 0.5 * p.air_density_kgpm3 * p.wing_area_m2;
    let b = p.b_diag();
    let bw: V3<8> = std::array::from_fn(|i| omega[i] * b[i]);
    let q_s = speed * speed * half_rho_s;
    let rate_s = speed * (0.5 * half_rho_s);
    // Eqs (1)–(2): force and torque/B, term by term as in `eom::f_dyn`.
    let mut force: V3<8> = [D::cst(0.0); 3];
    let mut torque_b: V3<8> = [D::cst(0.0); 3];
    for i in 0..3 {
        let cf0 = coef(&c, |k| k.cf0[i], &da, &db, &dm);
        let ct0 = coef(&c, |k| k.ct0[i], &da, &db, &dm);
        let mut f = cf0 * q_s;
        let mut t = ct0 * q_s;
        for j in 0..3 {
            f = f + coef(&c, |k| k.cfw[(i, j)], &da, &db, &dm) * bw[j] * rate_s;
            t = t + coef(&c, |k| k.ctw[(i, j)], &da, &db, &dm) * bw[j] * rate_s;
        }
        f = f + coef(&c, |k| k.cfh[(i, 0)], &da, &db, &dm) * thrust;
        t = t + coef(&c, |k| k.cth[(i, 0)], &da, &db, &dm) * thrust;
        for (j, d) in defl.iter().enumerate() {
            f = f + coef(&c, |k| k.cfh[(i, j + 1)], &da, &db, &dm) * q_s * *d;
            t = t + coef(&c, |k| k.cth[(i, j + 1)], &da, &db, &dm) * q_s * *d;
        }
        force[i] = f;
        torque_b[i] = t;
    }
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
