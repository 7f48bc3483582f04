//! JSBSim aircraft from the pinned `jsbsim` wheel (tests/readers/requirements.txt, installed by
//! scripts/install-readers.sh): imported, trimmed, and every trim handed back to JSBSim itself
//! (tests/jsbsim/check.py) beside JSBSim's own trimmer FGTrim (tests/jsbsim/fgtrim.py).
//! Required under the test command (TRIM_MCAP_REQUIRE_READERS=1); elsewhere skipped with a
//! note when the wheel is not installed.
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::bin;

pub(crate) fn scripts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/jsbsim")
}

/// The installed wheel's folder (`…/site-packages/jsbsim`), or None (and a note) without it.
pub(crate) fn wheel() -> Option<PathBuf> {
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

/// Runs a Python script and reads the JSON object on its last line of output (JSBSim prints
/// its banner first).
fn python_json(script: &str) -> serde_json::Value {
    let py = Command::new("python3")
        .arg("-c")
        .arg(script)
        .output()
        .unwrap();
    crate::assert_success(&py);
    let text = String::from_utf8_lossy(&py.stdout);
    serde_json::from_str(text.lines().last().unwrap()).unwrap()
}

/// tests/jsbsim/fgtrim.py on an aircraft of the wheel: its JSON (rows and summary).
fn fgtrim(w: &Path, name: &str, args: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out_json = dir.path().join("fgtrim.json");
    let out = Command::new("python3")
        .arg(scripts().join("fgtrim.py"))
        .arg(env!("CARGO_BIN_EXE_trim-mcap"))
        .arg(aircraft(w, name))
        .arg(&out_json)
        .args(args)
        .output()
        .unwrap();
    crate::assert_success(&out);
    serde_json::from_slice(&std::fs::read(&out_json).unwrap()).unwrap()
}

pub(crate) fn aircraft(w: &Path, name: &str) -> String {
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
    crate::assert_success(&out);
    let ours: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let j = python_json(
        "import jsbsim, json\n\
             f = jsbsim.FGFDMExec(None); f.set_debug_level(0); f.load_model('f16'); f.run_ic()\n\
             print(json.dumps({k: f[k] for k in ['inertia/weight-lbs', 'inertia/cg-x-in', 'inertia/cg-y-in', 'inertia/cg-z-in',\n\
               'inertia/ixx-slugs_ft2', 'inertia/iyy-slugs_ft2', 'inertia/izz-slugs_ft2', 'inertia/ixz-slugs_ft2']}))",
    );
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
/// FGTrim's own tolerances (1e-3 ft/s², 1e-4 rad/s²) — the turns below 250 KCAS too, where
/// the flaperon bends at δa = ±7.07e-5 / g(M) (its trailing-edge flap, 0.349 × 2.864789 =
/// 0.99981, stops short of the clip; g the speed compensation over Mach): the aileron's axis
/// reads δa·g(M), on which the bend is a fixed breakpoint (docs/jsbsim.md).
#[test]
fn f16_trims_hold_on_jsbsim_beside_fgtrim() {
    let Some(w) = wheel() else { return };
    let v = fgtrim(
        &w,
        "f16",
        &[
            "--speeds-kcas",
            "165:435:30",
            "--altitudes-ft",
            "5000,25000",
        ],
    );
    let s = &v["summary"];
    eprintln!("{}", serde_json::to_string_pretty(s).unwrap());
    for mode in ["level", "turn"] {
        let m = &s[mode];
        assert_eq!(m["conditions"], 20, "{mode}");
        assert!(
            m["ours_conditions_with_trims"].as_u64().unwrap() >= m["fgtrim_ok"].as_u64().unwrap()
        );
    }
    fgtrim_trims_ours_and_ours_hold(s, 10);
    // The slow turns, where the flaperon bends, are among the trims checked.
    let slow_turns = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["turn"].as_bool().unwrap() && r["kcas"].as_f64().unwrap() < 250.0)
        .map(|r| r["checks"].as_array().unwrap().len())
        .sum::<usize>();
    assert!(slow_turns >= 4, "{slow_turns} turns below 250 KCAS checked");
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
        "T38",
        &[
            "--set",
            "aero/alphadot-rad_sec=0",
            "--set",
            "aero/betadot-rad_sec=0",
        ],
    );
    assert!(
        e.contains("aero/coefficient/Cldr") && e.contains("nonlinear function"),
        "{e}"
    );
    let e = run("c172x", &[]);
    assert!(
        e.contains("prop_75in2f") && e.contains("direct thruster"),
        "{e}"
    );
}

/// `--jsbsim-ic DIR` on `solve condition` and `solve mach`: each real trim's initialization
/// file, loaded by JSBSim (`load_ic`), gives the trim's airspeed, angles, body rates and
/// altitude (its `jsbsim` object) to 1e-9, one file per real trim.
#[test]
fn initialization_files_load_in_jsbsim() {
    let Some(w) = wheel() else { return };
    let dir = tempfile::tempdir().unwrap();
    let model = aircraft(&w, "f16");
    let at = ["--altitude-m", "3048", "--airspeed-mps", "150"];
    for (k, args) in [
        vec!["condition", "--turn-rate-radps", "0.1"],
        vec![
            "mach",
            "--turn-rate-radps",
            "0.1",
            "--alpha",
            "0.05",
            "--beta",
            "0",
        ],
    ]
    .iter()
    .enumerate()
    {
        let ics = dir.path().join(format!("ics-{k}"));
        let json = dir.path().join(format!("trims-{k}.json"));
        let out = bin()
            .arg("solve")
            .args(args)
            .args(["--model", &model, "--json"])
            .args(at)
            .arg("--jsbsim-ic")
            .arg(&ics)
            .output()
            .unwrap();
        crate::assert_success(&out);
        std::fs::write(&json, &out.stdout).unwrap();
        // trim-K.xml is the K-th real trim of the output.
        let script = format!(
            "import jsbsim, json\n\
             d = json.load(open({json:?}))\n\
             f = jsbsim.FGFDMExec(None); f.set_debug_level(0); f.load_model('f16')\n\
             worst = 0.0\n\
             real = [s for s in d['solutions'] if s['status'] == 'real']\n\
             for k, s in enumerate(real):\n\
             \x20   f.load_ic({ics:?} + '/trim-%d.xml' % k, False); f.run_ic()\n\
             \x20   for p in ['ic/vt-fps', 'ic/alpha-rad', 'ic/beta-rad', 'ic/phi-rad', 'ic/theta-rad', 'ic/p-rad_sec', 'ic/q-rad_sec', 'ic/r-rad_sec', 'ic/h-sl-ft']:\n\
             \x20       worst = max(worst, abs(f[p] - s['jsbsim'][p]) / max(1.0, abs(s['jsbsim'][p])))\n\
             print(json.dumps({{'trims': len(real), 'worst': worst}}))\n",
            json = json.display().to_string(),
            ics = ics.display().to_string(),
        );
        let v = python_json(&script);
        assert!(v["trims"].as_u64().unwrap() >= 1, "{args:?}: {v}");
        assert!(v["worst"].as_f64().unwrap() < 1e-9, "{args:?}: {v}");
        let files = std::fs::read_dir(&ics).unwrap().count() as u64;
        assert_eq!(files, v["trims"].as_u64().unwrap(), "{args:?}");
    }
}

/// A Mach sweep of the imported f16 and `analyze` on it: sweeps work on JSBSim models as on
/// the built-in ones (the model imported at the sweep's altitude, its file named in the
/// metadata), and a sweep over two altitudes is the two one-altitude sweeps together (the
/// model imported at each).
#[test]
fn a_jsbsim_model_sweeps_and_analyzes() {
    let Some(w) = wheel() else { return };
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("s.toml");
    std::fs::write(
        &sweep,
        format!(
            "mode = \"mach\"\nmodel = {:?}\naltitude_m = 3000.0\n\
             [axes.speed]\nunit = \"mps\"\nstart = 100.0\nstop = 200.0\ncount = 5\n\
             [axes.alpha]\nunit = \"deg\"\nstart = -5.0\nstop = 25.0\ncount = 13\n\
             [axes.beta]\nunit = \"deg\"\nvalues = [0.0]\n\
             [axes.turn_rate]\nunit = \"radps\"\nstart = -0.2\nstop = 0.2\ncount = 5\n",
            aircraft(&w, "f16")
        ),
    )
    .unwrap();
    let mcap = dir.path().join("s.mcap");
    let out = bin()
        .args(["generate", "-q", "--sweep"])
        .arg(&sweep)
        .arg("-o")
        .arg(&mcap)
        .output()
        .unwrap();
    crate::assert_success(&out);
    let info = bin().arg("info").arg(&mcap).arg("--json").output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let text = v.to_string();
    assert!(
        text.contains("imported from jsbsim") && text.contains("model_built_at_altitude_m"),
        "{text}"
    );
    let out = bin().arg("analyze").arg(&mcap).output().unwrap();
    crate::assert_success(&out);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("cruise"), "{s}");
    // Two altitudes: the aircraft imported at each (its switches on calibrated airspeed are
    // Mach thresholds there), so the sweep is the two one-altitude sweeps together.
    let text = std::fs::read_to_string(&sweep).unwrap();
    let real_trims = |text: &str| -> u64 {
        std::fs::write(&sweep, text).unwrap();
        let out = bin()
            .args(["generate", "--sweep"])
            .arg(&sweep)
            .arg("-o")
            .arg(&mcap)
            .output()
            .unwrap();
        crate::assert_success(&out);
        let said = String::from_utf8_lossy(&out.stderr).to_string();
        let n = said
            .split(" real trims")
            .next()
            .and_then(|head| head.rsplit(' ').next())
            .and_then(|n| n.parse().ok());
        n.unwrap_or_else(|| panic!("no trim count in {said}"))
    };
    let at_0 = real_trims(&text.replace("altitude_m = 3000.0\n", "altitude_m = 0.0\n"));
    let at_3000 = real_trims(&text);
    let both = real_trims(&text.replace(
        "altitude_m = 3000.0\n",
        "[axes.altitude]\nunit = \"m\"\nvalues = [0.0, 3000.0]\n",
    ));
    assert_eq!(both, at_0 + at_3000);
    let info = bin().arg("info").arg(&mcap).arg("--json").output().unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(text.contains("[0.0, 3000.0]"), "{text}");
}

/// In level flight and in the turn of an fgtrim.py summary: FGTrim trimmed at least `min_ok`
/// conditions, each of its trims is one of ours, and ours hold on JSBSim to FGTrim's own
/// tolerances (1e-3 ft/s², 1e-4 rad/s²).
fn fgtrim_trims_ours_and_ours_hold(s: &serde_json::Value, min_ok: u64) {
    for mode in ["level", "turn"] {
        let m = &s[mode];
        assert!(m["fgtrim_ok"].as_u64().unwrap() >= min_ok, "{mode}: {m}");
        assert_eq!(m["fgtrim_matched_by_ours"], m["fgtrim_ok"], "{mode}: {m}");
        assert!(
            m["jsbsim_worst_linear_ftps2"].as_f64().unwrap() < 1e-3,
            "{mode}: {m}"
        );
        assert!(
            m["jsbsim_worst_angular_radps2"].as_f64().unwrap() < 1e-4,
            "{mode}: {m}"
        );
    }
}

/// An airliner: the A320 with α̇ and β̇ frozen at 0 (its Cmadot term; exact at a trim), its
/// elevator drag in |δe| (FGFCS's `fcs/mag-elevator-pos-rad`, two cells at δe = 0), two
/// turbines: every FGTrim trim is one of ours and every one of ours holds on JSBSim to
/// FGTrim's tolerances.
#[test]
fn a320_trims_hold_on_jsbsim_beside_fgtrim() {
    let Some(w) = wheel() else { return };
    let v = fgtrim(
        &w,
        "A320",
        &[
            "--speeds-kcas",
            "185:335:50",
            "--altitudes-ft",
            "10000",
            "--extra-args",
            "--set aero/alphadot-rad_sec=0 --set aero/betadot-rad_sec=0",
        ],
    );
    fgtrim_trims_ours_and_ours_hold(&v["summary"], 3);
}

/// The 737 (α̇ and β̇ frozen at 0): its induced drag 0.043·C_L² holds the elevator (C_L has
/// 0.2·δe), a term quadratic in δe that `solve condition` takes as its tangent iterated to each
/// trim's own elevator (docs/paper-notes.md, "Terms quadratic in a deflection"). Every FGTrim
/// trim is one of ours, every one of ours holds on JSBSim to FGTrim's tolerances, and at 180
/// KCAS, where FGTrim fails, we find the trims (JSBSim holds them too). The term's own share
/// of the drag is 0.043·0.04·δe²·q̄S, up to 3e-3 ft/s² at this grid's slowest trims: the
/// worst JSBSim acceleration of ours (4e-6) is far below it.
#[test]
fn b737_trims_hold_on_jsbsim_beside_fgtrim() {
    let Some(w) = wheel() else { return };
    let v = fgtrim(
        &w,
        "737",
        &[
            "--speeds-kcas",
            "150:420:30",
            "--altitudes-ft",
            "5000",
            "--extra-args",
            "--set aero/alphadot-rad_sec=0 --set aero/betadot-rad_sec=0",
        ],
    );
    let s = &v["summary"];
    eprintln!("{}", serde_json::to_string_pretty(s).unwrap());
    for mode in ["level", "turn"] {
        assert_eq!(s[mode]["conditions"], 10, "{mode}");
    }
    fgtrim_trims_ours_and_ours_hold(s, 7);
    assert!(
        s["level"]["fgtrim_failed_where_ours_found"]
            .as_u64()
            .unwrap()
            >= 1,
        "{}",
        s["level"]
    );
}

/// A trim at which the closed form's degree-8 polynomial cannot tell its close real pair from a
/// complex one (its classification flips within two ulps of α): the f16 at 200 m/s, 3 048 m,
/// ψ̇ = 0.1 rad/s has two trims, the one at α = −0.1147 found on the climb angle's circle
/// (`condition/circle_match.rs`), and both hold on JSBSim's own equations to FGTrim's
/// tolerances.
#[test]
fn a_trim_beside_a_close_root_pair_is_found_and_holds_on_jsbsim() {
    let Some(w) = wheel() else { return };
    let model = aircraft(&w, "f16");
    let out = bin()
        .args(["solve", "condition", "--model", &model])
        .args(["--airspeed-mps", "200", "--turn-rate-radps", "0.1"])
        .args(["--altitude-m", "3048", "--json"])
        .output()
        .unwrap();
    crate::assert_success(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["search"]["unmatched_zeros"], 0);
    let trims = v["solutions"].as_array().unwrap();
    let alphas: Vec<f64> = trims
        .iter()
        .map(|t| t["alpha_rad"].as_f64().unwrap())
        .collect();
    assert_eq!(alphas.len(), 2, "{alphas:?}");
    assert!(
        alphas.iter().any(|a| (a + 0.114653).abs() < 1e-5),
        "{alphas:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let trims_json = dir.path().join("trims.json");
    std::fs::write(&trims_json, &out.stdout).unwrap();
    let rows = holds_on_jsbsim(&model, &trims_json);
    assert_eq!(rows.len(), 2, "{rows:?}");
}

/// `tests/jsbsim/check.py` on a `solve --json` output: every real trim set into JSBSim, whose
/// body accelerations are below FGTrim's tolerances (1e-3 ft/s², 1e-4 rad/s²). Returns the
/// rows, one per trim.
pub(crate) fn holds_on_jsbsim(model: &str, trims_json: &Path) -> Vec<serde_json::Value> {
    let check = Command::new("python3")
        .arg(scripts().join("check.py"))
        .arg(model)
        .arg(trims_json)
        .output()
        .unwrap();
    crate::assert_success(&check);
    let text = String::from_utf8_lossy(&check.stdout);
    let rows: Vec<serde_json::Value> = text
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for a in &rows {
        for (keys, tol) in [
            (["udot_ftps2", "vdot_ftps2", "wdot_ftps2"], 1e-3),
            (["pdot_radps2", "qdot_radps2", "rdot_radps2"], 1e-4),
        ] {
            for k in keys {
                assert!(a[k].as_f64().unwrap().abs() < tol, "{k}: {a}");
            }
        }
    }
    rows
}
