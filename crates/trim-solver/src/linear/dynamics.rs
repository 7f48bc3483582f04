//! The twelve-state flat-earth 6-DOF, written once over [`Dual<N>`] numbers: with N = 0 it is
//! the plain dynamics (the tests reproduce Stevens, Lewis & Johnson's Table 3.5-2 with it), with
//! N = 16 it carries the exact partials in the twelve states and four inputs, the linear
//! model's A, B, C, D.
//!
//! States x = [‖v‖, α, β, φ, θ, ψ, p, q, r, north, east, altitude] (m/s, rad, rad/s, m),
//! inputs u = [throttle (or thrust, N), δe, δa, δr] (rad). Body axes x forward, y right, z down;
//! Euler angles 3-2-1 (ψ, θ, φ) from north-east-down; e3 = [−sin θ, cos θ sin φ, cos θ cos φ].
//!
//! The aerodynamics are eqs (1)–(3) on the trim's control cell: the coefficients (affine in
//! the deflections on a cell) are looked up at the point's (α, β, M) with their partials
//! ([`Aircraft::coeffs_with_partials`]) and carried to first order, so the partials are exact
//! and the values exact at the point itself. The air is the model's atmosphere at the
//! aircraft's altitude with its altitude slope ([`Atmosphere::air_and_slope`]): evaluate at
//! `x[11].re == ac.altitude_m` (an aircraft made with [`Aircraft::at_altitude`]).
//!
//! [`Atmosphere::air_and_slope`]: crate::model::Atmosphere::air_and_slope

use nalgebra::Matrix3;

use crate::model::{AeroCoeffs, Aircraft, ModelError};
use crate::stability::dual::Dual;

/// Number of states.
pub const N_STATES: usize = 12;
/// Number of inputs.
pub const N_INPUTS: usize = 4;
/// Extra outputs after the states: nz_g, ny_g, climb_rate_mps.
pub const N_EXTRA_OUTPUTS: usize = 3;

/// ẋ and the extra outputs [nz, ny, ḣ] at one point.
pub(crate) struct Eval<const N: usize> {
    pub(crate) xdot: [Dual<N>; N_STATES],
    pub(crate) extra: [Dual<N>; N_EXTRA_OUTPUTS],
}

/// f(α, β, M) from its value and partials at the point, to first order in the duals.
fn lift<const N: usize>(value: f64, d: [f64; 3], args: &[Dual<N>; 3]) -> Dual<N> {
    Dual {
        re: value,
        du: std::array::from_fn(|k| {
            d[0] * args[0].du[k] + d[1] * args[1].du[k] + d[2] * args[2].du[k]
        }),
    }
}

type V3<const N: usize> = [Dual<N>; 3];

fn cross<const N: usize>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn mat_vec<const N: usize>(m: &Matrix3<f64>, v: &V3<N>) -> V3<N> {
    std::array::from_fn(|i| v[0] * m[(i, 0)] + v[1] * m[(i, 1)] + v[2] * m[(i, 2)])
}

/// One coefficient array's (C^0, C^ω, C^h) row i, lifted to the airflow's duals.
struct LiftedRow<const N: usize> {
    c0: Dual<N>,
    cw: [Dual<N>; 3],
    ch: [Dual<N>; 4],
}

fn lifted_row<const N: usize>(
    c: &[AeroCoeffs; 4],
    airflow: &[Dual<N>; 3],
    force: bool,
    i: usize,
) -> LiftedRow<N> {
    let pick0 = |k: &AeroCoeffs| if force { k.cf0[i] } else { k.ct0[i] };
    let pickw = |k: &AeroCoeffs, j: usize| if force { k.cfw[(i, j)] } else { k.ctw[(i, j)] };
    let pickh = |k: &AeroCoeffs, j: usize| if force { k.cfh[(i, j)] } else { k.cth[(i, j)] };
    let partials = |f: &dyn Fn(&AeroCoeffs) -> f64| [f(&c[1]), f(&c[2]), f(&c[3])];
    LiftedRow {
        c0: lift(pick0(&c[0]), partials(&pick0), airflow),
        cw: std::array::from_fn(|j| lift(pickw(&c[0], j), partials(&|k| pickw(k, j)), airflow)),
        ch: std::array::from_fn(|j| lift(pickh(&c[0], j), partials(&|k| pickh(k, j)), airflow)),
    }
}

/// The aerodynamic and thrust force (N) and torque (N·m) in body axes at (x, u), eqs (1)–(3):
/// F = q̄S C⁰ + ¼ρS‖v‖ C^ω Bω + C^h₀ T + q̄S C^h_{1..3} δ (δ = δa, δe, δr), the air and the
/// engine at the state's altitude.
fn force_and_torque<const N: usize>(
    ac: &Aircraft,
    cell: usize,
    x: &[Dual<N>; N_STATES],
    u: &[Dual<N>; N_INPUTS],
    thrust_input: bool,
) -> Result<(V3<N>, V3<N>), ModelError> {
    let p = &ac.mass;
    let (vt, alpha, beta, alt) = (x[0], x[1], x[2], x[11]);
    // The air and its altitude slope at the aircraft's altitude.
    let (_, slope) = ac.atmosphere.air_and_slope(ac.altitude_m)?;
    let dh = alt + (-ac.altitude_m);
    let rho = dh * slope.density_kgpm3_per_m + ac.air.density_kgpm3;
    let a_sound = dh * slope.speed_of_sound_mps_per_m + ac.air.speed_of_sound_mps;
    let mach = vt / a_sound;
    let airflow = [alpha, beta, mach];
    // Quadratic terms as their tangent at the deflections themselves: exact in value and to
    // first order in every input (2δ is the tangent's slope there).
    let at = [u[2].re, u[1].re, u[3].re];
    let c = ac.coeffs_with_partials_at(alpha.re, beta.re, mach.re, cell, at)?;
    let thrust = match (&ac.engine, thrust_input) {
        (Some(e), false) => {
            let g = e.thrust_gradient(u[0].re, mach.re, alt.re);
            lift(g[0], [g[1], g[2], g[3]], &[u[0], mach, alt])
        }
        _ => u[0],
    };
    let half_rho_s = rho * (0.5 * p.wing_area_m2);
    let qs = half_rho_s * vt * vt;
    let rate_s = half_rho_s * vt * 0.5;
    let b = p.b_diag();
    let bw: V3<N> = std::array::from_fn(|j| x[6 + j] * b[j]);
    let defl = [u[2], u[1], u[3]];
    let component = |row: LiftedRow<N>| {
        let w = row.cw[0] * bw[0] + row.cw[1] * bw[1] + row.cw[2] * bw[2];
        let d = row.ch[1] * defl[0] + row.ch[2] * defl[1] + row.ch[3] * defl[2];
        qs * (row.c0 + d) + rate_s * w + row.ch[0] * thrust
    };
    let force: V3<N> = std::array::from_fn(|i| component(lifted_row(&c, &airflow, true, i)));
    let torque: V3<N> =
        std::array::from_fn(|i| component(lifted_row(&c, &airflow, false, i)) * b[i]);
    Ok((force, torque))
}

/// The 12-state dynamics and the extra outputs at (x, u) on control cell `cell`. With
/// `thrust_input` (or a model without an engine) u[0] is the thrust in N; otherwise the
/// throttle, through the engine's tables at the point's Mach and altitude.
pub(crate) fn dynamics<const N: usize>(
    ac: &Aircraft,
    cell: usize,
    x: &[Dual<N>; N_STATES],
    u: &[Dual<N>; N_INPUTS],
    thrust_input: bool,
) -> Result<Eval<N>, ModelError> {
    let p = &ac.mass;
    let [vt, alpha, beta, phi, theta, psi, pr, qr, rr, _north, _east, _alt] = *x;
    let (force, torque) = force_and_torque(ac, cell, x, u, thrust_input)?;
    let omega = [pr, qr, rr];
    // Body velocity and attitude.
    let (sa, ca) = (alpha.sin(), alpha.cos());
    let (sb, cb) = (beta.sin(), beta.cos());
    let (sp, cp) = (phi.sin(), phi.cos());
    let (st, ct) = (theta.sin(), theta.cos());
    let (ss, cs) = (psi.sin(), psi.cos());
    let v: V3<N> = [vt * ca * cb, vt * sb, vt * sa * cb];
    let e3: V3<N> = [-st, sp * ct, cp * ct];
    // Newton in body axes: v̇ = −ω × v + g e3 + F/m.
    let g = p.gravity_mps2;
    let wxv = cross(&omega, &v);
    let vdot: V3<N> = std::array::from_fn(|i| -wxv[i] + e3[i] * g + force[i] * (1.0 / p.mass_kg));
    // Euler: J ω̇ = τ − ω × (Jω + h_eng).
    let jm = &p.inertia_kgm2;
    let jinv = jm.try_inverse().ok_or_else(|| ModelError::Invalid {
        field: "inertia_kgm2".into(),
        expected: "an invertible matrix".into(),
    })?;
    let jw = mat_vec(jm, &omega);
    let he = ac.engine_momentum_kgm2ps;
    let h: V3<N> = std::array::from_fn(|i| jw[i] + he[i]);
    let wxh = cross(&omega, &h);
    let rhs: V3<N> = std::array::from_fn(|i| torque[i] - wxh[i]);
    let wdot = mat_vec(&jinv, &rhs);
    // Airspeed and airflow angles from v and v̇.
    let vt_dot = (v[0] * vdot[0] + v[1] * vdot[1] + v[2] * vdot[2]) / vt;
    let alpha_dot = (v[0] * vdot[2] - v[2] * vdot[0]) / (v[0] * v[0] + v[2] * v[2]);
    let beta_dot = (vdot[1] * vt - v[1] * vt_dot) / (vt * vt * cb);
    // Euler-angle kinematics (3-2-1).
    let qs_rc = qr * sp + rr * cp;
    let phi_dot = pr + st / ct * qs_rc;
    let theta_dot = qr * cp - rr * sp;
    let psi_dot = qs_rc / ct;
    // Navigation: the body velocity in north-east-down, altitude up.
    let north_dot =
        v[0] * ct * cs + v[1] * (sp * st * cs - cp * ss) + v[2] * (cp * st * cs + sp * ss);
    let east_dot =
        v[0] * ct * ss + v[1] * (sp * st * ss + cp * cs) + v[2] * (cp * st * ss - sp * cs);
    let alt_dot = v[0] * st - v[1] * sp * ct - v[2] * cp * ct;
    let weight = p.mass_kg * g;
    Ok(Eval {
        xdot: [
            vt_dot, alpha_dot, beta_dot, phi_dot, theta_dot, psi_dot, wdot[0], wdot[1], wdot[2],
            north_dot, east_dot, alt_dot,
        ],
        // Load factors: the specific force (aerodynamic and thrust) at the CG in g, z up.
        extra: [
            -force[2] * (1.0 / weight),
            force[1] * (1.0 / weight),
            alt_dot,
        ],
    })
}
