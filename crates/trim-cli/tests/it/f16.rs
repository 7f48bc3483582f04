//! The F-16 through the binary: `solve condition` and `solve mach` on the built-in model, the
//! CG and altitude flags, and the refusals.
use crate::bin;

fn json(args: &[&str]) -> serde_json::Value {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Stevens, Lewis & Johnson (2015), Table 3.6-3, xcg = 0.30: 502 ft/s = 153.0096 m/s level at
/// sea level: α = 0.03936 rad, throttle 0.1485, δe = −1.931°.
#[test]
fn condition_reproduces_the_book_trim_with_its_fields() {
    let v = json(&[
        "solve",
        "condition",
        "--model",
        "stevens-lewis-f16",
        "--cg-m",
        "0.1725168,0,0",
        "--airspeed-mps",
        "153.0096",
        "--json",
    ]);
    assert_eq!(v["mode"], "condition");
    assert_eq!(v["model"]["control_cells"], 4);
    let sols = v["solutions"].as_array().unwrap();
    let up = sols
        .iter()
        .find(|s| s["phi_rad"].as_f64().unwrap().abs() < 0.1)
        .expect("the upright trim");
    let num = |k: &str| up[k].as_f64().unwrap();
    assert!((num("alpha_rad") - 0.03936).abs() <= 5e-6);
    assert!((num("throttle") - 0.1485).abs() <= 5e-5);
    assert!((num("elevator_rad").to_degrees() + 1.931).abs() <= 5e-4);
    assert!(num("climb_angle_rad").abs() <= 1e-9);
    assert_eq!(num("altitude_m"), 0.0);
    assert_eq!(up["cell"], 1);
    assert_eq!(up["thrust_outside_engine"], false);
    assert!(num("residual") <= 1e-9);
    // Every other root found at the condition is there with its status.
    assert!(v["rejected"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r["status"] != "real"));
    assert!(v["folds"].as_array().is_some());
}

#[test]
fn altitude_changes_the_air_and_the_trim() {
    let at = |h: &str| {
        json(&[
            "solve",
            "condition",
            "--model",
            "stevens-lewis-f16",
            "--airspeed-mps",
            "200",
            "--altitude-m",
            h,
            "--json",
        ])
    };
    let (low, high) = (at("0"), at("6000"));
    assert!(
        high["model"]["air_density_kgpm3"].as_f64().unwrap()
            < 0.6 * low["model"]["air_density_kgpm3"].as_f64().unwrap()
    );
    let alpha = |v: &serde_json::Value| {
        v["solutions"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["phi_rad"].as_f64().unwrap().abs() < 0.1)
            .map(|s| s["alpha_rad"].as_f64().unwrap())
            .fold(f64::NAN, f64::min)
    };
    assert!(alpha(&high) > alpha(&low), "thinner air needs more α");
    assert_eq!(high["solutions"][0]["altitude_m"], 6000.0);
}

#[test]
fn solve_mach_lists_every_cell() {
    let v = json(&[
        "solve",
        "mach",
        "--model",
        "stevens-lewis-f16",
        "--airspeed-mps",
        "153.0096",
        "--alpha",
        "0.03691",
        "--beta",
        "0",
        "--turn-rate-radps",
        "0",
        "--json",
    ]);
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 32, "8 roots in each of 4 cells");
    assert!(sols.iter().any(|s| s["status"] == "outside_cell"));
    assert!(sols.iter().any(|s| s["status"] == "real" && s["cell"] == 1));
    assert_eq!(v["inputs"]["case"].as_array().unwrap().len(), 4);
}

#[test]
fn refusals_name_the_flag() {
    let run = |args: &[&str]| bin().args(args).output().unwrap();
    // The paper's fighter has a constant air density: no altitude.
    let o = run(&[
        "solve",
        "condition",
        "--airspeed-mps",
        "100",
        "--altitude-m",
        "1000",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--altitude-m"));
    let o = run(&[
        "solve",
        "condition",
        "--model",
        "stevens-lewis-f16",
        "--airspeed-mps",
        "100",
        "--cg-m",
        "1,2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--cg-m"));
    // The subsonic closed form does not include engine angular momentum: a clear refusal.
    let o = run(&[
        "solve",
        "subsonic",
        "--model",
        "stevens-lewis-f16",
        "--theta",
        "0.1",
        "--phi",
        "0",
        "--alpha",
        "0.1",
        "--beta",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("engine angular momentum"));
    let o = run(&[
        "solve",
        "condition",
        "--model",
        "stevens-lewis-f16",
        "--airspeed-mps",
        "100",
        "--altitude-m",
        "1e6",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
