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
        air_density_kgpm3: 0.0,
        gravity_mps2: 9.80665,
        speed_of_sound_mps: 0.0,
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
