//! Mach solve throughput, one core: all eight roots per point (per control cell on the F-16),
//! each polished and every real one checked on the full EOM. Also counts heap allocations.
//! `cargo bench -p trim-solver --bench mach`
mod common;

use std::time::Instant;

use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;

#[global_allocator]
static GLOBAL: common::Counting = common::Counting;

fn main() {
    let ac = Aircraft::paper_transonic();
    let mut s = MachSolver::new(&ac);
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let n = 50_000;
    let mut real = 0;
    let a0 = common::allocations();
    let t = Instant::now();
    for i in 0..n {
        let f = i as f64 / n as f64;
        let sol = s.solve(
            (0.5 + 3.5 * f) * vc,
            -0.1 + 1.4 * f,
            0.005,
            (-3.0 + 6.0 * ((i * 7919) % n) as f64 / n as f64) * g / vc,
        );
        real += sol.real_count();
    }
    let secs = t.elapsed().as_secs_f64();
    let allocs = common::allocations() - a0;
    println!("mach solve, paper-transonic, one core: {n} points in {secs:.2} s: {:.1} µs per point, {:.0} points/s ({real} real trims), {allocs} heap allocations", secs / n as f64 * 1e6, n as f64 / secs);

    // The F-16: four elevator cells (32 roots per point), tables, CG transfer, engine momentum;
    // 60–250 m/s, α −5…40°, ψ̇ ±0.3 rad/s.
    let f16 = Aircraft::stevens_lewis_f16();
    let mut s = MachSolver::new(&f16);
    let n = 20_000;
    let mut real = 0;
    let _ = s.solve_cells(100.0, 0.1, 0.0, 0.1);
    let a0 = common::allocations();
    let t = Instant::now();
    for i in 0..n {
        let f = i as f64 / n as f64;
        let cells = s.solve_cells(
            60.0 + 190.0 * f,
            (-5.0 + 45.0 * ((i * 104_729) % n) as f64 / n as f64).to_radians(),
            0.0,
            -0.3 + 0.6 * ((i * 7919) % n) as f64 / n as f64,
        );
        real += cells.iter().map(|c| c.real_count()).sum::<usize>();
    }
    let secs = t.elapsed().as_secs_f64();
    let allocs = common::allocations() - a0;
    println!("mach solve, stevens-lewis-f16 (4 cells), one core: {n} points in {secs:.2} s: {:.1} µs per point, {:.0} points/s ({real} real trims), {allocs} heap allocations", secs / n as f64 * 1e6, n as f64 / secs);
}
