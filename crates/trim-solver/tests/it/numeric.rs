//! The numerical baseline, started next to a closed-form trim, converges back to it.
use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;
use trim_solver::numeric::{solve_mach_from, solve_subsonic_from, NumericParams, Rng, StopReason};
use trim_solver::subsonic::SubsonicSolver;

use crate::common::random_angles;

#[test]
fn perturbed_subsonic_trim_converges_back() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut rng = Rng::new(41);
    let p = NumericParams::default();
    let mut checked = 0;
    while checked < 60 {
        let a = random_angles(&mut rng);
        for r in s
            .solve(a[0], a[1], a[2], a[3])
            .roots
            .iter()
            .filter(|r| r.is_real() && r.speed_ratio > 0.05)
        {
            // 1 % off in speed, turn rate and every control.
            let x0 = [
                r.speed_ratio * 1.01,
                r.turn_rate_ratio * 1.01 + 1e-3,
                r.h[0] * 1.01,
                r.h[1] * 0.99,
                r.h[2] * 1.01,
                r.h[3] * 0.99,
            ];
            let run = solve_subsonic_from(&ac, a, x0, &p);
            assert_eq!(run.reason, StopReason::Converged, "{a:?}");
            assert!(run.root.is_real());
            assert!(
                (run.root.speed_ratio - r.speed_ratio).abs() < 1e-8 * r.speed_ratio.max(1.0),
                "{} vs {}",
                run.root.speed_ratio,
                r.speed_ratio
            );
            assert!(
                (run.root.turn_rate_ratio - r.turn_rate_ratio).abs()
                    < 1e-8 * r.turn_rate_ratio.abs().max(1.0)
            );
            assert!((0..4).all(|k| (run.root.h[k] - r.h[k]).abs() < 1e-8 * r.h[k].abs().max(1.0)));
            checked += 1;
        }
    }
}

#[test]
fn perturbed_mach_trim_converges_back() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let p = NumericParams::default();
    let mut rng = Rng::new(43);
    let mut checked = 0;
    while checked < 30 {
        let (v, a, b, w) = (
            rng.range(0.2, 4.0) * vc,
            rng.range(-0.2, 1.4),
            rng.range(-0.2, 0.2),
            rng.range(-10.0, 10.0) * g / vc,
        );
        for r in s
            .solve(v, a, b, w)
            .roots
            .iter()
            .filter(|r| r.is_real() && r.theta_rad.abs() < 1.4)
        {
            let x0 = [
                r.theta_rad + 0.01,
                r.phi_rad - 0.01,
                r.h[0] * 1.01,
                r.h[1] * 0.99,
                r.h[2] * 1.01,
                r.h[3] * 0.99,
            ];
            let run = solve_mach_from(&ac, v, a, b, w, x0, &p);
            assert_eq!(run.reason, StopReason::Converged);
            assert!(
                (0..3).all(|k| (run.root.e3[k] - r.e3[k]).abs() < 1e-8),
                "{:?} vs {:?}",
                run.root.e3,
                r.e3
            );
            checked += 1;
        }
    }
}

/// The Levenberg–Marquardt multi-start at a flight condition (α, θ, φ and the controls free,
/// the climb angle an equation) on the F-16: every trim it converges to is one the closed
/// form's `solve condition` returns (same α, θ, φ to 1e-6), level, climbing and turning. The
/// closed form is complete; the numerical trim finds what its starts reach.
#[test]
fn condition_multistart_finds_no_trim_the_condition_solver_lacks() {
    use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
    let ac = Aircraft::stevens_lewis_f16();
    let mut found = 0;
    for (v, g, w) in [
        (150.0, 0.0, 0.0),
        (200.0, 0.1, 0.0),
        (180.0, 0.0, 0.2),
        (120.0, -0.05, -0.1),
    ] {
        let c = Condition {
            airspeed_mps: v,
            climb_angle_rad: g,
            turn_rate_radps: w,
            beta_rad: 0.0,
        };
        let params = ConditionParams::for_model(&ac);
        let exact = ConditionSolver::new(&ac).solve(&c, &params);
        found += crate::common::multistart_trims_among(&ac, &c, &params, &exact);
    }
    assert!(found >= 4, "{found}");
}
