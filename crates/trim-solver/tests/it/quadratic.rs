//! Models with a term quadratic in a deflection (`cfhh`, docs/model-format.md): the book F-16
//! with an induced drag and lift in δe² added, solved by `solve condition` through tangent
//! models iterated to each trim's elevator (docs/paper-notes.md, "Terms quadratic in a deflection"), against a numerical
//! multi-start on the full model and against the same aircraft without the term.

use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
use trim_solver::model::{parse_model, Aircraft, STEVENS_LEWIS_F16_TOML};

/// The book F-16 with X = −0.4·δe² and Z = −1.5·δe² (q̄S units) added: large enough that a
/// trim at δe = −0.1 rad moves by far more than the solvers' tolerances.
fn quadratic_f16() -> Aircraft {
    let text = STEVENS_LEWIS_F16_TOML.replace(
        "[aero]\n",
        "[aero]\ncfhh = [[0.0, 0.0, -0.4, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.5, 0.0]]\n",
    );
    let ac = parse_model(&text, "quadratic-f16").unwrap();
    assert!(ac.has_quadratic_terms());
    ac
}

fn conditions() -> [Condition; 4] {
    [
        (150.0, 0.0, 0.0),
        (200.0, 0.1, 0.0),
        (180.0, 0.0, 0.2),
        (120.0, -0.05, -0.1),
    ]
    .map(|(v, g, w)| Condition {
        airspeed_mps: v,
        climb_angle_rad: g,
        turn_rate_radps: w,
        beta_rad: 0.0,
    })
}

/// Every trim holds on the full equations of motion (the square itself, not a tangent), and
/// each differs from the trims of the aircraft without the term: the term is in the answer.
#[test]
fn trims_hold_on_the_full_model_and_the_term_moves_them() {
    let ac = quadratic_f16();
    let plain = Aircraft::stevens_lewis_f16();
    let mut moved = 0;
    for c in conditions() {
        let p = ConditionParams::for_model(&ac);
        let sol = ConditionSolver::new(&ac).solve(&c, &p);
        let base = ConditionSolver::new(&plain).solve(&c, &p);
        assert!(!sol.trims.is_empty(), "{c:?}");
        for t in &sol.trims {
            let r = &t.root;
            let worst = crate::common::full_eom_residual(&ac, r);
            assert!(
                worst < 1e-9,
                "{c:?}: alpha {} residual {worst:e}",
                r.alpha_rad
            );
            // The same trim without the term, if any, is elsewhere.
            let twin = base
                .trims
                .iter()
                .map(|b| (b.root.alpha_rad - r.alpha_rad).abs())
                .fold(f64::INFINITY, f64::min);
            if r.elevator_rad.abs() > 0.02 {
                assert!(
                    twin > 1e-5,
                    "{c:?}: alpha {} unmoved ({twin:e})",
                    r.alpha_rad
                );
                moved += 1;
            }
        }
    }
    assert!(moved >= 4, "{moved}");
}

/// The Levenberg–Marquardt multi-start on the full model (it evaluates δe² as it is, at every
/// iterate): every trim it converges to is one `solve condition` returns.
#[test]
fn multistart_on_the_full_model_finds_no_trim_the_condition_solver_lacks() {
    let ac = quadratic_f16();
    let mut found = 0;
    for c in conditions() {
        let params = ConditionParams::for_model(&ac);
        let exact = ConditionSolver::new(&ac).solve(&c, &params);
        found += crate::common::multistart_trims_among(&ac, &c, &params, &exact);
    }
    assert!(found >= 4, "{found}");
}

/// The model file round trip keeps the term.
#[test]
fn the_term_round_trips() {
    let ac = quadratic_f16();
    let text = trim_solver::model::write_model(&ac, "").unwrap();
    assert!(text.contains("cfhh"), "{text}");
    let back = parse_model(&text, "back").unwrap();
    let c = &conditions()[0];
    let p = ConditionParams::for_model(&ac);
    let a = ConditionSolver::new(&ac).solve(c, &p);
    let b = ConditionSolver::new(&back).solve(c, &p);
    assert_eq!(a.trims.len(), b.trims.len());
    for (x, y) in a.trims.iter().zip(&b.trims) {
        assert!((x.root.alpha_rad - y.root.alpha_rad).abs() < 1e-12);
    }
}

/// For every trim `solve condition` finds at `conditions()`: the roots another closed form
/// gives there (`roots_at`) all hold on the full EOM, and one of them is the trim (`same`).
/// Returns how many trims were matched.
fn condition_trims_among(
    ac: &Aircraft,
    form: &str,
    mut roots_at: impl FnMut(&Condition, &trim_solver::Root) -> Vec<trim_solver::Root>,
    same: impl Fn(&trim_solver::Root, &trim_solver::Root) -> bool,
) -> usize {
    let mut matched = 0;
    for c in conditions() {
        let p = ConditionParams::for_model(ac);
        for t in &ConditionSolver::new(ac).solve(&c, &p).trims {
            let r = &t.root;
            let mut found = false;
            for m in roots_at(&c, r).iter().filter(|m| m.is_real()) {
                let worst = crate::common::full_eom_residual(ac, m);
                assert!(
                    worst < 1e-9,
                    "{c:?}: {form} root at α {} residual {worst:e}",
                    m.alpha_rad
                );
                found |= same(m, r);
            }
            assert!(
                found,
                "{c:?}: the condition trim at α {} is not a {form} root",
                r.alpha_rad
            );
            matched += 1;
        }
    }
    matched
}

/// The subsonic closed form on the same model (Mach-independent), at each condition trim's
/// (θ, φ, α, β): every real root it returns holds on the full EOM, and the condition trim is
/// among them (same ‖v‖, ψ̇, elevator).
#[test]
fn the_subsonic_closed_form_iterates_to_the_same_trims() {
    let ac = quadratic_f16();
    let mut solver = trim_solver::subsonic::SubsonicSolver::new(&ac).unwrap();
    let matched = condition_trims_among(
        &ac,
        "subsonic",
        |_, r| {
            solver
                .solve_all(r.theta_rad, r.phi_rad, r.alpha_rad, r.beta_rad)
                .to_vec()
        },
        |m, r| {
            (m.airspeed_mps - r.airspeed_mps).abs() < 1e-6
                && (m.turn_rate_radps - r.turn_rate_radps).abs() < 1e-9
                && (m.elevator_rad - r.elevator_rad).abs() < 1e-7
        },
    );
    assert!(matched >= 6, "{matched}");
}

/// The Mach closed form on the same model, at each condition trim's (‖v‖, α, β, ψ̇): every
/// real root it returns holds on the full EOM, and the condition trim is among them (same
/// attitude, same elevator): two closed forms, one iterated in α's search and one at fixed
/// α, agree.
#[test]
fn the_mach_closed_form_iterates_to_the_same_trims() {
    let ac = quadratic_f16();
    let mut solver = trim_solver::mach::MachSolver::new(&ac);
    let matched = condition_trims_among(
        &ac,
        "Mach",
        |c, r| {
            solver
                .solve_cells(c.airspeed_mps, r.alpha_rad, c.beta_rad, c.turn_rate_radps)
                .iter()
                .flat_map(|s| s.roots)
                .collect()
        },
        |m, r| {
            let d: f64 = (0..3).map(|k| (m.e3[k] - r.e3[k]).abs()).sum();
            d < 1e-7 && (m.elevator_rad - r.elevator_rad).abs() < 1e-7
        },
    );
    assert!(matched >= 6, "{matched}");
}
