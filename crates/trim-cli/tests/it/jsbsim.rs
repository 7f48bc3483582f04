//! JSBSim aircraft from the pinned `jsbsim` wheel (tests/readers/requirements.txt, installed by
//! scripts/install-readers.sh): imported, trimmed, and every trim handed back to JSBSim itself
//! (tests/jsbsim/check.py) beside JSBSim's own trimmer FGTrim (tests/jsbsim/fgtrim.py).
//! Required under the test command (TRIM_MCAP_REQUIRE_READERS=1); elsewhere skipped with a
//! note when the wheel is not installed.
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::bin;

fn scripts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/jsbsim")
}

/// The installed wheel's folder (`…/site-packages/jsbsim`), or None (and a note) without it.
fn wheel() -> Option<PathBuf> {
    let required = std::env::var("TRIM_MCAP_REQUIRE_READERS").is_ok_and(|v| v == "1");
    let out = Command::new("python3")
        .args([
            "-c",
            "import jsbsim, os; print(os.path.dirname(jsbsim.__file__))",
        ])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            Some(PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()))
        }
        _ => {
            assert!(
                !required,
                "the jsbsim wheel is not installed (scripts/install-readers.sh)"
            );
            eprintln!("SKIPPED, NOT PASSED: the jsbsim wheel is not installed; scripts/test.sh installs it (scripts/install-readers.sh)");
            None
        }
    }
}

fn aircraft(w: &Path, name: &str) -> String {
    w.join("aircraft")
        .join(name)
        .join(format!("{name}.xml"))
        .display()
        .to_string()
}

/// The import's mass totals are JSBSim's: weight, CG and inertia as FGMassBalance reports them
/// for the same aircraft (point masses and tank fuel included).
#[test]
fn f16_mass_balance_is_jsbsims() {
    let Some(w) = wheel() else { return };
    let out = bin()
        .args(["import", &aircraft(&w, "f16"), "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ours: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let py = Command::new("python3")
        .arg("-c")
        .arg(
            "import jsbsim, json\n\
             f = jsbsim.FGFDMExec(None); f.set_debug_level(0); f.load_model('f16'); f.run_ic()\n\
             print(json.dumps({k: f[k] for k in ['inertia/weight-lbs', 'inertia/cg-x-in', 'inertia/cg-y-in', 'inertia/cg-z-in',\n\
               'inertia/ixx-slugs_ft2', 'inertia/iyy-slugs_ft2', 'inertia/izz-slugs_ft2', 'inertia/ixz-slugs_ft2']}))",
        )
        .output()
        .unwrap();
    assert!(
        py.status.success(),
        "{}",
        String::from_utf8_lossy(&py.stderr)
    );
    let text = String::from_utf8_lossy(&py.stdout);
    let j: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{what}: ours {a}, JSBSim {b}"
        )
    };
    close(
        ours["weight_lbs"].as_f64().unwrap(),
        j["inertia/weight-lbs"].as_f64().unwrap(),
        "weight",
    );
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        close(
            ours["cg_in"][k].as_f64().unwrap(),
            j[format!("inertia/cg-{axis}-in")].as_f64().unwrap(),
            "cg",
        );
    }
    // `inertia/ixz-slugs_ft2` reads the tensor's (1, 3) entry (−1059.9 for the f16 with its
    // pilot and fuel; the file's ixz = −982 is the empty aircraft's).
    let slugft2 = 14.593_902_937_206 * 0.3048 * 0.3048;
    let jm = |i: usize, k: usize| ours["inertia_kgm2"][i][k].as_f64().unwrap() / slugft2;
    close(
        jm(0, 0),
        j["inertia/ixx-slugs_ft2"].as_f64().unwrap(),
        "ixx",
    );
    close(
        jm(1, 1),
        j["inertia/iyy-slugs_ft2"].as_f64().unwrap(),
        "iyy",
    );
    close(
        jm(2, 2),
        j["inertia/izz-slugs_ft2"].as_f64().unwrap(),
        "izz",
    );
    close(
        jm(0, 2),
        j["inertia/ixz-slugs_ft2"].as_f64().unwrap(),
        "ixz",
    );
}

/// The f16 at 10 airspeeds × 2 altitudes, level and in a 30° banked turn: every FGTrim trim is
/// one of ours, and every one of our trims within the engine's range holds on JSBSim to
/// FGTrim's own tolerances (1e-3 ft/s², 1e-4 rad/s²) — except turns below 250 KCAS, where the
/// f16's flaperon bends in the aileron at |δa| < 1e-4 rad (its trailing-edge flap schedule,
/// 0.349 × 2.864789 = 0.99981, stops short of the clip) and the import takes its secant: there
/// the bound is the one the import reports, checked here at 2e-2 ft/s².
#[test]
fn f16_trims_hold_on_jsbsim_beside_fgtrim() {
    let Some(w) = wheel() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out_json = dir.path().join("fgtrim.json");
    let out = Command::new("python3")
        .arg(scripts().join("fgtrim.py"))
        .arg(env!("CARGO_BIN_EXE_trim-mcap"))
        .arg(aircraft(&w, "f16"))
        .arg(&out_json)
        .args([
            "--speeds-kcas",
            "165:435:30",
            "--altitudes-ft",
            "5000,25000",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out_json).unwrap()).unwrap();
    let s = &v["summary"];
    eprintln!("{}", serde_json::to_string_pretty(s).unwrap());
    for mode in ["level", "turn"] {
        let m = &s[mode];
        assert_eq!(m["conditions"], 20, "{mode}");
        assert_eq!(
            m["fgtrim_matched_by_ours"], m["fgtrim_ok"],
            "{mode}: every FGTrim trim is one of ours"
        );
        assert!(
            m["ours_conditions_with_trims"].as_u64().unwrap() >= m["fgtrim_ok"].as_u64().unwrap()
        );
    }
    let rows = v["rows"].as_array().unwrap();
    let mut checked = 0;
    for r in rows {
        let slow_turn = r["turn"].as_bool().unwrap() && r["kcas"].as_f64().unwrap() < 250.0;
        let (lin_tol, ang_tol) = if slow_turn {
            (2e-2, 1e-3)
        } else {
            (1e-3, 1e-4)
        };
        for a in r["checks"].as_array().unwrap() {
            let lin = ["udot_ftps2", "vdot_ftps2", "wdot_ftps2"]
                .iter()
                .map(|k| a[*k].as_f64().unwrap().abs())
                .fold(0.0, f64::max);
            let ang = ["pdot_radps2", "qdot_radps2", "rdot_radps2"]
                .iter()
                .map(|k| a[*k].as_f64().unwrap().abs())
                .fold(0.0, f64::max);
            assert!(
                lin < lin_tol && ang < ang_tol,
                "{} KCAS {} ft turn {}: {a}",
                r["kcas"],
                r["altitude_ft"],
                r["turn"]
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "{checked} trims checked on JSBSim");
}

/// Aircraft the closed form cannot take yet are refused naming the function and why.
#[test]
fn refusals_name_the_part_and_why() {
    let Some(w) = wheel() else { return };
    let run = |name: &str, extra: &[&str]| {
        let out = bin()
            .arg("import")
            .arg(aircraft(&w, name))
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{name}");
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    let e = run("737", &[]);
    assert!(
        e.contains("aero/alphadot-rad_sec") && e.contains("Cmadot"),
        "{e}"
    );
    let e = run(
        "737",
        &[
            "--set",
            "aero/alphadot-rad_sec=0",
            "--set",
            "aero/betadot-rad_sec=0",
        ],
    );
    assert!(
        e.contains("aero/coefficient/CDi") && e.contains("quadratic"),
        "{e}"
    );
    let e = run("c172x", &[]);
    assert!(
        e.contains("prop_75in2f") && e.contains("direct thruster"),
        "{e}"
    );
}
