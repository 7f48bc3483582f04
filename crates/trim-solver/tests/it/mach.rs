//! The Mach-dependent closed form: the paper's Section IX claims, an independent numerical
//! solve, full inertia, the special cases of Section VIII, and the subsonic cross-check.
use trim_solver::mach::{MachCase, MachSolver};
use trim_solver::model::parse_model;
use trim_solver::model::Aircraft;
use trim_solver::numeric::{multistart_mach, NumericParams, Rng};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::{Root, RootStatus};

fn check_real(r: &Root) {
    assert!(r.residual <= 1e-10, "residual {}", r.residual);
    let n = r.e3.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        (n - 1.0).abs() <= 1e-12,
        "unit-norm error {}",
        (n - 1.0).abs()
    );
}

#[test]
fn section_ix_high_speed_eight_roots_at_most_two_real() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let mut points_with_two = 0;
    for v in [3.0, 4.0] {
        for i in 0..=30 {
            let alpha = -0.05 + 0.005 * i as f64;
            let sol = s.solve(v * vc, alpha, 0.005, -0.2 * g / vc);
            assert_eq!(sol.case, MachCase::Generic);
            assert_eq!(sol.roots.len(), 8);
            // Every root accounted for: real or complex (none at infinity, none lost).
            assert!(
                sol.roots
                    .iter()
                    .all(|r| matches!(r.status, RootStatus::Real | RootStatus::Complex)),
                "{:?}",
                sol.roots.map(|r| r.status)
            );
            assert!(sol.real_count() <= 2);
            if sol.real_count() == 2 {
                points_with_two += 1;
            }
            sol.roots
                .iter()
                .filter(|r| r.is_real())
                .for_each(check_real);
        }
    }
    assert!(
        points_with_two >= 3,
        "the paper's Fig. 3 shows two real roots over a range of alpha"
    );
}

#[test]
fn section_ix_spin_all_eight_real_one_with_positive_thrust() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let sol = s.solve(0.001 * vc, 1.4, 0.0, 40.0 * g / vc);
    assert_eq!(sol.real_count(), 8, "{:?}", sol.roots.map(|r| r.status));
    sol.roots.iter().for_each(check_real);
    let positive: Vec<_> = sol.roots.iter().filter(|r| r.thrust_n > 0.0).collect();
    assert_eq!(positive.len(), 1);
    // docs/paper-notes.md: that one hangs nose-up on thrust ≈ weight.
    assert!(
        (positive[0].theta_rad - 1.55).abs() < 0.02,
        "{}",
        positive[0].theta_rad
    );
    assert!((positive[0].thrust_over_weight - 1.0).abs() < 0.05);
}

#[allow(
    clippy::too_many_arguments,
    reason = "a test helper over the four trim parameters"
)]
fn assert_numeric_subset(
    ac: &Aircraft,
    s: &mut MachSolver,
    v: f64,
    a: f64,
    b: f64,
    w: f64,
    starts: usize,
    seed: u64,
) -> (usize, usize) {
    let sol = s.solve(v, a, b, w);
    let real: Vec<_> = sol.roots.iter().filter(|r| r.is_real()).collect();
    real.iter().for_each(|r| check_real(r));
    let ms = multistart_mach(ac, v, a, b, w, starts, seed, &NumericParams::default());
    for t in &ms.trims {
        let found = real
            .iter()
            .any(|r| (0..3).all(|k| (r.e3[k] - t.e3[k]).abs() < 1e-6));
        assert!(
            found,
            "numeric root e3={:?} (V={v}, a={a}, b={b}, w={w}) missing from {:?}",
            t.e3,
            sol.roots.map(|r| (r.status, r.e3))
        );
    }
    (real.len(), ms.trims.len())
}

#[test]
fn numeric_multistart_finds_nothing_the_closed_form_missed() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let mut rng = Rng::new(7);
    let (mut ours, mut theirs) = (0, 0);
    for seed in 0..100 {
        let v = rng.range(0.05, 4.0) * vc;
        let a = rng.range(-0.3, 1.4);
        let b = rng.range(-0.3, 0.3);
        let w = rng.range(-3.0, 3.0) * g / vc;
        let (o, t) = assert_numeric_subset(&ac, &mut s, v, a, b, w, 30, seed);
        ours += o;
        theirs += t;
    }
    println!("mach: closed form {ours} real trims, numeric multistart {theirs}");
    assert!(
        ours >= 40 && theirs * 10 >= ours * 8,
        "ours {ours}, numeric {theirs}"
    );
}

#[test]
fn strongly_non_diagonal_inertia_is_exact() {
    let mut ac = Aircraft::paper_transonic();
    ac.mass.inertia_kgm2 = nalgebra::Matrix3::new(
        60_000.0, 25_000.0, -18_000.0, //
        25_000.0, 250_000.0, 40_000.0, //
        -18_000.0, 40_000.0, 290_000.0,
    );
    ac.mass.validate().unwrap();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let sol = s.solve(0.001 * vc, 1.4, 0.0, 40.0 * g / vc);
    assert!(sol.real_count() >= 2);
    let mut rng = Rng::new(11);
    for seed in 0..20 {
        let (v, a, b, w) = (
            rng.range(0.05, 3.0) * vc,
            rng.range(-0.2, 1.4),
            rng.range(-0.2, 0.2),
            rng.range(-20.0, 20.0) * g / vc,
        );
        assert_numeric_subset(&ac, &mut s, v, a, b, w, 30, seed);
    }
}

#[test]
fn small_turn_rate_switch_is_continuous() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let at = |s: &mut MachSolver, w: f64| s.solve(3.0 * vc, 0.01, 0.005, w * g / vc);
    let zero = at(&mut s, 0.0);
    assert_eq!(zero.case, MachCase::SmallTurnRate);
    assert_eq!(
        zero.roots
            .iter()
            .filter(|r| r.status == RootStatus::AtInfinity)
            .count(),
        6
    );
    assert_eq!(zero.real_count(), 2);
    zero.roots
        .iter()
        .filter(|r| r.is_real())
        .for_each(check_real);
    // Just above the switch, and through the ill-conditioned band of docs/paper-notes.md: the same two
    // finite trims, moving continuously (O(ψ̇)).
    for w in [1e-12, 1e-9, 1e-6, 1e-3, -1e-3, 1e-2, -0.01, -0.2] {
        let sol = at(&mut s, w);
        assert_eq!(
            sol.real_count(),
            2,
            "psidot ratio {w}: {:?}",
            sol.roots.map(|r| r.status)
        );
        sol.roots
            .iter()
            .filter(|r| r.is_real())
            .for_each(check_real);
        for r in sol.roots.iter().filter(|r| r.is_real()) {
            let d = zero
                .roots
                .iter()
                .filter(|z| z.is_real())
                .map(|z| {
                    (0..3)
                        .map(|k| (z.e3[k] - r.e3[k]).abs())
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(d < 5.0 * w.abs() + 1e-9, "psidot ratio {w}: jump {d}");
        }
    }
    assert_eq!(at(&mut s, 1e-3).case, MachCase::Generic);
}

const RANK_ONE_MODEL: &str = r#"
format = 1
name = "rank-one"
[mass]
mass_kg = 19483
inertia_kgm2 = [[200000, 0, 0], [0, 200000, 0], [0, 0, 297602]]
[geometry]
wing_area_m2 = 52.5
span_m = 19.54
chord_m = 2.99
[environment]
air_density_kgpm3 = 1.22
gravity_mps2 = 9.81
[aero]
cf0 = [-0.05, -0.07, -0.6]
ct0 = [-0.01, -0.1, 0.03]
cfw = [[0, 0, 0], [-0.044, 0, 2.3], [0, -73, 0]]
ctw = [[-1.4, 0, 0.55], [0, -42, 0], [-0.022, 0, -1.2]]
cfh = [[0.99, 0, 0, 0], [0, 0, 0, 0.08], [0.09, 0, 0.08, 0]]
cth = [[0, 0.06, 0, 0.007], [0.4, 0, 0.36, 0], [0, 0, 0, -0.06]]
"#;

/// Equal roll and pitch inertia and a pure-roll aileron: only the pitch gyroscopic term
/// survives the projection, rank [K_m5, K_m6, K_m7] = 1, four roots.
#[test]
fn rank_one_quadratic_block_gives_four_roots() {
    let text = RANK_ONE_MODEL;
    let ac = parse_model(text, "inline").unwrap();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let mut rng = Rng::new(5);
    let mut real = 0;
    for seed in 0..15 {
        let (v, a, w) = (
            rng.range(0.05, 2.0) * vc,
            rng.range(-0.2, 1.2),
            rng.range(-30.0, 30.0) * g / vc,
        );
        let sol = s.solve(v, a, 0.0, w);
        assert_eq!(sol.case, MachCase::RankOne);
        assert_eq!(
            sol.roots
                .iter()
                .filter(|r| r.status == RootStatus::AtInfinity)
                .count(),
            4
        );
        real += sol.real_count();
        assert_numeric_subset(&ac, &mut s, v, a, 0.0, w, 30, seed);
    }
    assert!(real > 0);
}

#[test]
fn mach_and_subsonic_agree_on_a_mach_independent_model() {
    let ac = Aircraft::paper_fighter();
    let mut m = MachSolver::new(&ac);
    let mut sub = SubsonicSolver::new(&ac).unwrap();
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let mut rng = Rng::new(3);
    let mut checked = 0;
    for _ in 0..40 {
        let (v, a, b, w) = (
            rng.range(0.3, 4.0),
            rng.range(-0.2, 1.2),
            rng.range(-0.2, 0.2),
            rng.range(-5.0, 5.0),
        );
        for r in m
            .solve(v * vc, a, b, w * g / vc)
            .roots
            .iter()
            .filter(|r| r.is_real())
        {
            let back = sub.solve(r.theta_rad, r.phi_rad, a, b);
            let hit = back.roots.iter().any(|q| {
                q.is_real()
                    && (q.speed_ratio - v).abs() < 1e-8 * v.max(1.0)
                    && (q.turn_rate_ratio - w).abs() < 1e-8 * w.abs().max(1.0)
            });
            assert!(
                hit,
                "V={v} W={w}: subsonic gave {:?}",
                back.roots
                    .map(|q| (q.status, q.speed_ratio, q.turn_rate_ratio))
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
}

#[test]
fn bad_inputs_get_a_status() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    for args in [
        [f64::NAN, 0.1, 0.0, 0.1],
        [100.0, f64::INFINITY, 0.0, 0.1],
        [-5.0, 0.1, 0.0, 0.1],
        [100.0, 0.1, 0.0, f64::NAN],
        // ψ̇v_c/g = 1e300: K_m overflows; not the small-ψ̇ case.
        [100.0, 0.1, 0.0, 1e300 * 9.81 / ac.vc_mps()],
        [1e300, 0.1, 0.0, 0.1],
    ] {
        let sol = s.solve(args[0], args[1], args[2], args[3]);
        assert!(sol
            .roots
            .iter()
            .all(|r| r.status == RootStatus::InvalidInput));
        assert_eq!(sol.case, MachCase::None);
    }
}

/// Both sides of the rank-one switch: perturbing the model so that rank [K_m5, K_m6, K_m7]
/// is just 2 (the generic case) moves the four finite roots only slightly.
#[test]
fn rank_one_switch_is_continuous() {
    let base = RANK_ONE_MODEL;
    let ac1 = parse_model(base, "inline").unwrap();
    let (vc, g) = (ac1.vc_mps(), ac1.mass.gravity_mps2);
    let (v, a, w) = (0.6 * vc, 0.5, 12.0 * g / vc);
    let one = MachSolver::new(&ac1).solve(v, a, 0.0, w);
    assert_eq!(one.case, MachCase::RankOne);
    let real1: Vec<_> = one.roots.iter().filter(|r| r.is_real()).collect();
    assert!(!real1.is_empty());
    for eps in ["1e-4", "1e-2"] {
        // A pure-roll aileron plus a small yaw term: the roll torque leaves G's range again.
        let text = base.replace("[0, 0, 0, -0.06]]", &format!("[0, {eps}, 0, -0.06]]"));
        let ac2 = parse_model(&text, "inline").unwrap();
        let two = MachSolver::new(&ac2).solve(v, a, 0.0, w);
        assert_eq!(two.case, MachCase::Generic, "eps {eps}");
        for r in &real1 {
            let d = two
                .roots
                .iter()
                .filter(|q| q.is_real())
                .map(|q| {
                    (0..3)
                        .map(|k| (q.e3[k] - r.e3[k]).abs())
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 100.0 * eps.parse::<f64>().unwrap(),
                "eps {eps}: nearest generic root {d} away"
            );
        }
    }
}
