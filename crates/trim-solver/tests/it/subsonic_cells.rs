//! `solve subsonic` on every model: the F-16 (four control cells, engine angular momentum)
//! checked against the other two closed forms (`solve condition`, `solve mach`), against the
//! numerical multi-start, and on random hidden points; the conic path against the paper's
//! two-root formulas where both apply.
use nalgebra::Vector3;
use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
use trim_solver::mach::MachSolver;
use trim_solver::model::f16::cg_from_xcg;
use trim_solver::model::Aircraft;
use trim_solver::numeric::{multistart_subsonic, NumericParams, Rng};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::{Root, RootStatus};

fn f16() -> Aircraft {
    Aircraft::stevens_lewis_f16()
        .with_cg(Vector3::new(cg_from_xcg(0.30), 0.0, 0.0))
        .unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// The same trim: speed, turn rate, thrust and deflections, and the cell.
fn same_trim(a: &Root, b: &Root, tol: f64) -> bool {
    a.cell == b.cell
        && close(a.speed_ratio, b.speed_ratio, tol)
        && close(a.turn_rate_ratio, b.turn_rate_ratio, tol)
        && (0..4).all(|i| close(a.h[i], b.h[i], tol))
}

/// Every trim `solve condition` finds on a grid of flight conditions (level, climbing and
/// descending turns, with and without sideslip) is a real root of `solve subsonic` at its own
/// (θ, φ, α, β), with the same speed, turn rate, controls and cell.
#[test]
fn every_condition_trim_is_a_subsonic_root() {
    let ac = f16();
    let mut cond = ConditionSolver::new(&ac);
    let params = ConditionParams::for_model(&ac);
    let mut sub = SubsonicSolver::new(&ac).expect("the F-16 is Mach-independent");
    assert_eq!(sub.roots_per_cell(), 4, "the F-16 has engine momentum");
    let (mut trims, mut conditions) = (0, 0);
    for v in [60.0, 100.0, 140.0, 180.0, 220.0] {
        for turn in [-0.3, -0.1, 0.0, 0.15, 0.3] {
            for gamma in [-0.2, 0.0, 0.2] {
                for beta in [0.0, 0.04] {
                    let c = Condition {
                        airspeed_mps: v,
                        climb_angle_rad: gamma,
                        turn_rate_radps: turn,
                        beta_rad: beta,
                    };
                    conditions += 1;
                    for t in &cond.solve(&c, &params).trims {
                        let r = t.root;
                        let roots = sub.solve_all(r.theta_rad, r.phi_rad, r.alpha_rad, r.beta_rad);
                        assert!(
                            roots.iter().any(|s| s.is_real() && same_trim(s, &r, 1e-7)),
                            "condition trim at V {v} ψ̇ {turn} γ {gamma} β {beta} (α {}, cell {}) \
                             missing from solve subsonic: {:?}",
                            r.alpha_rad,
                            r.cell,
                            roots
                                .iter()
                                .map(|s| (s.status, s.speed_ratio, s.turn_rate_ratio))
                                .collect::<Vec<_>>()
                        );
                        trims += 1;
                    }
                }
            }
        }
    }
    assert_eq!(conditions, 150);
    assert!(trims >= 150, "only {trims} trims on the grid");
    eprintln!("{trims} condition trims at {conditions} conditions, each a subsonic root");
}

/// Random (θ, φ, α, β) over the F-16's tables: no candidate fails (residual too large, no
/// convergence), every real root satisfies the full EOM to 1e-9, and every real root is one of
/// `solve mach`'s roots at its own (‖v‖, α, β, ψ̇) on the same cell (another polynomial, in
/// e3 instead of (‖v‖, ψ̇)).
#[test]
fn hidden_points_real_roots_are_exact_and_mach_agrees() {
    let ac = f16();
    let mut sub = SubsonicSolver::new(&ac).unwrap();
    let mut mach = MachSolver::new(&ac);
    let mut rng = Rng::new(2026);
    let (mut real, mut points_with, mut skipped, mut slow) = (0, 0, 0, 0);
    for _ in 0..3000 {
        let alpha = rng.range(-10f64.to_radians(), 45f64.to_radians());
        let beta = rng.range(-0.3, 0.3);
        let theta = rng.range(-1.2, 1.2);
        let phi = rng.range(-3.1, 3.1);
        let roots = sub.solve_all(theta, phi, alpha, beta).to_vec();
        assert_eq!(roots.len(), 16);
        let mut any = false;
        for r in &roots {
            assert!(
                !matches!(
                    r.status,
                    RootStatus::ResidualTooLarge | RootStatus::NoConvergence
                ),
                "{:?} at θ {theta} φ {phi} α {alpha} β {beta}",
                r.status
            );
            if !r.is_real() {
                continue;
            }
            any = true;
            real += 1;
            assert!(r.residual <= 1e-9, "residual {}", r.residual);
            // The Mach polynomial is compared above 5 m/s: below, its ‖v‖-scaled columns
            // lose the digits that the slow spins' deflections (10⁴ rad and more) need.
            // Near a double root (a fold) the Mach solver's own polish may not converge on
            // the second copy: compared away from folds.
            if r.airspeed_mps < 5.0 {
                slow += 1;
                continue;
            }
            if r.near_double_root {
                skipped += 1;
                continue;
            }
            let m = mach.solve_cell(
                r.airspeed_mps,
                alpha,
                beta,
                r.turn_rate_radps,
                r.cell as usize,
            );
            // A Mach root that did not converge (near its double roots) is no comparison:
            // the subsonic root still has its own EOM residual above.
            if m.roots
                .iter()
                .any(|q| q.status == RootStatus::NoConvergence)
            {
                skipped += 1;
                continue;
            }
            let found = m.roots.iter().any(|q| {
                q.is_real()
                    && (0..3).all(|i| (q.e3[i] - r.e3[i]).abs() <= 1e-7)
                    && same_trim(q, r, 1e-6)
            });
            assert!(
                found,
                "subsonic root (V {} m/s, ψ̇ {}) at θ {theta} φ {phi} α {alpha} β {beta} not a Mach root",
                r.airspeed_mps, r.turn_rate_radps
            );
        }
        points_with += any as usize;
    }
    assert!(
        real > 500 && points_with > 300,
        "{real} real trims at {points_with} points"
    );
    assert!(
        skipped * 20 < real - slow,
        "{skipped} of {} not compared with solve mach ({slow} slower than 5 m/s)",
        real - slow
    );
    eprintln!(
        "{real} real trims at {points_with} of 3000 points: {} compared with solve mach, \
         {slow} slower than 5 m/s, {skipped} near a fold or a non-converged Mach root",
        real - slow - skipped
    );
}

/// The numerical multi-start (Levenberg–Marquardt on the full EOM from random starts, what
/// iterative trimmers do) finds no F-16 trim the closed form lacks.
#[test]
fn numeric_multistart_finds_no_trim_the_closed_form_lacks() {
    let ac = f16();
    let mut sub = SubsonicSolver::new(&ac).unwrap();
    let mut rng = Rng::new(7);
    let (mut numeric, mut closed) = (0, 0);
    for _ in 0..25 {
        let angles = [
            rng.range(-0.4, 0.4),
            rng.range(-1.4, 1.4),
            rng.range(-0.1, 0.6),
            rng.range(-0.1, 0.1),
        ];
        let ms = multistart_subsonic(&ac, angles, 30, 1, &NumericParams::default());
        let roots = sub.solve_all(angles[0], angles[1], angles[2], angles[3]);
        closed += roots.iter().filter(|r| r.is_real()).count();
        for t in &ms.trims {
            numeric += 1;
            assert!(
                roots.iter().any(|r| r.is_real()
                    && close(r.speed_ratio, t.speed_ratio, 1e-6)
                    && close(r.turn_rate_ratio, t.turn_rate_ratio, 1e-6)),
                "numeric trim V {} ψ̇ {} at {angles:?} missing from the closed form",
                t.airspeed_mps,
                t.turn_rate_radps
            );
        }
    }
    assert!(numeric > 5, "the multi-start found only {numeric} trims");
    eprintln!("multi-start: {numeric} trims, closed form: {closed} at 25 points");
    assert!(
        closed >= numeric,
        "closed form {closed} < numeric {numeric}"
    );
}

/// With an engine momentum of 1e-9 kg·m²/s the paper fighter goes through the conic pair;
/// its real roots are the paper's two-root formulas' (eqs 20–26) on the model without it.
#[test]
fn conic_path_reproduces_the_paper_formulas() {
    let ac = Aircraft::paper_fighter();
    let mut tiny = ac.clone();
    tiny.engine_momentum_kgm2ps = Vector3::new(1e-9, 0.0, 0.0);
    let mut paper = SubsonicSolver::new(&ac).unwrap();
    let mut conic = SubsonicSolver::new(&tiny).unwrap();
    assert_eq!((paper.roots_per_cell(), conic.roots_per_cell()), (2, 4));
    let mut rng = Rng::new(11);
    let mut compared = 0;
    for _ in 0..2000 {
        let (theta, phi) = (rng.range(-1.0, 1.0), rng.range(-3.0, 3.0));
        let (alpha, beta) = (rng.range(-0.2, 0.6), rng.range(-0.2, 0.2));
        let want: Vec<Root> = paper
            .solve(theta, phi, alpha, beta)
            .roots
            .into_iter()
            .filter(|r| r.is_real())
            .collect();
        let got: Vec<Root> = conic
            .solve_all(theta, phi, alpha, beta)
            .iter()
            .copied()
            .filter(|r| r.is_real())
            .collect();
        assert_eq!(
            want.len(),
            got.len(),
            "real counts differ at θ {theta} φ {phi} α {alpha} β {beta}"
        );
        for w in &want {
            assert!(
                got.iter().any(|g| same_trim(g, w, 1e-6)),
                "paper root V {} W {} not among the conic's",
                w.speed_ratio,
                w.turn_rate_ratio
            );
            compared += 1;
        }
    }
    assert!(compared > 1000, "compared only {compared}");
    eprintln!("{compared} paper-formula roots reproduced by the conic path");
}
