//! Model files: the committed fixture, interpolation against the analytic model, and errors
//! that name the field.

use super::*;

fn fixture_text() -> String {
    tabulate_paper_fighter(&paper_table_alpha(), &paper_table_beta())
}

#[test]
fn committed_fixture_is_what_the_generator_writes() {
    let path = &format!(
        "{}/../../fixtures/aircraft/paper-fighter-tabular.toml",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR")
    );
    let committed = std::fs::read_to_string(path).expect("fixture exists");
    assert!(
            committed == fixture_text(),
            "fixtures/aircraft/paper-fighter-tabular.toml drifted from tabulate_paper_fighter(); \
             regenerate it with `cargo run -p trim-model --example tabulate_paper_fighter > fixtures/aircraft/paper-fighter-tabular.toml`"
        );
}

#[test]
fn tabular_reproduces_analytic_to_interpolation_accuracy() {
    let ac = parse_model(&fixture_text(), "fixture").unwrap();
    // Bilinear interpolation error ≤ (h²/8)(|f_αα| + |f_ββ|); the largest second
    // derivative among the tabulated functions is 4.3 (cf0_z = −4.3 sin α cos β).
    let h = PAPER_TABLE_STEP;
    let bound = h * h / 8.0 * 2.0 * 4.3 * 1.0001;
    let mut worst: f64 = 0.0;
    let mut seed = 3u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..20_000 {
        let a = -0.6 + 2.2 * rnd();
        let b = -0.6 + 1.2 * rnd();
        let t = ac.coeffs(a, b, 0.0).unwrap();
        let e = paper_fighter_coeffs(a, b);
        let err = (t.cf0 - e.cf0).abs().max().max((t.ct0 - e.ct0).abs().max());
        worst = worst.max(err);
        assert!(t.cfw == e.cfw && t.ctw == e.ctw && t.cfh == e.cfh && t.cth == e.cth);
    }
    assert!(worst <= bound, "worst {worst} > bound {bound}");
    // And it is not exact: the test would notice a model that ignores the tables.
    assert!(worst > bound / 100.0, "suspiciously exact: {worst}");
    // Exact at breakpoints.
    let t = ac.coeffs(0.1, 0.1, 0.0).unwrap();
    assert!((t.cf0 - paper_fighter_coeffs(0.1, 0.1).cf0).abs().max() < 1e-15);
}

#[test]
fn out_of_range_query_names_table_and_axis() {
    let ac = parse_model(&fixture_text(), "fixture").unwrap();
    let err = ac.coeffs(1.7, 0.0, 0.0).unwrap_err();
    assert!(
        matches!(err, ModelError::OutOfRange { axis: "alpha", .. }),
        "{err}"
    );
    let err = ac.coeffs(0.0, -0.61, 0.0).unwrap_err().to_string();
    assert!(err.contains("beta") && err.contains("cf0"), "{err}");
}

fn expect_field_error(text: &str, field: &str) {
    match parse_model(text, "bad.toml") {
        Err(ModelFileError::Field { field: f, file, .. }) => {
            assert_eq!(f, field);
            assert_eq!(file, "bad.toml");
        }
        other => panic!("expected an error on {field}, got {other:?}"),
    }
}

#[test]
fn missing_field_is_named() {
    let text = fixture_text().replace("span_m = 19.54\n", "");
    expect_field_error(&text, "geometry.span_m");
    let text = fixture_text().replace("cth = ", "cthx = ");
    expect_field_error(&text, "aero.cthx");
}

#[test]
fn non_monotone_breakpoints_are_named() {
    let text = fixture_text().replace("beta_rad = [-0.6, -0.575,", "beta_rad = [-0.6, -0.6,");
    expect_field_error(&text, "breakpoints.beta_rad[1]");
}

#[test]
fn wrong_table_shape_and_unknown_table_are_named() {
    let text = fixture_text().replace("\"cf0_y\", \"cf0_z\"]", "\"cf0_y\", \"nope\"]");
    expect_field_error(&text, "aero.cf0[2]");
    let mini = &one_table_model("alpha_rad = [0, 0.1, 0.2]", r#"["alpha"]"#, "[1, 2]");
    expect_field_error(mini, "tables.t.values");
    let ok = mini.replace("values = [1, 2]", "values = [1, 2, 4]");
    let ac = parse_model(&ok, "ok.toml").unwrap();
    assert!((ac.coeffs(0.15, 0.0, 0.0).unwrap().cf0.x - 3.0).abs() < 1e-15);
    assert!(!ac.is_mach_dependent());
    let bad_type = ok.replace("mass_kg = 1000", "mass_kg = \"heavy\"");
    expect_field_error(&bad_type, "mass.mass_kg");
    match parse_model("format = 1\nname = [", "broken.toml") {
        Err(ModelFileError::Toml { file, .. }) => assert_eq!(file, "broken.toml"),
        other => panic!("{other:?}"),
    }
}

/// A format-1 model whose only coefficient is one table `t` in C^{f0}_x, over `breakpoints`
/// (the `[breakpoints]` lines), with `axes` and `values` (TOML).
fn one_table_model(breakpoints: &str, axes: &str, values: &str) -> String {
    format!(
        r#"
format = 1
name = "one-table"
[mass]
mass_kg = 1000
inertia_kgm2 = [[1, 0, 0], [0, 2, 0], [0, 0, 3]]
[geometry]
wing_area_m2 = 10
span_m = 10
chord_m = 1
[environment]
air_density_kgpm3 = 1.2
gravity_mps2 = 9.81
speed_of_sound_mps = 300
[breakpoints]
{breakpoints}
[tables.t]
axes = {axes}
values = {values}
[aero]
cf0 = ["t", 0, 0]
ct0 = [0, 0, 0]
cfw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
ctw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
cfh = [[1, 0, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]]
cth = [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
"#
    )
}

#[test]
fn mach_axis_interpolates() {
    let text = one_table_model(
        "alpha_rad = [0, 1]\nmach = [0, 1, 2]",
        r#"["mach", "alpha"]"#,
        "[[0, 1], [10, 11], [20, 21]]",
    );
    let ac = parse_model(&text, "m.toml").unwrap();
    assert!(ac.is_mach_dependent());
    let c = ac.coeffs(0.5, 0.0, 1.5).unwrap();
    assert!((c.cf0.x - 15.5).abs() < 1e-12, "{}", c.cf0.x);
    assert!(ac.coeffs(0.5, 0.0, 2.5).is_err());
}

/// A misspelt key is an error naming it, at the top level and in each section.
#[test]
fn unknown_keys_are_named() {
    let text = fixture_text();
    for (from, to, field) in [
        (
            "speed_of_sound_mps",
            "speed_of_sound",
            "environment.speed_of_sound",
        ),
        ("[mass]\n", "[mass]\ncg = 1.0\n", "mass.cg"),
        (
            "[geometry]\n",
            "[geometry]\nsweep_deg = 1.0\n",
            "geometry.sweep_deg",
        ),
        ("name = ", "nmae = \"x\"\nname = ", "nmae"),
    ] {
        let t = if from == "speed_of_sound_mps" && !text.contains(from) {
            text.replace("[environment]\n", "[environment]\nspeed_of_sound = 340.0\n")
        } else {
            text.replacen(from, to, 1)
        };
        assert_ne!(t, text, "{from}");
        expect_field_error(&t, field);
    }
}

/// Format 2's parts: each malformed one is an error naming its field.
#[test]
fn format_2_errors_name_the_field() {
    let f16 = crate::STEVENS_LEWIS_F16_TOML;
    assert!(parse_model(f16, "f16.toml").is_ok());
    for (from, to, field) in [
        (
            "atmosphere = \"stevens-lewis-adc\"",
            "atmosphere = \"mars\"",
            "environment.atmosphere",
        ),
        (
            "cg_m = [0.0, 0.0, 0.0]",
            "cg_m = [0.0, 0.0]",
            "geometry.cg_m",
        ),
        // The rule of --cg-m: finite and within the span.
        (
            "cg_m = [0.0, 0.0, 0.0]",
            "cg_m = [1e308, 0.0, 0.0]",
            "geometry.cg_m",
        ),
        (
            "extrapolate = true",
            "extrapolate = \"yes\"",
            "breakpoints.extrapolate",
        ),
        (
            "cfw = [[0.0, \"CXq\", 0.0]",
            "cfw = [[0.0, \"CX\", 0.0]",
            "aero.cfw[0][1]",
        ),
        (
            "{ table = \"CL\", odd_in_beta = true }",
            "{ table = \"CL\", odd = true }",
            "aero.ct0[0].odd",
        ),
        (
            "upto = [0.77, 1.0]",
            "upto = [1.0, 0.77]",
            "engine.throttle_to_power.upto[1]",
        ),
        (
            "slope = [64.94, 217.38]",
            "slope = [64.94, -1.0]",
            "engine.throttle_to_power.slope[1]",
        ),
        (
            "power_levels = [0.0, 50.0, 100.0]",
            "power_levels = [0.0, 50.0]",
            "engine.thrust_n",
        ),
    ] {
        let t = f16.replacen(from, to, 1);
        assert_ne!(t, f16, "{from}");
        expect_field_error(&t, field);
    }
    // Format 1 knows none of it, and says which format the key needs.
    let t = f16.replacen("format = 2", "format = 1", 1);
    let e = parse_model(&t, "f.toml").unwrap_err().to_string();
    assert!(e.contains("needs `format = 2`"), "{e}");
    // A second control axis, and a table over two control axes.
    let t = f16
        .replacen(
            "axes = [\"elevator\", \"alpha\"]\nvalues",
            "axes = [\"aileron\", \"alpha\"]\nvalues",
            1,
        )
        .replacen(
            "elevator_rad = ",
            "aileron_rad = [-0.4, -0.2, 0.0, 0.2, 0.4]\nelevator_rad = ",
            1,
        );
    // Cells of the two axes' product: each elevator segment with each aileron one.
    let one = parse_model(f16, "f.toml").unwrap().cell_count();
    let two = parse_model(&t, "f.toml").unwrap();
    assert_eq!(two.cell_count(), one * 4);
    assert_eq!(two.cell_controls(), vec![1, 2]);
    let t = t.replacen(
        "axes = [\"aileron\", \"alpha\"]\nvalues",
        "axes = [\"aileron\", \"elevator\"]\nvalues",
        1,
    );
    assert!(parse_model(&t, "f.toml")
        .unwrap_err()
        .to_string()
        .contains("at most one control axis per table"));
}

/// Multilinear interpolation reproduces a multilinear function exactly, partials included (on
/// each cell the interpolant is the one multilinear function with those corner values): a
/// table over (Mach, α, β), which takes the general loop over 2³ corners, against the function
/// and its analytic partials at points across the cells, breakpoints and the ends included.
#[test]
fn three_axis_tables_reproduce_multilinear_functions() {
    let f = |m: f64, a: f64, b: f64| {
        1.0 + 2.0 * m + 3.0 * a - b + 0.5 * m * a + 0.25 * a * b - 0.7 * m * b + 0.3 * m * a * b
    };
    let df = |m: f64, a: f64, b: f64| {
        [
            3.0 + 0.5 * m + 0.25 * b + 0.3 * m * b,
            -1.0 + 0.25 * a - 0.7 * m + 0.3 * m * a,
            2.0 + 0.5 * a - 0.7 * b + 0.3 * a * b,
        ]
    };
    let (mach, alpha, beta) = ([0.0, 0.5, 1.2], [-0.2, 0.1, 0.4, 0.9], [-0.3, 0.0, 0.35]);
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let values: Vec<String> = mach
        .iter()
        .map(|&m| {
            let rows: Vec<String> = alpha
                .iter()
                .map(|&a| format!("[{}]", list(&beta.map(|b| f(m, a, b)))))
                .collect();
            format!("[{}]", rows.join(", "))
        })
        .collect();
    let text = one_table_model(
        &format!(
            "alpha_rad = [{}]\nbeta_rad = [{}]\nmach = [{}]",
            list(&alpha),
            list(&beta),
            list(&mach)
        ),
        r#"["mach", "alpha", "beta"]"#,
        &format!("[{}]", values.join(", ")),
    );
    let ac = parse_model(&text, "trilinear.toml").unwrap();
    let mut n = 0;
    for &m in &[0.0, 0.2, 0.5, 0.93, 1.2] {
        for &a in &[-0.2, -0.05, 0.1, 0.33, 0.9] {
            for &b in &[-0.3, -0.1, 0.0, 0.2, 0.35] {
                let c = ac.coeffs_with_partials(a, b, m, 0).unwrap();
                let scale = 1.0 + f(m, a, b).abs();
                assert!(
                    (c[0].cf0.x - f(m, a, b)).abs() < 1e-13 * scale,
                    "({m}, {a}, {b}): {} vs {}",
                    c[0].cf0.x,
                    f(m, a, b)
                );
                for (k, d) in df(m, a, b).iter().enumerate() {
                    let got = c[k + 1].cf0.x;
                    assert!(
                        (got - d).abs() < 1e-12 * scale,
                        "∂{k} at ({m}, {a}, {b}): {got} vs {d}"
                    );
                }
                n += 1;
            }
        }
    }
    assert_eq!(n, 125);
}

/// Principal moments too small for the aircraft (a radius of gyration below 1e-3 of the span)
/// are refused, naming the field; the same model with ordinary moments parses.
#[test]
fn absurdly_small_inertia_is_refused() {
    let text = fixture_text();
    assert!(parse_model(&text, "ok.toml").is_ok());
    let m = regex_free_inertia(&text);
    let bad = text.replacen(
        &m,
        "inertia_kgm2 = [[1e-160, 0, 0], [0, 1e-160, 0], [0, 0, 1e-160]]",
        1,
    );
    assert_ne!(bad, text);
    expect_field_error(&bad, "mass.inertia_kgm2");
}

/// The fixture's `inertia_kgm2 = [...]` entry (over several lines: up to its closing `]`).
fn regex_free_inertia(text: &str) -> String {
    let start = text.find("inertia_kgm2 = [").expect("an inertia entry");
    let mut depth = 0;
    for (i, ch) in text[start..].char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return text[start..start + i + 1].to_string();
                }
            }
            _ => {}
        }
    }
    panic!("an unclosed inertia entry")
}

/// An engine momentum beyond 1000 rad/s times the largest inertia (1e300 gave eigenvalues of
/// 1e278 called stable) is refused, naming the field; the F-16's own parses.
#[test]
fn absurd_engine_momentum_is_refused() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/aircraft/stevens-lewis-f16.toml"
    ))
    .unwrap();
    assert!(parse_model(&text, "f16.toml").is_ok());
    let at = text
        .find("angular_momentum_kgm2ps = [")
        .expect("a momentum entry");
    let end = at + text[at..].find(']').unwrap() + 1;
    for h in ["[1e300, 0, 0]", "[0, -1e12, 0]"] {
        let bad = format!(
            "{}angular_momentum_kgm2ps = {h}{}",
            &text[..at],
            &text[end..]
        );
        expect_field_error(&bad, "engine.angular_momentum_kgm2ps");
    }
}

/// A control schedule (`[breakpoints] schedules`): read, written back, and every fault named by
/// its field.
#[test]
fn control_schedules_are_read_and_their_faults_named() {
    let f16 = crate::STEVENS_LEWIS_F16_TOML;
    let with = |sched: &str| {
        f16.replacen(
            "elevator_rad = ",
            &format!("schedules = {{ elevator_rad = {sched} }}\nelevator_rad = "),
            1,
        )
    };
    let ok = with("{ mach = [0.0, 1.0], gain = [1.0, 0.5] }");
    let ac = parse_model(&ok, "s.toml").unwrap();
    assert!(ac.is_mach_dependent());
    let s = ac.tabular().unwrap().schedule(2).unwrap();
    assert_eq!((s.mach(), s.gain()), (&[0.0, 1.0][..], &[1.0, 0.5][..]));
    // The elevator's cells in δe are the breakpoints over g(M): at Mach 1, twice as wide.
    let (lo0, hi0) = ac.cell_ranges(2, 0.0)[1];
    let (lo1, hi1) = ac.cell_ranges(2, 1.0)[1];
    assert!((lo1 - 2.0 * lo0).abs() < 1e-15 && (hi1 - 2.0 * hi0).abs() < 1e-15);
    let back = parse_model(&crate::write_model(&ac, "").unwrap(), "w.toml").unwrap();
    assert_eq!(back.tabular().unwrap().schedule(2), Some(s));
    for (sched, field) in [
        (
            "{ mach = [0.0, 1.0], gain = [1.0, -0.5] }",
            "breakpoints.schedules.elevator_rad",
        ),
        (
            "{ mach = [1.0, 0.0], gain = [1.0, 0.5] }",
            "breakpoints.schedules.elevator_rad",
        ),
        (
            "{ mach = [0.0, 1.0], gain = [1.0] }",
            "breakpoints.schedules.elevator_rad",
        ),
        (
            "{ mach = [0.0, 1.0] }",
            "breakpoints.schedules.elevator_rad.gain",
        ),
        (
            "{ mach = [0.0, 1.0], gain = [1.0, 0.5], x = 1 }",
            "breakpoints.schedules.elevator_rad.x",
        ),
        (
            "{ mach = [0.0, \"a\"], gain = [1.0, 0.5] }",
            "breakpoints.schedules.elevator_rad.mach[1]",
        ),
    ] {
        expect_field_error(&with(sched), field);
    }
    // A schedule for an axis no table uses, and one on a non-control axis.
    let t = f16.replacen(
        "elevator_rad = ",
        "schedules = { rudder_rad = { mach = [0.0], gain = [1.0] } }\nelevator_rad = ",
        1,
    );
    let e = parse_model(&t, "s.toml").unwrap_err().to_string();
    assert!(e.contains("rudder") && e.contains("schedule"), "{e}");
    let t = f16.replacen(
        "elevator_rad = ",
        "schedules = { alpha_rad = { mach = [0.0], gain = [1.0] } }\nelevator_rad = ",
        1,
    );
    expect_field_error(&t, "breakpoints.schedules.alpha_rad");
}
