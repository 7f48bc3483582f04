//! The closed form against the numerical multi-start (Levenberg–Marquardt on the six trim
//! equations, as iterative trimmers do) on grids of the paper fighter and the F-16, side by
//! side.
//! `cargo bench -p trim-solver --bench compare` prints Markdown tables for the README.
use std::time::Instant;

use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;
use trim_solver::numeric::{multistart_mach, multistart_subsonic, MultiStart, NumericParams};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Root;

struct Row {
    name: String,
    secs: f64,
    found: usize,
    recalled: usize,
    spurious: usize,
    failed_starts: usize,
    starts: usize,
}

fn print(title: &str, points: usize, closed_total: usize, rows: &[Row]) {
    println!("\n{title}: {points} grid points, {closed_total} real trims from the closed form\n");
    println!("| method | time per point | trims found per point | recall of closed-form trims | spurious | starts not converged |");
    println!("|---|---:|---:|---:|---:|---:|");
    for r in rows {
        let failed = if r.starts == 0 {
            "-".to_string()
        } else {
            format!("{:.1} %", 100.0 * r.failed_starts as f64 / r.starts as f64)
        };
        println!(
            "| {} | {:.1} µs | {:.3} | {:.1} % | {} | {} |",
            r.name,
            r.secs / points as f64 * 1e6,
            r.found as f64 / points as f64,
            100.0 * r.recalled as f64 / closed_total.max(1) as f64,
            r.spurious,
            failed
        );
    }
}

fn same_subsonic(a: &Root, b: &Root) -> bool {
    (a.speed_ratio - b.speed_ratio).abs() <= 1e-6 * (1.0 + a.speed_ratio)
        && (a.turn_rate_ratio - b.turn_rate_ratio).abs() <= 1e-6 * (1.0 + a.turn_rate_ratio.abs())
}

fn same_e3(a: &Root, b: &Root) -> bool {
    (0..3).all(|k| (a.e3[k] - b.e3[k]).abs() <= 1e-6)
}

fn score(
    name: String,
    secs: f64,
    closed: &[Vec<Root>],
    numeric: &[MultiStart],
    starts: usize,
    same: fn(&Root, &Root) -> bool,
) -> Row {
    let mut row = Row {
        name,
        secs,
        found: 0,
        recalled: 0,
        spurious: 0,
        failed_starts: 0,
        starts: starts * closed.len(),
    };
    for (c, n) in closed.iter().zip(numeric) {
        row.found += n.trims.len();
        row.failed_starts += n.failed;
        row.recalled += c
            .iter()
            .filter(|r| n.trims.iter().any(|t| same(r, t)))
            .count();
        row.spurious += n
            .trims
            .iter()
            .filter(|t| !c.iter().any(|r| same(r, t)))
            .count();
    }
    row
}

fn main() {
    let p = NumericParams::default();
    // Subsonic grid: α 0…0.3 (6) × β {0, 0.1} × θ −0.3…0.6 (5) × φ −0.4…0.8 (4) = 240 points.
    let ac = Aircraft::paper_fighter();
    let mut grid = Vec::new();
    for ia in 0..6 {
        for b in [0.0, 0.1] {
            for it in 0..5 {
                for ip in 0..4 {
                    grid.push([
                        -0.3 + 0.225 * it as f64,
                        -0.4 + 0.4 * ip as f64,
                        0.06 * ia as f64,
                        b,
                    ]);
                }
            }
        }
    }
    let mut s = SubsonicSolver::new(&ac).unwrap();
    compare(
        "Subsonic, paper-fighter, (θ, φ, α, β) grid",
        &grid,
        2000,
        |g| s.solve(g[0], g[1], g[2], g[3]).roots.to_vec(),
        |i, g, starts| multistart_subsonic(&ac, *g, starts, i as u64, &p),
        same_subsonic,
    );

    // Mach grid: paper-transonic, spin region and the Section IX high-speed region.
    let ac = Aircraft::paper_transonic();
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let mut grid = Vec::new();
    for v in [0.001, 0.5, 1.5, 3.0] {
        for a in [0.0, 0.4, 0.9, 1.4] {
            for w in [-5.0, -0.2, 5.0, 40.0] {
                grid.push([v * vc, a, 0.0, w * g / vc]);
            }
        }
    }
    let mut m = MachSolver::new(&ac);
    compare(
        "Mach, paper-transonic, (‖v‖, α, β, ψ̇) grid",
        &grid,
        50,
        |q| m.solve(q[0], q[1], q[2], q[3]).roots.to_vec(),
        |i, q, starts| multistart_mach(&ac, q[0], q[1], q[2], q[3], starts, i as u64, &p),
        same_e3,
    );

    // Mach grid on the Stevens & Lewis F-16 (four elevator cells, engine momentum, xcg 0.30):
    // 60–250 m/s, α −5…40°, level to turning. The closed form's trims: every cell's real roots.
    let f16 = Aircraft::stevens_lewis_f16()
        .with_cg(nalgebra::Vector3::new(0.1725168, 0.0, 0.0))
        .expect("a valid CG");
    let mut grid = Vec::new();
    for v in [60.0, 120.0, 180.0, 250.0] {
        for a in [-5.0f64, 5.0, 15.0, 30.0, 40.0] {
            for w in [-0.3, 0.0, 0.1, 0.3] {
                grid.push([v, a.to_radians(), 0.0, w]);
            }
        }
    }
    let mut m = MachSolver::new(&f16);
    compare(
        "Mach, stevens-lewis-f16, (‖v‖, α, β, ψ̇) grid",
        &grid,
        50,
        |q| {
            m.solve_cells(q[0], q[1], q[2], q[3])
                .iter()
                .flat_map(|c| c.roots)
                .collect()
        },
        |i, q, starts| multistart_mach(&f16, q[0], q[1], q[2], q[3], starts, i as u64, &p),
        same_e3,
    );
}

/// Times the closed form (`reps` passes over the grid) and the multi-start with 1, 10 and 100
/// starts on the same grid, and prints the table.
fn compare<G>(
    title: &str,
    grid: &[G],
    reps: usize,
    mut closed_form: impl FnMut(&G) -> Vec<Root>,
    numeric: impl Fn(usize, &G, usize) -> MultiStart,
    same: fn(&Root, &Root) -> bool,
) {
    let t = Instant::now();
    let mut closed = Vec::new();
    for rep in 0..reps {
        for g in grid {
            let roots = closed_form(g);
            if rep == 0 {
                closed.push(
                    roots
                        .into_iter()
                        .filter(|r| r.is_real())
                        .collect::<Vec<_>>(),
                );
            }
        }
    }
    let closed_secs = t.elapsed().as_secs_f64() / reps as f64;
    let total: usize = closed.iter().map(Vec::len).sum();
    let mut rows = vec![Row {
        name: "closed form".into(),
        secs: closed_secs,
        found: total,
        recalled: total,
        spurious: 0,
        failed_starts: 0,
        starts: 0,
    }];
    for starts in [1usize, 10, 100] {
        let t = Instant::now();
        let ms: Vec<MultiStart> = grid
            .iter()
            .enumerate()
            .map(|(i, g)| numeric(i, g, starts))
            .collect();
        let name = format!(
            "numeric, {starts} start{}",
            if starts == 1 { "" } else { "s" }
        );
        rows.push(score(
            name,
            t.elapsed().as_secs_f64(),
            &closed,
            &ms,
            starts,
            same,
        ));
    }
    print(title, grid.len(), total, &rows);
}
