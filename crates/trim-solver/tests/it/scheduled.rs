//! Cells over two deflections and an axis read through a Mach schedule
//! (docs/model-format.md, "Control schedules"): the book F-16 with a roll moment that
//! saturates in x = δa·g(M) (g from 1 at Mach 0 to 0.5 at Mach 1) below Mach 0.5 and is
//! linear above Mach 0.6. Its 12 cells (4 elevator × 3 aileron) solved one run at a time
//! against each cell solved on its own, and the trims against a numerical multi-start on the
//! full model.

use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};
use trim_solver::mach::MachSolver;
use trim_solver::model::{parse_model, Aircraft, STEVENS_LEWIS_F16_TOML};
use trim_solver::RootStatus;

/// ΔCl = −0.05·sat(x) with x = δa·g(M) saturating at ±0.001 below Mach 0.5, −0.05·x above
/// Mach 0.6 (so the aileron's three cells are one run there).
fn scheduled_f16() -> Aircraft {
    let flap = "[tables.FLAPR]\naxes = [\"mach\", \"aileron\"]\n\
        values = [[-0.001, -0.001, 0.001, 0.001], [-0.001, -0.001, 0.001, 0.001], \
        [-0.4, -0.001, 0.001, 0.4], [-0.4, -0.001, 0.001, 0.4]]\n\n";
    let text = STEVENS_LEWIS_F16_TOML
        .replace(
            "elevator_rad = [",
            "mach = [0.0, 0.5, 0.6, 1.0]\naileron_rad = [-0.4, -0.001, 0.001, 0.4]\n\
             schedules = { aileron_rad = { mach = [0.0, 1.0], gain = [1.0, 0.5] } }\n\
             elevator_rad = [",
        )
        .replace("[tables.CX]\n", &format!("{flap}[tables.CX]\n"))
        .replace(
            "ct0 = [{ table = \"CL\", odd_in_beta = true },",
            "ct0 = [[{ table = \"CL\", odd_in_beta = true }, { table = \"FLAPR\", scale = -0.05 }],",
        );
    let ac = parse_model(&text, "scheduled-f16").unwrap();
    assert_eq!(ac.cell_controls(), vec![1, 2]);
    assert_eq!(ac.cell_count(), 12);
    ac
}

/// Below Mach 0.5 the aileron bends and every cell is its own run; above 0.6 the aileron's
/// three segments are one run, so four cells are solved.
#[test]
fn cells_merge_where_the_schedule_s_table_is_affine() {
    let ac = scheduled_f16();
    assert_eq!(ac.cell_runs(0.3).canonical().count(), 12);
    assert_eq!(ac.cell_runs(0.8).canonical().count(), 4);
    // The bend at x = ±0.001 is at δa = ±0.001 / g(M).
    for (m, g) in [(0.2, 0.9), (0.4, 0.8)] {
        let (lo, hi) = ac.cell_ranges(1, m)[0];
        assert!((lo + 0.001 / g).abs() < 1e-15 && (hi - 0.001 / g).abs() < 1e-15);
    }
}

/// Every cell's roots from `solve_cells` (a run's cells take its canonical cell's roots) are
/// those of the cell solved on its own: the same statuses, the same trims.
#[test]
fn a_run_s_cells_have_the_roots_of_their_own_solves() {
    let ac = scheduled_f16();
    let mut s = MachSolver::new(&ac);
    let mut lone = MachSolver::new(&ac);
    let mut x = 0.377_f64;
    let mut next = || {
        x = (x * 9301.0 + 49297.0) % 233280.0;
        x / 233280.0
    };
    let mut merged_real = 0;
    for _ in 0..300 {
        let (v, a, b, w) = (
            60.0 + 300.0 * next(),
            -0.1 + 0.6 * next(),
            -0.1 + 0.2 * next(),
            -0.3 + 0.6 * next(),
        );
        let runs = ac.cell_runs(ac.mach(v));
        let all = s.solve_cells(v, a, b, w).to_vec();
        for (k, got) in all.iter().enumerate() {
            let own = lone.solve_cell(v, a, b, w, k);
            for (p, q) in got.roots.iter().zip(&own.roots) {
                assert_eq!(p.status, q.status, "v {v} α {a} cell {k}");
                assert_eq!(p.cell as usize, k);
                if p.status == RootStatus::Real {
                    let d: f64 = (0..3).map(|i| (p.e3[i] - q.e3[i]).abs()).sum();
                    assert!(d < 1e-9, "v {v} α {a} cell {k}: {d}");
                    if !runs.is_canonical(k) {
                        merged_real += 1;
                    }
                }
            }
        }
    }
    assert!(
        merged_real >= 10,
        "{merged_real} real roots of merged cells"
    );
}

fn conditions() -> Vec<Condition> {
    // Mach 0.44 (the aileron bends) and 0.68 (it does not), level and turning.
    [
        (150.0, 0.0),
        (150.0, 0.15),
        (150.0, -0.2),
        (230.0, 0.0),
        (230.0, 0.1),
    ]
    .into_iter()
    .map(|(v, w)| Condition {
        airspeed_mps: v,
        climb_angle_rad: 0.0,
        turn_rate_radps: w,
        beta_rad: 0.0,
    })
    .collect()
}

/// Every trim holds on the full EOM, the turns' trims lie beyond the bend, and a
/// Levenberg–Marquardt multi-start on the full model finds no trim `solve condition` lacks.
#[test]
fn trims_hold_and_the_multistart_finds_no_other() {
    let ac = scheduled_f16();
    let (mut found, mut beyond) = (0, 0);
    for c in conditions() {
        let params = ConditionParams::for_model(&ac);
        let exact = ConditionSolver::new(&ac).solve(&c, &params);
        assert!(!exact.trims.is_empty(), "{c:?}");
        for t in &exact.trims {
            let r = &t.root;
            let worst = crate::common::full_eom_residual(&ac, r);
            assert!(worst < 1e-9, "{c:?}: α {} residual {worst:e}", r.alpha_rad);
            let g = 1.0 - 0.5 * ac.mach(c.airspeed_mps);
            if (r.aileron_rad * g).abs() > 0.001 {
                beyond += 1;
            }
        }
        found += crate::common::multistart_trims_among(&ac, &c, &params, &exact);
    }
    assert!(found >= 5, "{found}");
    assert!(beyond >= 2, "{beyond} trims beyond the bend");
}
