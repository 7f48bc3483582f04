//! The stability of trims against independent facts: central differences of the independent
//! EOM in other coordinates (body velocity, body rates, e3 as a 3-vector: 9 states, one zero
//! eigenvalue more), time integration from perturbed trims, mirror symmetry, and the published
//! linear model of the Stevens & Lewis F-16.
use nalgebra::{SMatrix, Vector3};
use trim_solver::eom::{f_dyn, rk4_step, Controls, State};
use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;
use trim_solver::numeric::Rng;
use trim_solver::stability::{ModeName, Stability, StabilityAnalyzer};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Root;

use crate::common::random_angles;

/// Thrust with the throttle held: the engine tables at the trim's power and the state's Mach
/// (the trim's own thrust for models without an engine).
fn held_thrust(ac: &Aircraft, r: &Root, speed: f64) -> f64 {
    match (&ac.engine, ac.throttle_for(r.thrust_n, r.airspeed_mps)) {
        (Some(e), Some(set)) => e.thrust_at_power(set.power, ac.mach(speed), ac.altitude_m),
        _ => r.thrust_n,
    }
}

fn deriv(ac: &Aircraft, r: &Root, x: &[f64; 9]) -> [f64; 9] {
    let s = State {
        v_mps: Vector3::new(x[0], x[1], x[2]),
        omega_radps: Vector3::new(x[3], x[4], x[5]),
        e3: Vector3::new(x[6], x[7], x[8]),
    };
    let u = Controls {
        thrust_n: held_thrust(ac, r, s.v_mps.norm()),
        ..r.controls()
    };
    let a = f_dyn(ac, &s, &u, None).unwrap();
    let de3 = -s.omega_radps.cross(&s.e3);
    [
        a.vdot_mps2.x,
        a.vdot_mps2.y,
        a.vdot_mps2.z,
        a.omegadot_radps2.x,
        a.omegadot_radps2.y,
        a.omegadot_radps2.z,
        de3.x,
        de3.y,
        de3.z,
    ]
}

/// Eigenvalues of the 9-state central-difference Jacobian of `f_dyn`.
fn fd_eigenvalues(ac: &Aircraft, r: &Root) -> Vec<nalgebra::Complex<f64>> {
    let s = r.state();
    let x0 = [
        s.v_mps.x,
        s.v_mps.y,
        s.v_mps.z,
        s.omega_radps.x,
        s.omega_radps.y,
        s.omega_radps.z,
        s.e3.x,
        s.e3.y,
        s.e3.z,
    ];
    let mut jac = SMatrix::<f64, 9, 9>::zeros();
    for k in 0..9 {
        let h = 1e-5 * if k < 3 { r.airspeed_mps.max(1.0) } else { 1.0 };
        let (mut xp, mut xm) = (x0, x0);
        xp[k] += h;
        xm[k] -= h;
        let (fp, fm) = (deriv(ac, r, &xp), deriv(ac, r, &xm));
        for i in 0..9 {
            jac[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac.complex_eigenvalues().iter().copied().collect()
}

/// Our eight eigenvalues are the nine of the other coordinates but the one at zero (|e3|).
fn check_against_fd(ac: &Aircraft, r: &Root, st: &Stability) {
    let mut fd = fd_eigenvalues(ac, r);
    let zero = (0..fd.len())
        .min_by(|&i, &j| fd[i].norm().total_cmp(&fd[j].norm()))
        .unwrap();
    assert!(
        fd[zero].norm() < 1e-6,
        "the |e3| eigenvalue is {}",
        fd[zero]
    );
    fd.remove(zero);
    for e in st.eigenvalues {
        let z = nalgebra::Complex::new(e[0], e[1]);
        let (k, d) = fd
            .iter()
            .enumerate()
            .map(|(k, f)| (k, (f - z).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d <= 1e-6 * z.norm().max(1.0),
            "eigenvalue {z} vs central differences {} (trim α {:.4}, ‖v‖ {:.2})",
            fd[k],
            r.alpha_rad,
            r.airspeed_mps
        );
        fd.remove(k);
    }
}

#[test]
fn paper_fighter_eigenvalues_match_central_differences() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut st = StabilityAnalyzer::new(&ac);
    let mut rng = Rng::new(5);
    let mut checked = 0;
    while checked < 40 {
        let a = random_angles(&mut rng);
        for r in s
            .solve(a[0], a[1], a[2], a[3])
            .roots
            .iter()
            .filter(|r| r.is_real() && r.speed_ratio > 0.2)
        {
            let stab = st.analyze(r).unwrap();
            assert!(
                stab.equilibrium_residual < 1e-9,
                "{}",
                stab.equilibrium_residual
            );
            check_against_fd(&ac, r, &stab);
            checked += 1;
        }
    }
}

/// Two trims analysed together give each the bits it gets alone (their QRs interleave, their
/// results must not mix): the paper fighter's trims at random angles and the F-16's over its
/// four control cells, paired in order, with a root that is no trim in some pairs.
#[test]
fn paired_analysis_is_the_single_one_bit_for_bit() {
    let bits = |s: &Stability| {
        let mut v: Vec<u64> = s
            .eigenvalues
            .iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect();
        for m in &s.modes {
            v.extend([m.eigenvalue[0].to_bits(), m.eigenvalue[1].to_bits()]);
            v.extend(m.participation.iter().map(|x| x.to_bits()));
            v.push(m.name as u64);
        }
        v.extend([
            s.stable as u64,
            s.unstable_count as u64,
            s.max_real_part.to_bits(),
        ]);
        v
    };
    let paper = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&paper).unwrap();
    let mut rng = Rng::new(11);
    // The real roots, with one that is no trim after every fifth: pairs of two trims and
    // pairs of a trim with a root without a stability.
    let mix = |all: Vec<Root>| {
        let (real, other): (Vec<Root>, Vec<Root>) = all.into_iter().partition(Root::is_real);
        let mut out = Vec::new();
        for (i, r) in real.into_iter().enumerate() {
            out.push(r);
            if i % 5 == 4 {
                out.extend(other.get(i / 5).copied());
            }
        }
        out
    };
    let mut all = Vec::new();
    while all.iter().filter(|r: &&Root| r.is_real()).count() < 300 {
        let a = random_angles(&mut rng);
        all.extend(s.solve(a[0], a[1], a[2], a[3]).roots);
    }
    let paper_roots = mix(all);
    let f16 = Aircraft::stevens_lewis_f16();
    let mut m = MachSolver::new(&f16);
    let mut all = Vec::new();
    for iv in 0..8 {
        for ia in 0..8 {
            for w in [-0.2, 0.05, 0.3] {
                let (v, a) = (
                    60.0 + 25.0 * iv as f64,
                    f64::to_radians(-4.0 + 4.5 * ia as f64),
                );
                for cell in m.solve_cells(v, a, 0.01, w).to_vec() {
                    all.extend(cell.roots);
                }
            }
        }
    }
    let f16_roots = mix(all);
    for (ac, roots) in [(&paper, &paper_roots), (&f16, &f16_roots)] {
        let mut st = StabilityAnalyzer::new(ac);
        let (mut real_pairs, mut mixed) = (0, 0);
        for w in roots.chunks(2).filter(|w| w.len() == 2) {
            let (mut a, mut b) = (Stability::default(), Stability::default());
            let [ra, rb] = st.analyze_pair_into([&w[0], &w[1]], [&mut a, &mut b]);
            for (root, paired, got) in [(&w[0], &a, ra), (&w[1], &b, rb)] {
                match st.analyze(root) {
                    Ok(alone) => {
                        assert!(
                            got.is_ok(),
                            "{}: paired failed where alone did not",
                            ac.name
                        );
                        assert_eq!(bits(paired), bits(&alone), "{}", ac.name);
                    }
                    Err(e) => assert_eq!(got.unwrap_err(), e, "{}", ac.name),
                }
            }
            match (w[0].is_real(), w[1].is_real()) {
                (true, true) => real_pairs += 1,
                (true, false) | (false, true) => mixed += 1,
                _ => {}
            }
        }
        assert!(
            real_pairs >= 10 && mixed >= 3,
            "{}: {real_pairs} {mixed}",
            ac.name
        );
    }
}

#[test]
fn f16_eigenvalues_match_central_differences() {
    // Held throttle: the thrust follows Mach through the engine tables in both computations.
    let ac = Aircraft::stevens_lewis_f16().at_altitude(3000.0).unwrap();
    let mut m = MachSolver::new(&ac);
    let mut st = StabilityAnalyzer::new(&ac);
    let mut checked = 0;
    // Away from the tables' breakpoints (α every 5°, β every 5° or 10°, and β = 0, where the
    // tables over signed β have a corner and a central difference averages two slopes).
    for (v, a_deg, b_deg, w) in [
        (150.0, 7.3, 1.2, 0.0),
        (120.0, 12.4, -2.1, 0.1),
        (200.0, 2.6, 3.3, -0.05),
        (90.0, 22.2, -1.7, 0.2),
        (160.0, 3.1, 0.8, 0.02),
        (110.0, 8.8, -0.6, -0.15),
        (140.0, 6.2, 2.4, 0.3),
    ] {
        let (a, b) = (f64::to_radians(a_deg), f64::to_radians(b_deg));
        for cell in m.solve_cells(v, a, b, w).to_vec() {
            for r in cell.roots.iter().filter(|r| r.is_real()) {
                let stab = st.analyze(r).unwrap();
                check_against_fd(&ac, r, &stab);
                checked += 1;
            }
        }
    }
    assert!(checked >= 3, "{checked}");
}

/// Stevens, Lewis & Johnson, *Aircraft Control and Simulation* (3rd ed.): the F-16 trimmed
/// level at 502 ft/s, sea level, xcg = 0.30; the longitudinal modes of their linear model
/// (phugoid −0.0087 ± 0.0739j, short period −1.2039 ± 1.4922j) and the lateral ones of their
/// Example 3.8-1 (dutch roll −0.4399 ± 3.220j, spiral −0.0128, roll −3.601). Their models are
/// decoupled: the eigenvalues of our Jacobian's longitudinal block (‖v‖, α, q, θ) and lateral
/// block (β, p, r, φ) lie within 1e-3 of each published value's size (the book linearises by
/// finite differences and prints four digits). Our full model couples the two (the engine's
/// gyroscopic moment ties q to r); its modes carry the published names and lie within 3e-3.
#[test]
fn f16_level_flight_modes_match_the_published_linear_model() {
    use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
    let ac = Aircraft::stevens_lewis_f16()
        .with_cg(Vector3::new(0.1725168, 0.0, 0.0))
        .unwrap();
    let sol = ConditionSolver::new(&ac).solve(
        &Condition {
            airspeed_mps: 502.0 * 0.3048,
            climb_angle_rad: 0.0,
            turn_rate_radps: 0.0,
            beta_rad: 0.0,
        },
        &ConditionParams::for_model(&ac),
    );
    let r = sol
        .trims
        .iter()
        .map(|t| t.root)
        .find(|r| r.phi_rad.abs() < 0.1)
        .unwrap();
    let stab = StabilityAnalyzer::new(&ac).analyze(&r).unwrap();
    assert!(stab.stable && stab.unstable_count == 0);
    let block = |idx: [usize; 4]| {
        let m = nalgebra::Matrix4::from_fn(|i, j| stab.jacobian[idx[i]][idx[j]]);
        m.complex_eigenvalues()
    };
    let lon = block([0, 1, 4, 6]);
    let lat = block([2, 3, 5, 7]);
    for (eigs, re, im) in [
        (&lon, -0.0087, 0.0739),
        (&lon, -1.2039, 1.4922),
        (&lat, -0.4399, 3.220),
        (&lat, -0.0128, 0.0),
        (&lat, -3.601, 0.0),
    ] {
        // 1e-3 of the value, or half a unit of the last printed digit (the spiral's −0.0128).
        let tol = (1e-3 * f64::hypot(re, im)).max(5e-5);
        let near = |z: &nalgebra::Complex<f64>| (z.re - re).hypot(z.im.abs() - im) <= tol;
        assert!(
            eigs.iter().any(near),
            "published {re} ± {im}j not within 1e-3 among the decoupled block's {eigs:?}"
        );
    }
    let published = [
        (ModeName::Phugoid, -0.0087, 0.0739),
        (ModeName::ShortPeriod, -1.2039, 1.4922),
        (ModeName::DutchRoll, -0.4399, 3.220),
        (ModeName::Spiral, -0.0128, 0.0),
        (ModeName::Roll, -3.601, 0.0),
    ];
    assert_eq!(stab.modes.len(), 5);
    for (name, re, im) in published {
        let m = stab
            .modes
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("no {} mode in {:?}", name.name(), stab.modes));
        let d = (m.eigenvalue[0] - re).hypot(m.eigenvalue[1] - im);
        assert!(
            d <= 3e-3 * re.hypot(im),
            "{}: ours {:?}, published {re} ± {im}j",
            name.name(),
            m.eigenvalue
        );
    }
}

/// The mirror image of a trim, (β, p, r, φ, ψ̇, δa, δr) → −, has the same spectrum, for a
/// model that is mirror symmetric: the paper's fighter with its two small products of inertia
/// J_xy, J_yz set to zero (its aero functions are even or odd in β as symmetry asks). With them
/// the spectra differ, checked too. (The F-16's data are not mirror symmetric: its DLDA,
/// DLDR, DNDA and DNDR tables differ between ±β by up to 0.08.)
#[test]
fn mirror_images_have_the_same_spectrum() {
    let spectra = |ac: &Aircraft| {
        let mut m = MachSolver::new(ac);
        let mut st = StabilityAnalyzer::new(ac);
        let (v, a, b, w) = (90.0, 0.25, 0.05, 0.3);
        let mut pairs = Vec::new();
        let left: Vec<Root> = m
            .solve_cells(v, a, b, w)
            .iter()
            .flat_map(|c| c.roots)
            .filter(Root::is_real)
            .collect();
        let right: Vec<Root> = m
            .solve_cells(v, a, -b, -w)
            .iter()
            .flat_map(|c| c.roots)
            .filter(Root::is_real)
            .collect();
        for l in &left {
            // The mirror image: e3 → (e3x, −e3y, e3z); the nearest trim of the mirrored point.
            let mirrored = [l.e3[0], -l.e3[1], l.e3[2]];
            let gap = |r: &Root| (0..3).map(|k| (r.e3[k] - mirrored[k]).abs()).sum::<f64>();
            let r = right
                .iter()
                .min_by(|a, b| gap(a).total_cmp(&gap(b)))
                .expect("a trim");
            let (sl, sr) = (st.analyze(l).unwrap(), st.analyze(r).unwrap());
            let d = sl
                .eigenvalues
                .iter()
                .zip(&sr.eigenvalues)
                .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
                .fold(0.0f64, f64::max);
            let controls =
                (r.aileron_rad + l.aileron_rad).abs() + (r.rudder_rad + l.rudder_rad).abs();
            pairs.push(d + gap(r) + controls);
        }
        assert!(!pairs.is_empty());
        pairs
    };
    let mut sym = Aircraft::paper_fighter();
    for (i, j) in [(0, 1), (1, 0), (1, 2), (2, 1)] {
        sym.mass.inertia_kgm2[(i, j)] = 0.0;
    }
    for d in spectra(&sym) {
        assert!(d < 1e-9, "mirror spectra differ by {d}");
    }
    let asym = spectra(&Aircraft::paper_fighter());
    assert!(asym.iter().any(|&d| d > 1e-6), "{asym:?}");
}

/// Flying the nonlinear EOM from slightly perturbed trims: perturbations of stable trims decay;
/// for unstable ones the measured growth rate matches the largest real part.
#[test]
fn perturbations_decay_or_grow_at_the_predicted_rate() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut st = StabilityAnalyzer::new(&ac);
    let mut rng = Rng::new(17);
    let (mut stable, mut unstable) = (0, 0);
    while stable < 3 || unstable < 5 {
        let a = random_angles(&mut rng);
        for r in s
            .solve(a[0], a[1], a[2], a[3])
            .roots
            .iter()
            .filter(|r| r.is_real() && r.speed_ratio > 0.3)
        {
            let stab = st.analyze(r).unwrap();
            let lam = stab.max_real_part;
            let x0 = r.state();
            let u = r.controls();
            let mut x = x0;
            let eps = 1e-7;
            x.v_mps += Vector3::new(0.3, -0.5, 0.4) * eps * x0.v_mps.norm();
            x.omega_radps += Vector3::new(-0.2, 0.4, 0.1) * eps;
            let dist = |x: &State| {
                ((x.v_mps - x0.v_mps).norm() / x0.v_mps.norm())
                    .max((x.omega_radps - x0.omega_radps).norm())
                    .max((x.e3 - x0.e3).norm())
            };
            if stab.stable && stable < 3 {
                let slowest = lam.abs().max(0.05);
                let t_end = (3.0 / slowest).min(120.0);
                let dt = 0.004;
                let d0 = dist(&x);
                for _ in 0..(t_end / dt) as usize {
                    x = rk4_step(&ac, &x, &u, None, dt).unwrap();
                }
                assert!(
                    dist(&x) < 0.5 * d0,
                    "stable trim: {} → {} in {t_end} s",
                    d0,
                    dist(&x)
                );
                stable += 1;
            } else if lam > 0.05
                && lam < 5.0
                && stab.eigenvalues[0][1] == 0.0
                && stab.eigenvalues[1][0] < 0.5 * lam
                && unstable < 5
            {
                // A real dominant eigenvalue well separated from the next: log |δ| grows at λ.
                let dt = 0.002;
                let (t1, t2) = (4.0 / lam, 10.0 / lam);
                let (mut t, mut d1) = (0.0, 0.0);
                while t < t2 {
                    x = rk4_step(&ac, &x, &u, None, dt).unwrap();
                    t += dt;
                    if d1 == 0.0 && t >= t1 {
                        d1 = dist(&x);
                    }
                }
                let rate = (dist(&x) / d1).ln() / (t - t1);
                assert!(
                    (rate - lam).abs() <= 0.05 * lam,
                    "growth {rate} vs largest real part {lam}"
                );
                unstable += 1;
            }
        }
    }
}
