//! The built-in paper fighter written out as a model file (the committed
//! `fixtures/aircraft/paper-fighter-tabular.toml`).

use std::fmt::Write as _;

use nalgebra::{Matrix3, Matrix3x4};

use super::atmosphere::Air;
use super::mass::MassGeometry;
use super::paper::paper_fighter_coeffs;

/// Writes the built-in paper fighter (eqs 28–37) as a model file over the given breakpoints.
/// The committed `fixtures/aircraft/paper-fighter-tabular.toml` is this function's output for
/// [`paper_table_alpha`] and [`paper_table_beta`]; a test keeps the two in step.
///
/// One piece: the model file written section by section in the file's own order; the length is
/// the file's.
pub fn tabulate_paper_fighter(alpha: &[f64], beta: &[f64]) -> String {
    let m = MassGeometry::paper_fighter();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# The paper's Section VI fighter (eqs 28-37) tabulated over alpha and beta.\n\
         # Written by trim_model::tabulate_paper_fighter; format: docs/model-format.md.\n\
         format = 1\nname = \"paper-fighter-tabular\"\n"
    );
    let j = m.inertia_kgm2;
    let _ = writeln!(s, "[mass]\nmass_kg = {:?}", m.mass_kg);
    let _ = writeln!(
        s,
        "inertia_kgm2 = [\n  [{:?}, {:?}, {:?}],\n  [{:?}, {:?}, {:?}],\n  [{:?}, {:?}, {:?}],\n]\n",
        j[(0, 0)], j[(0, 1)], j[(0, 2)], j[(1, 0)], j[(1, 1)], j[(1, 2)], j[(2, 0)], j[(2, 1)], j[(2, 2)]
    );
    let _ = writeln!(
        s,
        "[geometry]\nwing_area_m2 = {:?}\nspan_m = {:?}\nchord_m = {:?}\n",
        m.wing_area_m2, m.span_m, m.chord_m
    );
    let _ = writeln!(
        s,
        "[environment]\nair_density_kgpm3 = {:?}\ngravity_mps2 = {:?}\nspeed_of_sound_mps = {:?}\n",
        Air::PAPER_FIGHTER.density_kgpm3,
        m.gravity_mps2,
        Air::PAPER_FIGHTER.speed_of_sound_mps
    );
    let list = |xs: &[f64]| {
        xs.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        s,
        "[breakpoints]\nalpha_rad = [{}]\nbeta_rad = [{}]\n",
        list(alpha),
        list(beta)
    );
    let c0 = paper_fighter_coeffs(0.0, 0.0);
    let mat = |mrows: Vec<Vec<f64>>| {
        let rows: Vec<String> = mrows.iter().map(|r| format!("[{}]", list(r))).collect();
        format!("[{}]", rows.join(", "))
    };
    let rows3 = |m: &Matrix3<f64>| {
        (0..3)
            .map(|r| (0..3).map(|c| m[(r, c)]).collect())
            .collect()
    };
    let rows34 = |m: &Matrix3x4<f64>| {
        (0..3)
            .map(|r| (0..4).map(|c| m[(r, c)]).collect())
            .collect()
    };
    let _ = writeln!(
        s,
        "[aero]\ncf0 = [\"cf0_x\", \"cf0_y\", \"cf0_z\"]\nct0 = [\"ct0_x\", \"ct0_y\", \"ct0_z\"]\n\
         cfw = {}\nctw = {}\ncfh = {}\ncth = {}\n",
        mat(rows3(&c0.cfw)),
        mat(rows3(&c0.ctw)),
        mat(rows34(&c0.cfh)),
        mat(rows34(&c0.cth))
    );
    type F = fn(f64, f64) -> f64;
    let two_axis: [(&str, F); 3] = [
        ("cf0_x", |a, b| paper_fighter_coeffs(a, b).cf0.x),
        ("cf0_z", |a, b| paper_fighter_coeffs(a, b).cf0.z),
        ("ct0_y", |a, b| paper_fighter_coeffs(a, b).ct0.y),
    ];
    let beta_only: [(&str, F); 3] = [
        ("cf0_y", |a, b| paper_fighter_coeffs(a, b).cf0.y),
        ("ct0_x", |a, b| paper_fighter_coeffs(a, b).ct0.x),
        ("ct0_z", |a, b| paper_fighter_coeffs(a, b).ct0.z),
    ];
    for (name, f) in two_axis {
        let _ = writeln!(
            s,
            "[tables.{name}]\naxes = [\"alpha\", \"beta\"]\nvalues = ["
        );
        for &a in alpha {
            let row: Vec<f64> = beta.iter().map(|&b| f(a, b)).collect();
            let _ = writeln!(s, "  [{}],", list(&row));
        }
        let _ = writeln!(s, "]\n");
    }
    for (name, f) in beta_only {
        let row: Vec<f64> = beta.iter().map(|&b| f(0.0, b)).collect();
        let _ = writeln!(
            s,
            "[tables.{name}]\naxes = [\"beta\"]\nvalues = [{}]\n",
            list(&row)
        );
    }
    s.truncate(s.trim_end().len());
    s.push('\n');
    s
}

/// α breakpoints of the committed tabular fighter: −0.6 to 1.6 rad in steps of 0.025.
pub fn paper_table_alpha() -> Vec<f64> {
    (0..=88)
        .map(|i| (-600.0 + 25.0 * i as f64) / 1000.0)
        .collect()
}

/// β breakpoints of the committed tabular fighter: −0.6 to 0.6 rad in steps of 0.025.
pub fn paper_table_beta() -> Vec<f64> {
    (0..=48)
        .map(|i| (-600.0 + 25.0 * i as f64) / 1000.0)
        .collect()
}

/// Step of both breakpoint lists, for the interpolation error bound.
pub const PAPER_TABLE_STEP: f64 = 0.025;
