//! The closed form against an independent numerical solve of the six trim equations
//! (Levenberg–Marquardt on f_dyn from many starts): the numerical solve never finds a real
//! trim the closed form missed, and every closed-form trim is confirmed on f_dyn.
use trim_solver::model::Aircraft;
use trim_solver::numeric::{multistart_subsonic, NumericParams, Rng};
use trim_solver::subsonic::SubsonicSolver;

use crate::common::random_angles;

#[test]
fn numeric_multistart_finds_nothing_the_closed_form_missed() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut rng = Rng::new(2026);
    let p = NumericParams::default();
    let (mut numeric_found, mut closed_real, mut recalled) = (0, 0, 0);
    for point in 0..150 {
        let angles = random_angles(&mut rng);
        let sol = s.solve(angles[0], angles[1], angles[2], angles[3]);
        let real: Vec<_> = sol.roots.iter().filter(|r| r.is_real()).collect();
        for r in &real {
            assert!(
                r.residual <= 1e-10,
                "{angles:?}: closed-form residual {}",
                r.residual
            );
        }
        closed_real += real.len();
        let ms = multistart_subsonic(&ac, angles, 24, point, &p);
        for t in &ms.trims {
            numeric_found += 1;
            let matched = real.iter().any(|r| {
                (r.speed_ratio - t.speed_ratio).abs() <= 1e-6 * (1.0 + r.speed_ratio)
                    && (r.turn_rate_ratio - t.turn_rate_ratio).abs()
                        <= 1e-6 * (1.0 + r.turn_rate_ratio.abs())
                    && (0..4).all(|k| (r.h[k] - t.h[k]).abs() <= 1e-6 * (1.0 + r.h[k].abs()))
            });
            assert!(
                matched,
                "{angles:?}: numeric trim V/vc={} W={} (residual {}) not among the closed form's {:?}",
                t.speed_ratio,
                t.turn_rate_ratio,
                t.residual,
                sol.roots.map(|r| (r.status, r.speed_ratio, r.turn_rate_ratio))
            );
        }
        recalled += real
            .iter()
            .filter(|r| {
                ms.trims
                    .iter()
                    .any(|t| (r.speed_ratio - t.speed_ratio).abs() <= 1e-6 * (1.0 + r.speed_ratio))
            })
            .count();
    }
    // The comparison has teeth only if the numerical solve finds most trims.
    println!("closed-form real trims {closed_real}, numeric distinct {numeric_found}, recalled {recalled}");
    assert!(closed_real > 100);
    assert!(
        recalled * 10 >= closed_real * 8,
        "numeric recall too low to mean anything: {recalled}/{closed_real}"
    );
}
