//! The 737 in the Mach closed form: its induced drag quadratic in the elevator followed to each
//! root's own elevator at fixed α, checked against `solve condition` and on JSBSim.

use crate::bin;
use crate::jsbsim::{aircraft, holds_on_jsbsim, wheel};

/// The 737 (α̇ and β̇ frozen; its induced drag quadratic in the elevator) in the Mach closed
/// form, which follows each root's tangent to its own elevator (`trim_solver::mach`'s
/// `tangent.rs`): at the α of every `solve condition` trim (150 m/s and 200 m/s, 3 048 m,
/// level and turning) `solve mach` returns that trim, its trims hold on JSBSim to FGTrim's
/// tolerances, and a Mach sweep of it runs.
#[test]
fn the_737_in_the_mach_closed_form_agrees_and_holds_on_jsbsim() {
    let Some(w) = wheel() else { return };
    let model = aircraft(&w, "737");
    let frozen = [
        "--set",
        "aero/alphadot-rad_sec=0",
        "--set",
        "aero/betadot-rad_sec=0",
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut checked = Vec::new();
    for (v, psidot) in [("150", "0"), ("200", "0"), ("200", "0.05")] {
        let out = bin()
            .args(["solve", "condition", "--model", &model])
            .args(frozen)
            .args(["--airspeed-mps", v, "--turn-rate-radps", psidot])
            .args(["--altitude-m", "3048", "--json"])
            .output()
            .unwrap();
        crate::assert_success(&out);
        let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let trims = c["solutions"].as_array().unwrap();
        assert!(!trims.is_empty(), "{v} m/s ψ̇ {psidot}");
        for t in trims {
            let alpha = t["alpha_rad"].as_f64().unwrap().to_string();
            let out = bin()
                .args(["solve", "mach", "--model", &model])
                .args(frozen)
                .args(["--airspeed-mps", v, "--turn-rate-radps", psidot])
                .args([
                    "--alpha",
                    &alpha,
                    "--beta",
                    "0",
                    "--altitude-m",
                    "3048",
                    "--json",
                ])
                .output()
                .unwrap();
            crate::assert_success(&out);
            let m: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            // φ compared on the circle (±π is one bank).
            let same = m["solutions"].as_array().unwrap().iter().any(|r| {
                let d = |k: &str| r[k].as_f64().unwrap() - t[k].as_f64().unwrap();
                r["status"] == "real"
                    && d("theta_rad").abs() < 1e-7
                    && d("phi_rad").sin().abs() < 1e-7
                    && d("phi_rad").cos() > 0.0
                    && d("elevator_rad").abs() < 1e-7
                    && d("aileron_rad").abs() < 1e-7
            });
            assert!(same, "{v} m/s ψ̇ {psidot} α {alpha}: {m}");
            // JSBSim checks the trims its engines can fly (as fgtrim.py does).
            let mut m = m;
            let flyable: Vec<serde_json::Value> = m["solutions"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|r| r["status"] == "real" && r["thrust_outside_engine"] == false)
                .cloned()
                .collect();
            if flyable.is_empty() {
                continue;
            }
            m["solutions"] = serde_json::Value::Array(flyable);
            let file = dir.path().join(format!("m{}.json", checked.len()));
            std::fs::write(&file, m.to_string()).unwrap();
            checked.push(file);
        }
    }
    assert!(
        checked.len() >= 3,
        "{} conditions with trims the engines fly",
        checked.len()
    );
    for file in &checked {
        assert!(
            !holds_on_jsbsim(&model, file).is_empty(),
            "{}",
            file.display()
        );
    }
    // A Mach sweep of it, α̇ frozen at every altitude the sweep imports it at.
    let sweep = dir.path().join("s.toml");
    std::fs::write(
        &sweep,
        format!(
            "mode = \"mach\"\nmodel = {model:?}\naltitude_m = 3048.0\n\
             [axes.speed]\nunit = \"mps\"\nstart = 120.0\nstop = 220.0\ncount = 3\n\
             [axes.alpha]\nunit = \"deg\"\nstart = -2.0\nstop = 10.0\ncount = 7\n\
             [axes.beta]\nunit = \"deg\"\nvalues = [0.0]\n\
             [axes.turn_rate]\nunit = \"radps\"\nvalues = [0.0, 0.05]\n"
        ),
    )
    .unwrap();
    let out = bin()
        .args(["generate", "--sweep"])
        .arg(&sweep)
        .args(frozen)
        .arg("-o")
        .arg(dir.path().join("s.mcap"))
        .output()
        .unwrap();
    crate::assert_success(&out);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!said.contains(" 0 real trims"), "{said}");
    // The file says what was frozen.
    let info = bin()
        .arg("info")
        .arg(dir.path().join("s.mcap"))
        .arg("--json")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(text.contains("aero/alphadot-rad_sec=0.0"), "{text}");
}

/// `--set` and `--jsbsim-root` on a sweep whose model is no JSBSim aircraft: a usage error
/// (exit 2) naming the model, and no file.
#[test]
fn set_on_a_sweep_of_another_model_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out_file = dir.path().join("x.mcap");
    let out = bin()
        .args(["generate", "-q", "--set", "aero/alphadot-rad_sec=0", "-o"])
        .arg(&out_file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("--set") && e.contains("paper-fighter"), "{e}");
    assert!(!out_file.exists());
}
