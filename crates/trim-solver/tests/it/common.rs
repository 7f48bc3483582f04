use trim_solver::numeric::Rng;

/// Random (θ, φ, α, β) over the flight envelope the tests cover.
pub fn random_angles(rng: &mut Rng) -> [f64; 4] {
    use std::f64::consts::{FRAC_PI_2, PI};
    [
        rng.range(-FRAC_PI_2 + 0.05, FRAC_PI_2 - 0.05),
        rng.range(-PI, PI),
        rng.range(-0.4, 1.4),
        rng.range(-0.4, 0.4),
    ]
}

/// Body-to-NED rotation from Euler angles (3-2-1).
pub fn body_to_ned(phi: f64, theta: f64, psi: f64) -> nalgebra::Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    nalgebra::Matrix3::new(
        ct * cp,
        sf * st * cp - cf * sp,
        cf * st * cp + sf * sp,
        ct * sp,
        sf * st * sp + cf * cp,
        cf * st * sp - sf * cp,
        -st,
        sf * ct,
        cf * ct,
    )
}

/// Asserts that every trim of a numerical multi-start at `c` inside the α range `range` is one
/// of the closed form's `exact` trims (same α, θ, φ to 1e-6); returns how many were compared.
pub fn numeric_trims_among(
    c: &trim_solver::condition::Condition,
    range: (f64, f64),
    numeric: &[trim_solver::trim::Root],
    exact: &trim_solver::condition::ConditionSolution,
) -> usize {
    let mut found = 0;
    for t in numeric {
        if t.alpha_rad < range.0 || t.alpha_rad > range.1 {
            continue;
        }
        let same = exact.trims.iter().any(|e| {
            let r = &e.root;
            (r.alpha_rad - t.alpha_rad).abs() < 1e-6
                && (r.theta_rad - t.theta_rad).abs() < 1e-6
                && (r.phi_rad - t.phi_rad).sin().abs() < 1e-6
                && (r.phi_rad - t.phi_rad).cos() > 0.0
        });
        assert!(
            same,
            "{c:?}: numeric trim at alpha {} theta {} phi {} not among the closed form's",
            t.alpha_rad, t.theta_rad, t.phi_rad
        );
        found += 1;
    }
    found
}

/// A Levenberg–Marquardt multi-start on the full model at `c` (60 starts, seed 7, over the
/// closed form's α range), its trims checked to be among the closed form's `exact`
/// ([`numeric_trims_among`]); returns how many were compared.
pub fn multistart_trims_among(
    ac: &trim_solver::Aircraft,
    c: &trim_solver::condition::Condition,
    params: &trim_solver::condition::ConditionParams,
    exact: &trim_solver::condition::ConditionSolution,
) -> usize {
    let ms = trim_solver::numeric::multistart_condition(
        ac,
        c,
        params.alpha_range_rad,
        60,
        7,
        &trim_solver::numeric::NumericParams::default(),
    );
    numeric_trims_among(c, params.alpha_range_rad, &ms.trims, exact)
}

/// The largest scaled residual of the full equations of motion at root `r` (every term the
/// model has, δ² ones included).
pub fn full_eom_residual(ac: &trim_solver::Aircraft, r: &trim_solver::Root) -> f64 {
    let a = trim_solver::eom::f_dyn(ac, &r.state(), &r.controls(), None).unwrap();
    a.scaled.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}
