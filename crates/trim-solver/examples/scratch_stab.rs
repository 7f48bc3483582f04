use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
use trim_solver::model::Aircraft;
use trim_solver::stability::StabilityAnalyzer;
fn main() {
    let ac = Aircraft::stevens_lewis_f16()
        .with_cg(nalgebra::Vector3::new(0.1725168, 0.0, 0.0))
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
    let mut st = StabilityAnalyzer::new(&ac);
    for t in &sol.trims {
        let Ok(s) = st.analyze(&t.root) else { continue };
        println!(
            "alpha {:.5} phi {:.3} stable {} res {:e}",
            t.root.alpha_rad, t.root.phi_rad, s.stable, s.equilibrium_residual
        );
        for m in &s.modes {
            println!(
                "  {:<13} {:>10.5} {:>10.5}  zeta {:.3}  part {:?}",
                m.name.name(),
                m.eigenvalue[0],
                m.eigenvalue[1],
                m.damping_ratio,
                m.participation.map(|p| (p * 100.0).round() / 100.0)
            );
        }
    }
    let t0 = std::time::Instant::now();
    let r = sol.trims[1].root;
    for _ in 0..10000 {
        let _ = st.analyze(&r);
    }
    println!(
        "{:.2} us per analysis",
        t0.elapsed().as_secs_f64() / 10000.0 * 1e6
    );
}
