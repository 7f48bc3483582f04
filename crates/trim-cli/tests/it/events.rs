//! `/trim/events` against an independent fact: along every grid line, the static-fold events
//! are exactly where the determinant of the Jacobian (nalgebra's LU determinant of the 8×8
//! matrix, not the eigenvalues) changes sign between two neighbouring trims of a branch; and
//! the real-count events exactly where `/trim/points` says the count changes.
use std::collections::{BTreeMap, BTreeSet};

use trim_solver::stability::StabilityAnalyzer;
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Aircraft;

use crate::generate::{gen, messages, SMALL};

#[test]
fn events_are_where_the_determinant_and_the_count_change() {
    let dir = tempfile::tempdir().unwrap();
    let out = gen(dir.path(), SMALL, "e.mcap", &["-q", "--stability"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut points: BTreeMap<u64, ([f64; 4], u64)> = BTreeMap::new();
    let mut folds = BTreeSet::new();
    let mut counts = BTreeSet::new();
    let mut hopf = 0;
    for (topic, _, data) in messages(&dir.path().join("e.mcap")) {
        let v: serde_json::Value = serde_json::from_slice(&data).unwrap();
        let u = |k: &str| v[k].as_u64().unwrap();
        match topic.as_str() {
            "/trim/points" => {
                let f = |k: &str| v[k].as_f64().unwrap();
                points.insert(
                    u("grid_index"),
                    (
                        [f("alpha_rad"), f("beta_rad"), f("theta_rad"), f("phi_rad")],
                        u("real_count"),
                    ),
                );
            }
            "/trim/events" => match v["kind"].as_str().unwrap() {
                "static_fold" => {
                    folds.insert((u("grid_index_before"), u("grid_index_after"), u("branch")));
                    let (a, b, l) = (
                        v["value_before"].as_f64().unwrap(),
                        v["value_after"].as_f64().unwrap(),
                        v["location"].as_f64().unwrap(),
                    );
                    assert!(
                        l >= a.min(b) && l <= a.max(b),
                        "location {l} outside [{a}, {b}]"
                    );
                }
                "real_count_change" => {
                    counts.insert((u("grid_index_before"), u("grid_index_after")));
                }
                "hopf" => hopf += 1,
                k => panic!("unknown event kind {k}"),
            },
            _ => {}
        }
    }
    let ac = Aircraft::paper_fighter();
    let mut s = SubsonicSolver::new(&ac).unwrap();
    let mut st = StabilityAnalyzer::new(&ac);
    let n_last = 6; // φ, the fastest axis of SMALL
    let (mut expect_folds, mut expect_counts) = (BTreeSet::new(), BTreeSet::new());
    let mut prev: [Option<(u64, f64)>; 2] = [None, None];
    for (&gi, (p, real)) in &points {
        if gi % n_last == 0 {
            prev = [None, None];
        } else if points[&(gi - 1)].1 != *real {
            expect_counts.insert((gi - 1, gi));
        }
        let sol = s.solve(p[2], p[3], p[0], p[1]);
        for k in 0..2 {
            let r = &sol.roots[k];
            let det = r.is_real().then(|| st.analyze(r).ok()).flatten().map(|x| {
                nalgebra::SMatrix::<f64, 8, 8>::from_fn(|i, j| x.jacobian[i][j]).determinant()
            });
            if let (Some((g0, d0)), Some(d1)) = (prev[k], det) {
                if (d0 < 0.0) != (d1 < 0.0) {
                    expect_folds.insert((g0, gi, k as u64));
                }
            }
            prev[k] = det.map(|d| (gi, d));
        }
    }
    assert!(
        !expect_folds.is_empty(),
        "the sweep should cross a static fold"
    );
    assert_eq!(folds, expect_folds, "static folds vs sign changes of det J");
    assert_eq!(counts, expect_counts, "real-count events vs /trim/points");
    eprintln!(
        "{} static folds, {} real-count changes, {hopf} Hopf points",
        folds.len(),
        counts.len()
    );
}
