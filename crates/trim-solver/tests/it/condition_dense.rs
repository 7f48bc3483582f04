//! `solve condition` against a dense brute force of our own, on a grid of F-16 and paper
//! fighter conditions: the two find the same trims.
//!
//! The brute force shares nothing with the search but the Mach closed form: α sampled every
//! 0.05° (20× the old search's step) on every cell, each real root paired with the nearest
//! root of the next sample, every sign change of γ − G on a pair bisected on the Mach solve;
//! where the root count changes within a step, the fold is located by bisection on the count
//! and each side scanned toward it in halving steps (the roots separate like the square root
//! of the distance to a fold). It can itself miss two zeros of one branch within 0.05°; the
//! search has no step. The test asks for the same set of trims from both.
use nalgebra::Vector3;
use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
use trim_solver::mach::MachSolver;
use trim_solver::model::f16::cg_from_xcg;
use trim_solver::model::{airflow_direction, Aircraft};
use trim_solver::{Root, RootStatus};

fn gamma_of(r: &Root) -> f64 {
    let v = airflow_direction(r.alpha_rad, r.beta_rad);
    (-v.dot(&Vector3::from(r.e3))).clamp(-1.0, 1.0).asin()
}

fn affine(r: &Root) -> bool {
    matches!(r.status, RootStatus::Real | RootStatus::OutsideCell)
}

fn d2(a: &Root, b: &Root) -> f64 {
    (0..3).map(|k| (a.e3[k] - b.e3[k]).powi(2)).sum()
}

/// The brute force on one cell: the real affine roots at α.
struct Cell<'a, 'b> {
    mach: &'a mut MachSolver<'b>,
    c: &'a Condition,
    cell: usize,
}

impl Cell<'_, '_> {
    fn roots(&mut self, a: f64) -> Vec<Root> {
        let c = self.c;
        self.mach
            .solve_cell(c.airspeed_mps, a, c.beta_rad, c.turn_rate_radps, self.cell)
            .roots
            .into_iter()
            .filter(affine)
            .collect()
    }

    fn g(&self, r: &Root) -> f64 {
        gamma_of(r) - self.c.climb_angle_rad
    }

    /// Sign changes of γ − G between consecutive points of `xs` (one root count throughout),
    /// each root paired with the nearest root of the next point, bisected on the branch.
    fn steps(&mut self, xs: &[f64], found: &mut Vec<(u8, f64)>) {
        let mut prev = self.roots(xs[0]);
        for w in xs.windows(2) {
            let cur = self.roots(w[1]);
            for p in &prev {
                let Some(q) = cur.iter().min_by(|x, y| d2(x, p).total_cmp(&d2(y, p))) else {
                    continue;
                };
                if (self.g(p) < 0.0) == (self.g(q) < 0.0) {
                    continue;
                }
                let (mut lo, mut hi, mut rl) = (w[0], w[1], *p);
                let mut best = *q;
                for _ in 0..80 {
                    let m = 0.5 * (lo + hi);
                    if m == lo || m == hi {
                        break;
                    }
                    let Some(r) = self
                        .roots(m)
                        .into_iter()
                        .min_by(|x, y| d2(x, &rl).total_cmp(&d2(y, &rl)))
                    else {
                        break;
                    };
                    if (self.g(&r) < 0.0) == (self.g(p) < 0.0) {
                        lo = m;
                        rl = r;
                    } else {
                        hi = m;
                    }
                    best = r;
                }
                if best.status == RootStatus::Real && self.g(&best).abs() < 1e-8 {
                    found.push((self.cell as u8, best.alpha_rad));
                }
            }
            prev = cur;
        }
    }

    /// From `from` toward `to` in steps halving as they near `to` (roots separate like the
    /// square root of the distance to a fold there), ending 1e-13 from it.
    fn toward(&mut self, from: f64, to: f64, found: &mut Vec<(u8, f64)>) {
        let mut xs = vec![from];
        let mut d = (to - from) * 0.5;
        while d.abs() > 1e-13 {
            xs.push(to - d);
            d *= 0.5;
        }
        self.steps(&xs, found);
    }
}

/// The brute force's trims (status real) at `c`: (cell, α).
fn brute_force(ac: &Aircraft, c: &Condition, range: (f64, f64)) -> Vec<(u8, f64)> {
    let step = 0.05f64.to_radians();
    let n = ((range.1 - range.0) / step).ceil() as usize;
    let mut mach = MachSolver::new(ac);
    let mut found = Vec::new();
    for cell in 0..ac.cell_count() {
        let mut b = Cell {
            mach: &mut mach,
            c,
            cell,
        };
        let alpha = |i: usize| range.0 + (range.1 - range.0) * i as f64 / n as f64;
        for i in 1..=n {
            let (a0, a1) = (alpha(i - 1), alpha(i));
            let (n0, n1) = (b.roots(a0).len(), b.roots(a1).len());
            if n0 == n1 {
                b.steps(&[a0, a1], &mut found);
                continue;
            }
            // A fold in the step: located by bisection on the root count, each side then
            // scanned toward it.
            let (mut l, mut r) = (a0, a1);
            while r - l > 1e-13 {
                let m = 0.5 * (l + r);
                if b.roots(m).len() == n0 {
                    l = m;
                } else {
                    r = m;
                }
            }
            b.toward(a0, l, &mut found);
            b.toward(a1, r, &mut found);
        }
    }
    found.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
    found.dedup_by(|x, y| x.0 == y.0 && (x.1 - y.1).abs() < 1e-9);
    found
}

fn check_grid(ac: &Aircraft, grid: &[Condition]) -> (usize, usize) {
    let params = ConditionParams::for_model(ac);
    let results: Vec<(usize, usize)> = std::thread::scope(|s| {
        let chunks: Vec<_> = grid.chunks(grid.len().div_ceil(2)).collect();
        let handles: Vec<_> =
            chunks
                .into_iter()
                .map(|chunk| {
                    s.spawn(move || {
                        let (mut brute_total, mut ours_total) = (0, 0);
                        for c in chunk {
                            let brute = brute_force(ac, c, params.alpha_range_rad);
                            let sol = ConditionSolver::new(ac).solve(c, &params);
                            for t in &sol.trims {
                                assert_eq!(t.root.status, RootStatus::Real);
                                assert!(t.root.residual <= 1e-9, "{c:?}: {:?}", t.root);
                                assert!((t.climb_angle_rad - c.climb_angle_rad).abs() <= 1e-9);
                            }
                            for &(cell, a) in &brute {
                                assert!(
                                sol.trims.iter().any(|t| t.root.cell == cell
                                    && (t.root.alpha_rad - a).abs() < 1e-6),
                                "{c:?}: the brute force's trim (cell {cell}, α {a}) is missed; \
                                 ours: {:?}",
                                sol.trims
                                    .iter()
                                    .map(|t| (t.root.cell, t.root.alpha_rad))
                                    .collect::<Vec<_>>()
                            );
                            }
                            // And the other way: the two sets are equal.
                            for t in &sol.trims {
                                assert!(
                                    brute.iter().any(|&(cell, a)| {
                                        t.root.cell == cell && (t.root.alpha_rad - a).abs() < 1e-6
                                    }),
                                    "only the search: {c:?} cell {} α {:.6} φ {:.4} θ {:.4}",
                                    t.root.cell,
                                    t.root.alpha_rad,
                                    t.root.phi_rad,
                                    t.root.theta_rad
                                );
                            }
                            assert_eq!(sol.unresolved_rad, 0.0, "{c:?}");
                            brute_total += brute.len();
                            ours_total += sol.trims.len();
                        }
                        (brute_total, ours_total)
                    })
                })
                .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    results
        .into_iter()
        .fold((0, 0), |(a, b), (x, y)| (a + x, b + y))
}

/// The F-16 at xcg 0.30 over airspeed, climb angle and turn rate: the grid the misses
/// were found on, made denser.
#[test]
fn f16_condition_grid_matches_a_dense_brute_force() {
    let ac = Aircraft::stevens_lewis_f16()
        .with_cg(Vector3::new(cg_from_xcg(0.30), 0.0, 0.0))
        .unwrap();
    let mut grid = Vec::new();
    for v in [50.0, 100.0, 150.0, 200.0, 250.0] {
        for g in [-0.3, 0.0, 0.1, 0.3] {
            for w in [-0.3, 0.0, 0.2] {
                grid.push(Condition {
                    airspeed_mps: v,
                    climb_angle_rad: g,
                    turn_rate_radps: w,
                    beta_rad: 0.0,
                });
            }
        }
    }
    let (brute, ours) = check_grid(&ac, &grid);
    eprintln!(
        "F-16, {} conditions: brute force {brute} trims, search {ours}",
        grid.len()
    );
    assert!(brute >= 60, "the grid should hold trims ({brute})");
}

/// The paper's fighter (analytic coefficients, one cell), including descending turns.
#[test]
fn paper_fighter_condition_grid_matches_a_dense_brute_force() {
    let ac = Aircraft::paper_fighter();
    let mut grid = Vec::new();
    for v in [60.0, 90.0, 130.0, 200.0] {
        for g in [-0.4, 0.0, 0.2] {
            for w in [-0.2, 0.0, 0.1] {
                grid.push(Condition {
                    airspeed_mps: v,
                    climb_angle_rad: g,
                    turn_rate_radps: w,
                    beta_rad: 0.02,
                });
            }
        }
    }
    let (brute, ours) = check_grid(&ac, &grid);
    eprintln!(
        "paper fighter, {} conditions: brute force {brute} trims, search {ours}",
        grid.len()
    );
    assert!(brute >= 20, "the grid should hold trims ({brute})");
}

/// The example: at 200 m/s and ψ̇ = 0.2 rad/s (xcg 0.30) there are two trims, the
/// second in cell 2 at α ≈ −0.1347, φ ≈ −1.8095 (the old 1° search reported one).
#[test]
fn the_missed_turn_trim_is_found() {
    let ac = Aircraft::stevens_lewis_f16()
        .with_cg(Vector3::new(0.1725168, 0.0, 0.0))
        .unwrap();
    let c = Condition {
        airspeed_mps: 200.0,
        climb_angle_rad: 0.0,
        turn_rate_radps: 0.2,
        beta_rad: 0.0,
    };
    let sol = ConditionSolver::new(&ac).solve(&c, &ConditionParams::for_model(&ac));
    assert_eq!(sol.trims.len(), 2, "{:?}", sol.trims);
    let t = sol
        .trims
        .iter()
        .find(|t| t.root.cell == 2)
        .expect("the cell-2 trim");
    assert!((t.root.alpha_rad + 0.1347).abs() < 5e-5, "{:?}", t.root);
    assert!((t.root.phi_rad + 1.8095).abs() < 5e-5, "{:?}", t.root);
}
