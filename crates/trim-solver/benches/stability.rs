//! Stability evaluation per trim, one core: the exact Jacobian of the reduced dynamics, its
//! eigenvalues and vectors, participation factors and mode names; one trim at a time, and two
//! at a time as a sweep evaluates them (`StabilityAnalyzer::analyze_pair_into`).
//! `cargo bench -p trim-solver --bench stability`
use std::time::Instant;

use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;
use trim_solver::stability::{Stability, StabilityAnalyzer};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Root;

fn run(name: &str, ac: &Aircraft, trims: &[Root]) {
    let mut st = StabilityAnalyzer::new(ac);
    let reps = (200_000 / trims.len().max(1)).max(1);
    let n = reps * trims.len();
    let report = |how: &str, secs: f64, stable: usize| {
        println!(
            "stability, {name}, one core, {how}: {n} evaluations of {} trims in {secs:.2} s: {:.2} µs per trim ({} stable)",
            trims.len(),
            secs / n as f64 * 1e6,
            stable / reps
        )
    };
    // One by one, a fresh result each (the figure of earlier rounds).
    let mut stable = 0;
    let t = Instant::now();
    for _ in 0..reps {
        for r in trims {
            stable += st.analyze(r).map_or(0, |s| s.stable as usize);
        }
    }
    report("one by one", t.elapsed().as_secs_f64(), stable);
    // Two by two into reused results, as a sweep evaluates its trims.
    let (mut a, mut b) = (Stability::default(), Stability::default());
    let mut stable = 0;
    let t = Instant::now();
    for _ in 0..reps {
        for w in trims.chunks(2) {
            if let [x, y] = w {
                let [ra, rb] = st.analyze_pair_into([x, y], [&mut a, &mut b]);
                stable += (ra.is_ok() && a.stable) as usize + (rb.is_ok() && b.stable) as usize;
            } else if st.analyze_into(&w[0], &mut a).is_ok() {
                stable += a.stable as usize;
            }
        }
    }
    report("two by two", t.elapsed().as_secs_f64(), stable);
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
