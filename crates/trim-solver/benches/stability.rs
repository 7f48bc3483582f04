//! Stability evaluation per trim, one core: the exact Jacobian of the reduced dynamics, its
//! eigenvalues and vectors, participation factors and mode names.
//! `cargo bench -p trim-solver --bench stability`
use std::time::Instant;

use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;
use trim_solver::stability::StabilityAnalyzer;
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Root;

fn run(name: &str, ac: &Aircraft, trims: &[Root]) {
    let mut st = StabilityAnalyzer::new(ac);
    let reps = (200_000 / trims.len().max(1)).max(1);
    let mut stable = 0;
    let t = Instant::now();
    for _ in 0..reps {
        for r in trims {
            stable += st.analyze(r).map_or(0, |s| s.stable as usize);
        }
    }
    let n = reps * trims.len();
    let secs = t.elapsed().as_secs_f64();
    println!(
        "stability, {name}, one core: {n} evaluations of {} trims in {secs:.2} s: {:.2} µs per trim ({} stable)",
        trims.len(),
        secs / n as f64 * 1e6,
        stable / reps
    );
}

fn main() {
    // The paper fighter's trims on a subsonic grid.
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).expect("Mach-independent");
    let mut trims = Vec::new();
    for ia in 0..10 {
        for it in 0..10 {
            for ip in 0..10 {
                let sol = s.solve(
                    -0.3 + 0.09 * it as f64,
                    -0.4 + 0.12 * ip as f64,
                    0.03 * ia as f64,
                    0.05,
                );
                trims.extend(
                    sol.roots
                        .iter()
                        .copied()
                        .filter(|r| r.is_real() && r.airspeed_mps > 1.0),
                );
            }
        }
    }
    run("paper-fighter", &ac, &trims);
    // The F-16's trims (four cells, tables, engine) over speed, α and turn rate.
    let f16 = Aircraft::stevens_lewis_f16();
    let mut m = MachSolver::new(&f16);
    let mut trims = Vec::new();
    for iv in 0..8 {
        for ia in 0..10 {
            for iw in 0..5 {
                let cells = m.solve_cells(
                    60.0 + 25.0 * iv as f64,
                    (-4.0 + 4.5 * ia as f64).to_radians(),
                    0.0,
                    -0.3 + 0.15 * iw as f64,
                );
                trims.extend(cells.iter().flat_map(|c| c.roots).filter(Root::is_real));
            }
        }
    }
    run("stevens-lewis-f16", &f16, &trims);
}
