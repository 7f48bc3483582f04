//! The Stevens & Lewis F-16's published trims reproduced, and every F-16 trim checked against
//! an independent numerical multi-start and a time integration.
//!
//! Source of the published values: Stevens, Lewis & Johnson, *Aircraft Control and
//! Simulation*, 3rd ed. (2015): Table 3.6-2 (steady level flight at sea level, xcg = 0.35, over
//! airspeed) and Table 3.6-3 (502 ft/s at sea level: xcg 0.35, 0.30, 0.38 and the coordinated
//! turn at ψ̇ = 0.3 rad/s, xcg 0.30). A printed value is reproduced when ours rounds to it:
//! |ours − printed| ≤ half a unit of its last printed digit.
use nalgebra::Vector3;
use trim_solver::condition::{Condition, ConditionParams, ConditionSolution, ConditionSolver};
use trim_solver::eom::rk4_step;
use trim_solver::mach::MachSolver;
use trim_solver::model::f16::cg_from_xcg;
use trim_solver::model::units::FT_M;
use trim_solver::model::Aircraft;
use trim_solver::numeric::{multistart_mach, NumericParams, Rng};
use trim_solver::{Root, RootStatus};

fn f16(xcg: f64) -> Aircraft {
    Aircraft::stevens_lewis_f16()
        .with_cg(Vector3::new(cg_from_xcg(xcg), 0.0, 0.0))
        .unwrap()
}

fn condition(ac: &Aircraft, v_ftps: f64, turn: f64, beta: f64) -> ConditionSolution {
    ConditionSolver::new(ac).solve(
        &Condition {
            airspeed_mps: v_ftps * FT_M,
            climb_angle_rad: 0.0,
            turn_rate_radps: turn,
            beta_rad: beta,
        },
        &ConditionParams::for_model(ac),
    )
}

/// `ours` rounds to `printed`, given with `decimals` decimals.
fn rounds_to(ours: f64, printed: f64, decimals: i32, what: &str) {
    let half = 0.5 * 10f64.powi(-decimals) * (1.0 + 1e-9);
    assert!(
        (ours - printed).abs() <= half,
        "{what}: ours {ours:.7} does not round to the printed {printed}"
    );
}

/// The upright trim (|φ| < π/2) whose α is nearest `alpha_deg`.
fn upright(sol: &ConditionSolution, alpha_deg: f64) -> Root {
    sol.trims
        .iter()
        .map(|t| t.root)
        .filter(|r| r.phi_rad.abs() < std::f64::consts::FRAC_PI_2)
        .min_by(|a, b| {
            (a.alpha_rad.to_degrees() - alpha_deg)
                .abs()
                .total_cmp(&(b.alpha_rad.to_degrees() - alpha_deg).abs())
        })
        .expect("an upright trim")
}

/// Table 3.6-2: V (ft/s), throttle, α (deg), δe (deg), with the decimals printed.
const LEVEL: [(f64, f64, f64, f64, i32, i32, i32); 16] = [
    (130.0, 0.816, 45.6, 20.1, 3, 1, 1),
    (140.0, 0.736, 40.3, -1.36, 3, 1, 2),
    (150.0, 0.619, 34.6, 0.173, 3, 1, 3),
    (170.0, 0.464, 27.2, 0.621, 3, 1, 3),
    (200.0, 0.287, 19.7, 0.723, 3, 1, 3),
    (260.0, 0.148, 11.6, -0.090, 3, 1, 3),
    (300.0, 0.122, 8.49, -0.591, 3, 2, 3),
    (350.0, 0.107, 5.87, -0.539, 3, 2, 3),
    (400.0, 0.108, 4.16, -0.591, 3, 2, 3),
    (440.0, 0.113, 3.19, -0.671, 3, 2, 3),
    (500.0, 0.137, 2.14, -0.756, 3, 2, 3),
    (540.0, 0.160, 1.63, -0.798, 3, 2, 3),
    (600.0, 0.200, 1.04, -0.846, 3, 2, 3),
    (640.0, 0.230, 0.742, -0.871, 3, 3, 3),
    (700.0, 0.282, 0.382, -0.900, 3, 3, 3),
    (800.0, 0.378, -0.045, -0.943, 3, 3, 3),
];

#[test]
fn book_level_flight_table_over_airspeed() {
    let ac = f16(0.35);
    let mut mach = MachSolver::new(&ac);
    for (v, thtl, alpha, de, dt, da, dd) in LEVEL {
        let sol = condition(&ac, v, 0.0, 0.0);
        let r = upright(&sol, alpha);
        let at = format!("{v} ft/s");
        assert!(r.is_real() && r.residual <= 1e-9, "{at}: {r:?}");
        assert!(sol.trims.iter().all(|t| t.climb_angle_rad.abs() <= 1e-9));
        rounds_to(r.throttle, thtl, dt, &format!("{at} throttle"));
        rounds_to(r.alpha_rad.to_degrees(), alpha, da, &format!("{at} alpha"));
        rounds_to(
            r.elevator_rad.to_degrees(),
            de,
            dd,
            &format!("{at} elevator"),
        );
        // `solve mach` at that α gives the same trim among its roots.
        let cell = &mach.solve_cells(v * FT_M, r.alpha_rad, 0.0, 0.0)[r.cell as usize];
        assert!(
            cell.roots.iter().any(|m| m.is_real()
                && (m.elevator_rad - r.elevator_rad).abs() < 1e-9
                && (m.throttle - r.throttle).abs() < 1e-9),
            "{at}: solve mach lacks the condition's trim"
        );
    }
}

#[test]
fn book_502_fps_trims_at_three_cg_positions() {
    // α (rad, 4 significant), throttle (4 decimals), δe (deg).
    for (xcg, alpha, thtl, de, de_dec) in [
        (0.35, 0.03691f64, 0.1385, -0.7588, 4),
        (0.30, 0.03936, 0.1485, -1.931, 3),
        (0.38, 0.03544, 0.1325, -0.05590, 5),
    ] {
        let sol = condition(&f16(xcg), 502.0, 0.0, 0.0);
        let r = upright(&sol, alpha.to_degrees());
        let at = format!("xcg {xcg}");
        rounds_to(r.alpha_rad, alpha, 5, &format!("{at} alpha"));
        rounds_to(r.theta_rad, alpha, 5, &format!("{at} theta"));
        rounds_to(r.throttle, thtl, 4, &format!("{at} throttle"));
        rounds_to(
            r.elevator_rad.to_degrees(),
            de,
            de_dec,
            &format!("{at} elevator"),
        );
        assert!(r.phi_rad.abs() < 1e-9 && r.aileron_rad.abs() < 1e-9 && r.rudder_rad.abs() < 1e-9);
    }
}

/// The coordinated turn: β is the book's trim output (4.8e-4 rad, two digits), so we trim at
/// each end of its rounding interval and require every printed value to round from some β in
/// it (the values move monotonically with β over so short an interval).
#[test]
fn book_coordinated_turn() {
    let ac = f16(0.30);
    let printed: [(&str, f64, i32); 10] = [
        ("alpha", 0.2485, 4),
        ("theta", 0.05185, 5),
        ("phi", 1.367, 3),
        ("p", -0.01555, 5),
        ("q", 0.2934, 4),
        ("r", 0.06071, 5),
        ("throttle", 0.8499, 4),
        ("elevator", -6.256, 3),
        ("aileron", 0.09891, 5),
        ("rudder", -0.4218, 4),
    ];
    let values = |beta: f64| -> [f64; 10] {
        let sol = condition(&ac, 502.0, 0.3, beta);
        let r = upright(&sol, 14.24);
        assert!(r.is_real() && r.residual <= 1e-9);
        let w = Vector3::from(r.e3) * 0.3;
        [
            r.alpha_rad,
            r.theta_rad,
            r.phi_rad,
            w.x,
            w.y,
            w.z,
            r.throttle,
            r.elevator_rad.to_degrees(),
            r.aileron_rad.to_degrees(),
            r.rudder_rad.to_degrees(),
        ]
    };
    let (lo, hi) = (values(4.75e-4), values(4.85e-4));
    for (k, (name, p, dec)) in printed.iter().enumerate() {
        let half = 0.5 * 10f64.powi(-dec) * (1.0 + 1e-9);
        let (a, b) = (lo[k].min(hi[k]), lo[k].max(hi[k]));
        assert!(
            *p + half >= a && *p - half <= b,
            "{name}: ours [{a:.7}, {b:.7}] over β's rounding interval misses the printed {p}"
        );
    }
}

/// Independent check: Levenberg–Marquardt on the F-16's own f_dyn (the piecewise tables, no
/// cells) from many random starts finds no trim the closed form lacks.
#[test]
fn numeric_multistart_finds_no_other_f16_trim() {
    let ac = f16(0.35);
    let mut s = MachSolver::new(&ac);
    let mut rng = Rng::new(7);
    let (mut matched, mut points) = (0, 0);
    while points < 6 {
        let (v, a, b, w) = (
            rng.range(90.0, 250.0),
            rng.range(-0.1, 0.8),
            rng.range(-0.1, 0.1),
            rng.range(-0.5, 0.5),
        );
        let real: Vec<Root> = s
            .solve_cells(v, a, b, w)
            .iter()
            .flat_map(|c| c.roots.iter().copied().filter(Root::is_real))
            .collect();
        if real.is_empty() {
            continue;
        }
        points += 1;
        let ms = multistart_mach(&ac, v, a, b, w, 60, 11, &NumericParams::default());
        for t in &ms.trims {
            assert!(
                real.iter()
                    .any(|r| (0..3).all(|k| (r.e3[k] - t.e3[k]).abs() < 1e-6)),
                "numeric trim e3={:?} δe={} at ({v}, {a}, {b}, {w}) missing from the closed form",
                t.e3,
                t.elevator_rad
            );
            matched += 1;
        }
    }
    assert!(
        matched >= 3,
        "the multi-start should find trims to compare ({matched})"
    );
}

/// Every real root of every cell has its deflection in its cell; every other real root of a
/// cell's affine model is `outside_cell`, never dropped.
#[test]
fn cells_account_for_every_root() {
    let ac = f16(0.35);
    let mut s = MachSolver::new(&ac);
    let mut rng = Rng::new(3);
    let mut outside = 0;
    for _ in 0..200 {
        let (v, a, b, w) = (
            rng.range(40.0, 250.0),
            rng.range(-0.2, 0.9),
            rng.range(-0.3, 0.3),
            rng.range(-1.0, 1.0),
        );
        for (k, cell) in s.solve_cells(v, a, b, w).iter().enumerate() {
            assert_eq!(cell.roots.len(), 8);
            for r in &cell.roots {
                assert_eq!(r.cell as usize, k);
                let (lo, hi) = ac.cell_ranges(k, ac.mach(v))[1];
                match r.status {
                    RootStatus::Real => {
                        assert!(r.elevator_rad >= lo && r.elevator_rad <= hi);
                        assert!(r.residual <= 1e-9);
                    }
                    RootStatus::OutsideCell => {
                        assert!(!(r.elevator_rad >= lo && r.elevator_rad <= hi));
                        outside += 1;
                    }
                    _ => {}
                }
            }
        }
    }
    assert!(
        outside > 0,
        "the sample should meet roots outside their cell"
    );
}

/// Every F-16 trim found at a set of conditions, flown on the 6-DOF with its controls held for
/// 2 s: v, ω and e3 stay on the helix to integrator accuracy (the time is short against the
/// divergence of unstable trims).
#[test]
fn f16_trims_stay_on_their_helix() {
    let ac = f16(0.30);
    let mut flown = 0;
    for (v, w) in [(502.0, 0.0), (502.0, 0.3), (300.0, 0.1), (900.0, -0.2)] {
        for t in condition(&ac, v, w, 0.0).trims {
            let r = t.root;
            let (mut x, u) = (r.state(), r.controls());
            let dt = 0.005;
            for _ in 0..400 {
                x = rk4_step(&ac, &x, &u, None, dt).unwrap();
            }
            let x0 = r.state();
            let dv = (x.v_mps - x0.v_mps).norm() / x0.v_mps.norm();
            let de3 = (x.e3 - x0.e3).norm();
            let dw = (x.omega_radps - x0.omega_radps).norm();
            assert!(
                dv < 1e-6 && de3 < 1e-6 && dw < 1e-6,
                "trim at {v} ft/s, ψ̇ {w}, α {:.4}: drifted dv {dv:e} de3 {de3:e} dω {dw:e}",
                r.alpha_rad
            );
            flown += 1;
        }
    }
    assert!(flown >= 6, "{flown}");
}
