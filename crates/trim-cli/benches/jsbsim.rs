//! JSBSim aircraft: the import (ms per aircraft) and `solve condition` per point on the f16
//! and the 737 (α̇ and β̇ frozen; its induced drag quadratic in the elevator), level and in
//! a 30° banked turn, wall time with the cells on all cores and on one.
//! `cargo bench -p trim-cli --bench jsbsim` (the `jsbsim` wheel found through `python3`, or
//! `TRIM_MCAP_JSBSIM_ROOT=…/site-packages/jsbsim`).
use std::path::PathBuf;
use std::time::Instant;

use trim_solver::condition::{Condition, ConditionParams, ConditionSolver};

fn wheel() -> Option<PathBuf> {
    if let Some(r) = std::env::var_os("TRIM_MCAP_JSBSIM_ROOT") {
        return Some(PathBuf::from(r));
    }
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            "import jsbsim, os; print(os.path.dirname(jsbsim.__file__))",
        ])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

fn main() {
    let Some(root) = wheel() else {
        eprintln!("no jsbsim wheel (pip install jsbsim==1.3.3, or set TRIM_MCAP_JSBSIM_ROOT)");
        return;
    };
    let frozen: Vec<(String, f64)> = ["aero/alphadot-rad_sec", "aero/betadot-rad_sec"]
        .iter()
        .map(|k| (k.to_string(), 0.0))
        .collect();
    for (name, set) in [
        ("f16", vec![]),
        ("737", frozen.clone()),
        ("A320", frozen.clone()),
        ("f15", frozen.clone()),
        ("T38", frozen.clone()),
    ] {
        let path = root.join("aircraft").join(name).join(format!("{name}.xml"));
        let opts = trim_jsbsim::Options {
            altitude_m: 3048.0,
            set: set.into_iter().collect(),
            jsbsim_root: None,
        };
        let reps = 10;
        let t = Instant::now();
        let mut report = None;
        for _ in 0..reps {
            report = Some(trim_jsbsim::import(&path, &opts).map(|i| i.report));
        }
        let ms = t.elapsed().as_secs_f64() / reps as f64 * 1e3;
        match report.expect("ran") {
            Ok(r) => println!(
                "import {name}: {ms:.1} ms ({} functions, {} terms, {} tables; the 2 000-state comparison included)",
                r.functions.len(),
                r.terms,
                r.tables
            ),
            Err(e) => println!("import {name}: refused ({e})"),
        }
    }
    for (name, set) in [("f16", vec![]), ("737", frozen)] {
        let path = root.join("aircraft").join(name).join(format!("{name}.xml"));
        let opts = trim_jsbsim::Options {
            altitude_m: 3048.0,
            set: set.into_iter().collect(),
            jsbsim_root: None,
        };
        let ac = trim_jsbsim::import(&path, &opts)
            .expect("the aircraft imports")
            .aircraft;
        solve_per_point(name, &ac);
    }
}

/// `solve condition` at 100–250 m/s, 3 048 m, level and in a 30° banked turn, on all cores
/// and on one.
fn solve_per_point(name: &str, ac: &trim_solver::Aircraft) {
    let g = 9.80665;
    for v in [100.0, 150.0, 200.0, 250.0] {
        for (mode, w) in [
            ("level", 0.0),
            ("30° turn", g * 30f64.to_radians().tan() / v),
        ] {
            let c = Condition {
                airspeed_mps: v,
                climb_angle_rad: 0.0,
                turn_rate_radps: w,
                beta_rad: 0.0,
            };
            let p = ConditionParams::for_model(ac);
            for (on, mut s) in [
                (rayon::current_num_threads(), ConditionSolver::new(ac)),
                (1, ConditionSolver::new(ac).parallel(false)),
            ] {
                let reps = 20;
                let t = Instant::now();
                let mut trims = 0;
                for _ in 0..reps {
                    trims = s.solve(&c, &p).trims.len();
                }
                let ms = t.elapsed().as_secs_f64() / reps as f64 * 1e3;
                println!(
                    "{name} (JSBSim) condition {mode} {v} m/s at 3048 m: {ms:.2} ms wall on {on} thread(s) ({trims} trims)"
                );
            }
        }
    }
}
