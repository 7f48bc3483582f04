//! Subsonic solve throughput on the paper fighter, one core: isolated points (each pays the
//! (α, β) set-up: coefficients, G's SVD in faer) and a sweep that reuses the (α, β) part over
//! a (θ, φ) grid; then the same sweep on the F-16 (four control cells, engine momentum: the
//! conic pair, 16 candidates per point). Also counts heap allocations in the steady state.
//!
//! `cargo bench -p trim-solver --bench subsonic`
mod common;

use std::time::Instant;

use trim_solver::model::Aircraft;
use trim_solver::subsonic::SubsonicSolver;

#[global_allocator]
static GLOBAL: common::Counting = common::Counting;

fn main() {
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut sink = 0.0;
    // Isolated points.
    let n_iso = 200_000;
    let a0 = common::allocations();
    let t = Instant::now();
    for i in 0..n_iso {
        let f = i as f64 / n_iso as f64;
        let sol = s.solve(0.3 - 0.2 * f, 0.2 + f, 0.3 * f, 0.1 - 0.05 * f);
        sink += sol.roots[0].speed_ratio_sq;
    }
    let iso = t.elapsed().as_secs_f64();
    let iso_allocs = common::allocations() - a0;
    // Sweep: 100 (α, β) × 100×100 (θ, φ).
    let (na, nt) = (100, 100);
    let a0 = common::allocations();
    let t = Instant::now();
    let mut real = 0usize;
    for ia in 0..na {
        let af = s.prepare(0.3 * ia as f64 / na as f64, 0.1);
        for it in 0..nt {
            for ip in 0..nt {
                let sol = s.solve_at(
                    &af,
                    -1.2 + 2.4 * it as f64 / nt as f64,
                    -3.0 + 6.0 * ip as f64 / nt as f64,
                );
                real += sol.real_count();
            }
        }
    }
    let sweep = t.elapsed().as_secs_f64();
    let sweep_allocs = common::allocations() - a0;
    let n_sweep = na * nt * nt;
    println!("subsonic solve, paper-fighter, one core (every real root checked on the full EOM)");
    println!("| case | points | time per point | points/s | heap allocations |");
    println!("|---|---:|---:|---:|---:|");
    println!(
        "| isolated (θ, φ, α, β) | {n_iso} | {:.3} µs | {:.0} | {iso_allocs} |",
        iso / n_iso as f64 * 1e6,
        n_iso as f64 / iso
    );
    println!(
        "| sweep, (α, β) part reused | {n_sweep} | {:.3} µs | {:.0} | {sweep_allocs} |",
        sweep / n_sweep as f64 * 1e6,
        n_sweep as f64 / sweep
    );
    println!("({real} real trims in the sweep; checksum {sink:.3})");
    f16_sweep();
}

/// The F-16 sweep: 50 (α, β) × 60×60 (θ, φ), every cell's airflow prepared once per (α, β).
fn f16_sweep() {
    let ac = Aircraft::stevens_lewis_f16()
        .with_cg(nalgebra::Vector3::new(0.1725168, 0.0, 0.0))
        .unwrap();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let n = ac.cell_count() * s.roots_per_cell();
    let mut afs = Vec::new();
    let mut roots =
        vec![
            trim_solver::Root::undefined(trim_solver::RootStatus::InvalidInput, 0.0, 0.0, 0.0, 0.0);
            n
        ];
    let (na, nt) = (50, 60);
    let mut real = 0usize;
    // One (α, β) first so that the buffers have their size before allocations are counted.
    s.prepare_all(0.0, 0.0, &mut afs);
    let a0 = common::allocations();
    let t = Instant::now();
    for ia in 0..na {
        s.prepare_all(-0.1 + 0.8 * ia as f64 / na as f64, 0.02, &mut afs);
        for it in 0..nt {
            for ip in 0..nt {
                let (theta, phi) = (
                    -0.6 + 1.2 * it as f64 / nt as f64,
                    -1.5 + 3.0 * ip as f64 / nt as f64,
                );
                s.solve_all_at(&afs, theta, phi, &mut roots);
                real += roots.iter().filter(|r| r.is_real()).count();
            }
        }
    }
    let el = t.elapsed().as_secs_f64();
    let allocs = common::allocations() - a0;
    let pts = na * nt * nt;
    println!();
    println!("subsonic solve, stevens-lewis-f16 (4 cells × 4 candidates), one core");
    println!("| case | points | time per point | points/s | heap allocations |");
    println!("|---|---:|---:|---:|---:|");
    println!(
        "| sweep, (α, β) part reused | {pts} | {:.3} µs | {:.0} | {allocs} |",
        el / pts as f64 * 1e6,
        pts as f64 / el
    );
    println!("({real} real trims)");
}
