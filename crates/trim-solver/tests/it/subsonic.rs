//! The subsonic closed form on the paper's example and on degenerate inputs.
use trim_solver::model::load_model_file;
use trim_solver::model::Aircraft;
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::RootStatus;

/// Fig. 1: β = 0.1, φ = 0.2, θ = 0.3, 0 ≤ α ≤ 0.3.
#[test]
fn fig1_slice_speed_decreases_and_residuals_are_tiny() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut prev = f64::INFINITY;
    for i in 0..=60 {
        let alpha = 0.3 * i as f64 / 60.0;
        let sol = s.solve(0.3, 0.2, alpha, 0.1);
        // docs/paper-notes.md: on this slice exactly one root is a real trim; the other has a₂s < 0.
        assert_eq!(sol.real_count(), 1, "alpha {alpha}: {:?}", sol.roots);
        let real = sol.roots.iter().find(|r| r.is_real()).unwrap();
        let other = sol.roots.iter().find(|r| !r.is_real()).unwrap();
        assert_eq!(other.status, RootStatus::NegativeSpeedSquared);
        assert!(other.speed_ratio_sq < 0.0);
        assert!(real.residual <= 1e-10, "residual {}", real.residual);
        assert!(real.speed_ratio < prev, "speed must decrease with alpha");
        prev = real.speed_ratio;
        // The returned attitude and airflow are the inputs.
        assert_eq!(
            (real.theta_rad, real.phi_rad, real.alpha_rad, real.beta_rad),
            (0.3, 0.2, alpha, 0.1)
        );
        let e3n = real.e3.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((e3n - 1.0).abs() < 1e-15);
        // Controls are eq (3) inverted.
        assert!(
            (real.thrust_n - real.h[0] * ac.mass.weight_n()).abs()
                < 1e-9 * real.thrust_n.abs().max(1.0)
        );
        assert!((real.elevator_rad * real.speed_ratio.powi(2) - real.h[2]).abs() < 1e-12);
    }
    // Fig. 1's range: ‖v‖/v_c from above 4 at α = 0.01 down to about 1 at α = 0.3.
    let lo = s.solve(0.3, 0.2, 0.3, 0.1).roots[0].speed_ratio;
    assert!(lo > 0.7 && lo < 1.2, "{lo}");
}

#[test]
fn tabular_model_gives_the_analytic_trims_to_interpolation_accuracy() {
    let path = &format!(
        "{}/../../fixtures/aircraft/paper-fighter-tabular.toml",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR")
    );
    let tab = load_model_file(std::path::Path::new(path)).unwrap();
    let ana = Aircraft::paper_fighter();
    let mut st = SubsonicSolver::new(&tab).unwrap();
    let mut sa = SubsonicSolver::new(&ana).unwrap();
    for i in 1..=29 {
        let alpha = 0.01 * i as f64 + 0.003;
        let (a, t) = (
            sa.solve(0.3, 0.2, alpha, 0.1).roots[0],
            st.solve(0.3, 0.2, alpha, 0.1).roots[0],
        );
        assert!(a.is_real() && t.is_real());
        assert!(t.residual <= 1e-10);
        let rel = (a.speed_ratio - t.speed_ratio).abs() / a.speed_ratio;
        assert!(
            rel < 2e-3,
            "alpha {alpha}: {} vs {}",
            a.speed_ratio,
            t.speed_ratio
        );
    }
}

#[test]
fn mach_dependent_model_is_refused() {
    let ac = Aircraft::paper_transonic();
    let err = SubsonicSolver::new(&ac).unwrap_err().to_string();
    assert!(
        err.contains("paper-transonic") && err.contains("Mach"),
        "{err}"
    );
}

#[test]
fn non_finite_inputs_get_a_status() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    for args in [
        [f64::NAN, 0.2, 0.1, 0.1],
        [0.3, f64::INFINITY, 0.1, 0.1],
        [0.3, 0.2, f64::NAN, 0.1],
        [0.3, 0.2, 0.1, f64::NEG_INFINITY],
    ] {
        let sol = s.solve(args[0], args[1], args[2], args[3]);
        assert!(
            sol.roots
                .iter()
                .all(|r| r.status == RootStatus::InvalidInput),
            "{args:?}"
        );
    }
}

#[test]
fn out_of_table_range_gets_a_status() {
    let path = &format!(
        "{}/../../fixtures/aircraft/paper-fighter-tabular.toml",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR")
    );
    let tab = load_model_file(std::path::Path::new(path)).unwrap();
    let mut s = SubsonicSolver::new(&tab).unwrap();
    let sol = s.solve(0.3, 0.2, 1.65, 0.1);
    assert!(sol
        .roots
        .iter()
        .all(|r| r.status == RootStatus::ModelOutOfRange));
}

/// A model whose forces are fully actuated: G⊥ spans only torques, the torque rows of H vanish
/// (no C^{τ0}, no C^{τω}, isotropic J), so K = 0.
#[test]
fn rank_deficient_k_is_reported() {
    let text = r#"
format = 1
name = "fully-actuated-forces"
[mass]
mass_kg = 1000
inertia_kgm2 = [[500, 0, 0], [0, 500, 0], [0, 0, 500]]
[geometry]
wing_area_m2 = 10
span_m = 10
chord_m = 1
[environment]
air_density_kgpm3 = 1.2
gravity_mps2 = 9.81
[aero]
cf0 = [-0.05, 0, -4]
ct0 = [0, 0, 0]
cfw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
ctw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
cfh = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]
cth = [[0, 0, 0, 1], [0, 0, 0, 0], [0, 0, 0, 0]]
"#;
    let ac = trim_solver::model::parse_model(text, "inline").unwrap();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let sol = s.solve(0.3, 0.2, 0.1, 0.0);
    assert!(
        sol.roots
            .iter()
            .all(|r| r.status == RootStatus::RankDeficientK),
        "{:?}",
        sol.roots[0].status
    );
    // And G rank < 4 is its own status.
    let g_def = text.replace("cth = [[0, 0, 0, 1]", "cth = [[0, 0, 0, 0]");
    let ac = trim_solver::model::parse_model(&g_def, "inline").unwrap();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    assert!(s
        .solve(0.3, 0.2, 0.1, 0.0)
        .roots
        .iter()
        .all(|r| r.status == RootStatus::RankDeficientG));
}

/// Along θ at fixed (φ, α, β) the two roots meet where an eigenvalue of D crosses zero and
/// become complex beyond; at the crossing both are returned and flagged as a double root.
#[test]
fn double_root_between_real_and_complex() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let (phi, alpha, beta) = (-2.1616916728965583, 0.7924612091908946, 0.02636487920267222);
    let af = s.prepare(alpha, beta);
    let definite = |th: f64| {
        let d = s.solve_at(&af, th, phi).d_eigenvalues;
        d[0] * d[1] > 0.0
    };
    // Scan θ for a change between indefinite and definite D.
    let grid: Vec<f64> = (0..=400).map(|i| -1.5 + 3.0 * i as f64 / 400.0).collect();
    let pair = grid
        .windows(2)
        .find(|w| definite(w[0]) != definite(w[1]))
        .map(|w| [w[0], w[1]]);
    let Some(w) = pair else {
        panic!("no definite/indefinite change of D along theta")
    };
    let (mut lo, mut hi) = (w[0], w[1]);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if definite(mid) == definite(lo) {
            lo = mid
        } else {
            hi = mid
        }
    }
    let indefinite_side = if definite(lo) { hi } else { lo };
    let at = s.solve_at(&af, indefinite_side, phi);
    assert!(
        at.roots.iter().all(|r| r.near_double_root),
        "{:?}",
        at.d_eigenvalues
    );
    assert!(at.roots.iter().all(|r| r.status != RootStatus::Complex));
    // The two candidates coincide.
    let (a, b) = (at.roots[0].speed_ratio_sq, at.roots[1].speed_ratio_sq);
    assert!((a - b).abs() <= 1e-5 * a.abs().max(1.0), "{a} vs {b}");
    let definite_end = if definite(w[0]) { w[0] } else { w[1] };
    let beyond = s.solve_at(&af, definite_end, phi);
    assert!(beyond.roots.iter().all(|r| r.status == RootStatus::Complex));
}

/// A thrust-vectoring model (thrust along −z) hovers at θ = φ = 0: ‖v‖ = 0 exactly, where the
/// deflections are undetermined (eq 3). With a diagonal J any spin rate about the vertical
/// is a trim (a continuum); with cross products of inertia the hover is isolated.
#[test]
fn hover_of_a_thrust_vectoring_model() {
    let text = r#"
format = 1
name = "vtol"
[mass]
mass_kg = 1000
inertia_kgm2 = [[500, 0, 0], [0, 800, 0], [0, 0, 1200]]
[geometry]
wing_area_m2 = 10
span_m = 10
chord_m = 1
[environment]
air_density_kgpm3 = 1.2
gravity_mps2 = 9.81
[aero]
cf0 = [-0.05, -0.5, -4]
ct0 = [-0.1, -0.7, 0.2]
cfw = [[0, 0, 0], [-0.04, 0, 2], [0, -70, 0]]
ctw = [[-1.4, 0, 0.5], [0, -40, 0], [-0.02, 0, -1.2]]
cfh = [[0, 0, 0, 0], [0, 0, 0, 0.08], [-1, 0, 0.08, 0]]
cth = [[0, 0.06, 0, 0.007], [0, 0, 0.36, 0], [0, 0.17, 0, -0.06]]
"#;
    let ac = trim_solver::model::parse_model(text, "inline").unwrap();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let sol = s.solve(0.0, 0.0, 0.1, 0.0);
    assert!(
        sol.roots.iter().all(|r| r.status == RootStatus::Continuum),
        "{:?}",
        sol.roots.map(|r| r.status)
    );
    let skew = text.replace(
        "[[500, 0, 0], [0, 800, 0], [0, 0, 1200]]",
        "[[500, 0, 0], [0, 800, 30], [0, 30, 1200]]",
    );
    let ac = trim_solver::model::parse_model(&skew, "inline").unwrap();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let sol = s.solve(0.0, 0.0, 0.1, 0.0);
    let hover = sol
        .roots
        .iter()
        .find(|r| r.is_real() && r.speed_ratio == 0.0)
        .expect("a hover root");
    assert!(!hover.deflections_defined && hover.elevator_rad.is_nan());
    assert!((hover.thrust_over_weight - 1.0).abs() < 1e-12);
    // The hover is a double root of eq (24) (both candidates meet at n = [1, 0, 0, 0]), so
    // its turn rate is only determined to about √ε.
    assert!(hover.turn_rate_ratio.abs() < 1e-3);
    assert!(hover.residual <= 1e-10, "{}", hover.residual);
}
