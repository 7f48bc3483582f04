//! Fly the full 6-DOF from returned trims with the controls held: v, ω and e3 stay constant
//! to integrator accuracy, over a time short against the trim's divergence rate.
use trim_solver::eom::{f_dyn, rk4_step, State};
use trim_solver::model::Aircraft;
use trim_solver::numeric::Rng;
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Root;

use crate::common::random_angles;

/// Largest real part of the eigenvalues of the linearised dynamics (v, ω, e3) at a trim, by
/// central differences and faer's eigenvalue solve.
fn divergence_rate(ac: &Aircraft, r: &Root) -> f64 {
    let x0 = r.state();
    let u = r.controls();
    let pack = |s: &State| {
        [
            s.v_mps.x,
            s.v_mps.y,
            s.v_mps.z,
            s.omega_radps.x,
            s.omega_radps.y,
            s.omega_radps.z,
            s.e3.x,
            s.e3.y,
            s.e3.z,
        ]
    };
    let unpack = |x: &[f64; 9]| State {
        v_mps: [x[0], x[1], x[2]].into(),
        omega_radps: [x[3], x[4], x[5]].into(),
        e3: [x[6], x[7], x[8]].into(),
    };
    let deriv = |x: &[f64; 9]| {
        let s = unpack(x);
        let a = f_dyn(ac, &s, &u, Some((r.alpha_rad, r.beta_rad))).unwrap();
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
    };
    let base = pack(&x0);
    let mut jac = faer::Mat::<f64>::zeros(9, 9);
    for k in 0..9 {
        let h = 1e-6 * (1.0 + base[k].abs());
        let (mut xp, mut xm) = (base, base);
        xp[k] += h;
        xm[k] -= h;
        let (fp, fm) = (deriv(&xp), deriv(&xm));
        for i in 0..9 {
            jac[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let ev = jac.eigenvalues().unwrap();
    ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn trims_stay_trimmed_under_time_integration() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut rng = Rng::new(99);
    let mut flown = 0;
    let mut stable = 0;
    // The Fig. 1 slice first, then random points.
    let mut points: Vec<[f64; 4]> = (1..=6).map(|i| [0.3, 0.2, 0.05 * i as f64, 0.1]).collect();
    points.extend((0..40).map(|_| random_angles(&mut rng)));
    for angles in points {
        for r in s
            .solve(angles[0], angles[1], angles[2], angles[3])
            .roots
            .iter()
            .filter(|r| r.is_real() && r.speed_ratio > 0.05)
        {
            let lambda = divergence_rate(&ac, r);
            // Integrate for 5 s, or for a time over which rounding errors grow by at most e⁸.
            let t_end = if lambda > 0.0 {
                (8.0 / lambda).min(5.0)
            } else {
                5.0
            };
            if lambda <= 0.0 {
                stable += 1;
            }
            let x0 = r.state();
            let dt = (t_end / 2000.0).min(0.002);
            let steps = (t_end / dt).ceil() as usize;
            let mut x = x0;
            let u = r.controls();
            let mut worst: f64 = 0.0;
            for _ in 0..steps {
                x = rk4_step(&ac, &x, &u, Some((r.alpha_rad, r.beta_rad)), dt).unwrap();
                let dv = (x.v_mps - x0.v_mps).norm() / x0.v_mps.norm();
                let dw = (x.omega_radps - x0.omega_radps).norm() / (x0.omega_radps.norm() + 1e-3);
                let de = (x.e3 - x0.e3).norm();
                worst = worst.max(dv).max(dw).max(de);
            }
            assert!(
                worst < 1e-7,
                "{angles:?} V/vc={} W={}: drift {worst} over {t_end} s (divergence rate {lambda})",
                r.speed_ratio,
                r.turn_rate_ratio
            );
            flown += 1;
        }
    }
    assert!(flown >= 30, "flew only {flown} trims");
    assert!(stable >= 1, "no stable trim among those flown");
}
