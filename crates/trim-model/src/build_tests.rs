//! The importer's path: a model built from its parts (no file) through the builders.
use nalgebra::{Matrix3, Vector3};

use crate::table_builder::*;
use crate::{parse_model, Aero, Aircraft, AircraftParts, Atmosphere, MassGeometry};

const TEXT: &str = r#"
format = 2
name = "small"
[mass]
mass_kg = 9000.0
inertia_kgm2 = [[12000.0, 0.0, 1300.0], [0.0, 75000.0, 0.0], [1300.0, 0.0, 85000.0]]
[geometry]
wing_area_m2 = 27.87
span_m = 9.144
chord_m = 3.45
cg_m = [0.1, 0.0, 0.0]
[environment]
gravity_mps2 = 9.80665
atmosphere = "us-standard-1976"
[breakpoints]
extrapolate = true
alpha_rad = [-0.2, 0.0, 0.4]
elevator_rad = [-0.4, 0.0, 0.4]
[tables.CZ]
axes = ["alpha"]
values = [0.6, 0.0, -1.6]
[tables.CM]
axes = ["elevator", "alpha"]
values = [[0.3, 0.2, 0.1], [0.0, -0.05, -0.1], [-0.3, -0.3, -0.3]]
[aero]
cf0 = [-0.03, 0.0, { table = "CZ", beta_poly = [1.0, 0.0, -1.0] }]
ct0 = [0.0, "CM", 0.0]
cfw = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, -3.0, 0.0]]
ctw = [[-0.4, 0.0, 0.0], [0.0, -5.0, 0.0], [0.0, 0.0, -0.3]]
cfh = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.1], [0.0, 0.0, 0.0, 0.0]]
cth = [[0.0, -0.05, 0.0, 0.005], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, -0.03]]
"#;

/// The importer's path: the same aircraft built from parts (no file) as parsed from a
/// model file, down to every coefficient on every cell.
#[test]
fn built_from_parts_equals_parsed() {
    let parsed = parse_model(TEXT, "small.toml").unwrap();
    let mut b = TabularAeroBuilder::new();
    b.extrapolate(true);
    b.breakpoints(Axis::Alpha, vec![-0.2, 0.0, 0.4]).unwrap();
    b.breakpoints(Axis::Elevator, vec![-0.4, 0.0, 0.4]).unwrap();
    let cz = b.table("CZ", &[Axis::Alpha], vec![0.6, 0.0, -1.6]).unwrap();
    let cm = b
        .table(
            "CM",
            &[Axis::Elevator, Axis::Alpha],
            vec![0.3, 0.2, 0.1, 0.0, -0.05, -0.1, -0.3, -0.3, -0.3],
        )
        .unwrap();
    b.term(CoeffArray::Cf0, 0, 0, TermSpec::constant(-0.03))
        .unwrap();
    let z = TermSpec {
        beta_poly: vec![1.0, 0.0, -1.0],
        ..TermSpec::table(cz)
    };
    b.term(CoeffArray::Cf0, 2, 0, z).unwrap();
    b.term(CoeffArray::Ct0, 1, 0, TermSpec::table(cm)).unwrap();
    for (array, r, c, x) in [
        (CoeffArray::Cfw, 2, 1, -3.0),
        (CoeffArray::Ctw, 0, 0, -0.4),
        (CoeffArray::Ctw, 1, 1, -5.0),
        (CoeffArray::Ctw, 2, 2, -0.3),
        (CoeffArray::Cfh, 0, 0, 1.0),
        (CoeffArray::Cfh, 1, 3, 0.1),
        (CoeffArray::Cth, 0, 1, -0.05),
        (CoeffArray::Cth, 0, 3, 0.005),
        (CoeffArray::Cth, 2, 3, -0.03),
    ] {
        b.term(array, r, c, TermSpec::constant(x)).unwrap();
    }
    let mass = MassGeometry {
        mass_kg: 9000.0,
        inertia_kgm2: Matrix3::new(
            12000.0, 0.0, 1300.0, 0.0, 75000.0, 0.0, 1300.0, 0.0, 85000.0,
        ),
        wing_area_m2: 27.87,
        span_m: 9.144,
        chord_m: 3.45,
        gravity_mps2: 9.80665,
    };
    let built = Aircraft::from_parts(AircraftParts {
        name: "small".into(),
        mass,
        atmosphere: Atmosphere::UsStandard1976,
        aero: Aero::Tabular(Box::new(b.build().unwrap())),
        cg_m: Vector3::new(0.1, 0.0, 0.0),
        engine: None,
        engine_momentum_kgm2ps: Vector3::zeros(),
    })
    .unwrap();
    assert_eq!(built.mass, parsed.mass);
    assert_eq!(built.cg_m, parsed.cg_m);
    assert_eq!(built.cell_count(), 2);
    for cell in 0..2 {
        for (a, beta) in [(-0.1, 0.0), (0.2, 0.05), (0.5, -0.1)] {
            assert_eq!(
                built.coeffs_in_cell(a, beta, 0.3, cell).unwrap(),
                parsed.coeffs_in_cell(a, beta, 0.3, cell).unwrap()
            );
        }
    }
    // The whole-aircraft checks hold without a file too.
    let bad = AircraftParts {
        name: "bad".into(),
        mass: built.mass.clone(),
        atmosphere: Atmosphere::UsStandard1976,
        aero: Aero::PaperFighter,
        cg_m: Vector3::new(1e308, 0.0, 0.0),
        engine: None,
        engine_momentum_kgm2ps: Vector3::zeros(),
    };
    assert!(Aircraft::from_parts(bad).is_err());
}

/// Products of tables, clamping and wind-axis forces (the parts a JSBSim import uses):
/// values against a direct evaluation, partials against central differences.
#[test]
fn products_clamping_and_wind_axes() {
    let mut b = TabularAeroBuilder::new();
    b.clamp(true).wind_axis_forces(true);
    b.breakpoints(Axis::Alpha, vec![-0.2, 0.0, 0.3, 0.6])
        .unwrap();
    b.breakpoints(Axis::Beta, vec![-0.2, 0.2]).unwrap();
    b.breakpoints(Axis::Mach, vec![0.2, 0.9]).unwrap();
    b.breakpoints(Axis::Elevator, vec![-0.4, 0.0, 0.4]).unwrap();
    let cd = b
        .table("cd", &[Axis::Alpha], vec![0.05, 0.02, 0.1, 0.4])
        .unwrap();
    let lef = b
        .table("lef", &[Axis::Alpha], vec![0.0, 0.0, 0.3, 0.3])
        .unwrap();
    let cl = b
        .table(
            "cl",
            &[Axis::Alpha, Axis::Elevator],
            (0..12).map(|i| 0.1 * i as f64 - 0.3).collect(),
        )
        .unwrap();
    let km = b.table("km", &[Axis::Mach], vec![1.0, 1.3]).unwrap();
    let cy = b.table("cy", &[Axis::Beta], vec![0.2, -0.2]).unwrap();
    // −drag = −(cd + cd·lef), side = cy, −lift = −cl·km.
    b.term(
        CoeffArray::Cf0,
        0,
        0,
        TermSpec {
            scale: -1.0,
            ..TermSpec::table(cd)
        },
    )
    .unwrap();
    b.term(
        CoeffArray::Cf0,
        0,
        0,
        TermSpec {
            scale: -1.0,
            times: vec![lef],
            ..TermSpec::table(cd)
        },
    )
    .unwrap();
    b.term(CoeffArray::Cf0, 1, 0, TermSpec::table(cy)).unwrap();
    b.term(
        CoeffArray::Cf0,
        2,
        0,
        TermSpec {
            scale: -1.0,
            times: vec![km],
            ..TermSpec::table(cl)
        },
    )
    .unwrap();
    b.term(CoeffArray::Cfh, 0, 0, TermSpec::constant(1.0))
        .unwrap();
    // A second control table in one product is refused.
    let mut b2 = b.clone();
    let e = b2
        .term(
            CoeffArray::Cf0,
            2,
            0,
            TermSpec {
                times: vec![cl],
                ..TermSpec::table(cl)
            },
        )
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("at most one table over a control axis"),
        "{e}"
    );
    let t = b.build().unwrap();
    assert!(t.clamps() && t.wind_axis_forces());
    let lin = |xs: &[f64], ys: &[f64], x: f64| {
        let x = x.clamp(xs[0], xs[xs.len() - 1]);
        let i = xs.partition_point(|&b| b <= x).clamp(1, xs.len() - 1) - 1;
        ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])
    };
    let a_bp = [-0.2, 0.0, 0.3, 0.6];
    for &(a, be, m, de) in &[
        (0.1, 0.05, 0.5, 0.1),
        (0.45, -0.1, 0.95, -0.3),
        (0.8, 0.3, 0.1, 0.2),
        (-0.3, -0.25, 0.6, 0.35),
    ] {
        let cell = t.cell_of([0.0, de, 0.0], m);
        let c = t.coeffs(a, be, m, cell, [0.0; 3]).unwrap();
        let cdv = lin(&a_bp, &[0.05, 0.02, 0.1, 0.4], a);
        let lefv = lin(&a_bp, &[0.0, 0.0, 0.3, 0.3], a);
        let row =
            |k: usize| -> Vec<f64> { (0..3).map(|j| (k * 3 + j) as f64 * 0.1 - 0.3).collect() };
        let clv: f64 = {
            let at_de = |k: usize| lin(&[-0.4, 0.0, 0.4], &row(k), de);
            lin(&a_bp, &[at_de(0), at_de(1), at_de(2), at_de(3)], a)
        };
        let kmv = lin(&[0.2, 0.9], &[1.0, 1.3], m);
        let cyv = lin(&[-0.2, 0.2], &[0.2, -0.2], be);
        let wind = [-(cdv + cdv * lefv), cyv, -clv * kmv];
        let (sa, ca) = a.sin_cos();
        let (sb, cb) = be.sin_cos();
        let tw = [
            [ca * cb, -ca * sb, -sa],
            [sb, cb, 0.0],
            [sa * cb, -sa * sb, ca],
        ];
        for r in 0..3 {
            let want: f64 = (0..3).map(|k| tw[r][k] * wind[k]).sum();
            // The model gives C^{f0} + C^{fh}·h with h = (0, 0, δe, 0) on the cell.
            let got = c.cf0[r] + c.cfh[(r, 2)] * de;
            assert!(
                (got - want).abs() < 1e-12,
                "row {r} at {a},{be},{m},{de}: {got} vs {want}"
            );
        }
        // Thrust column stays in body axes.
        assert_eq!(c.cfh[(0, 0)], 1.0);
        // Partials against central differences (away from breakpoints and the clamp).
        let p = t.coeffs_with_partials(a, be, m, cell, [0.0; 3]).unwrap();
        let h = 1e-6;
        for (k, (da, db, dm)) in [(h, 0.0, 0.0), (0.0, h, 0.0), (0.0, 0.0, h)]
            .into_iter()
            .enumerate()
        {
            let hi = t.coeffs(a + da, be + db, m + dm, cell, [0.0; 3]).unwrap();
            let lo = t.coeffs(a - da, be - db, m - dm, cell, [0.0; 3]).unwrap();
            for r in 0..3 {
                let fd = (hi.cf0[r] - lo.cf0[r]) / (2.0 * h);
                assert!(
                    (p[k + 1].cf0[r] - fd).abs() < 1e-6,
                    "d{k} row {r}: {} vs {fd}",
                    p[k + 1].cf0[r]
                );
            }
        }
    }
}

/// A small model built without any file: a CL table over α and an elevator table.
#[test]
fn builds_and_evaluates_a_model_without_a_file() {
    let mut b = TabularAeroBuilder::new();
    b.breakpoints(Axis::Alpha, vec![0.0, 0.2]).unwrap();
    b.breakpoints(Axis::Elevator, vec![-0.4, 0.0, 0.4]).unwrap();
    let cl = b.table("cl", &[Axis::Alpha], vec![0.1, 1.1]).unwrap();
    let cm = b
        .table(
            "cm",
            &[Axis::Alpha, Axis::Elevator],
            vec![0.2, 0.0, -0.2, 0.1, -0.1, -0.3],
        )
        .unwrap();
    b.term(
        CoeffArray::Cf0,
        2,
        0,
        TermSpec {
            scale: -1.0,
            ..TermSpec::table(cl)
        },
    )
    .unwrap();
    b.term(CoeffArray::Ct0, 1, 0, TermSpec::table(cm)).unwrap();
    b.term(CoeffArray::Cfh, 0, 0, TermSpec::constant(1.0))
        .unwrap();
    let t = b.build().unwrap();
    assert_eq!(t.cell_count(), 2);
    let c = t.coeffs(0.1, 0.0, 0.0, 1, [0.0; 3]).unwrap();
    assert!((c.cf0[2] + 0.6).abs() < 1e-12, "{}", c.cf0[2]);
}

/// Each check names its part.
#[test]
fn every_check_names_its_part() {
    let mut b = TabularAeroBuilder::new();
    assert!(matches!(
        b.breakpoints(Axis::Alpha, vec![0.0, 0.0]),
        Err(TableBuildError::Breakpoints { index: Some(1), .. })
    ));
    b.breakpoints(Axis::Alpha, vec![0.0, 0.1]).unwrap();
    assert!(matches!(
        b.table("t", &[Axis::Beta], vec![1.0]),
        Err(TableBuildError::TableAxes { index: Some(0), .. })
    ));
    assert!(matches!(
        b.table("t", &[Axis::Alpha], vec![1.0]),
        Err(TableBuildError::TableValues { .. })
    ));
    let t = b.table("t", &[Axis::Alpha], vec![1.0, f64::NAN]);
    assert!(matches!(t, Err(TableBuildError::TableValues { .. })));
    b.table("u", &[Axis::Alpha], vec![1.0, 2.0]).unwrap();
    let e = b.clone().build().unwrap_err();
    assert_eq!(e, TableBuildError::Unused { table: "u".into() });
    assert!(e.to_string().contains("`u`"));
    assert!(matches!(
        b.term(CoeffArray::Cfw, 3, 0, TermSpec::constant(1.0)),
        Err(TableBuildError::Term { .. })
    ));
}
