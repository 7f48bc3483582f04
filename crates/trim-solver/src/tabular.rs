//! Aircraft model files (TOML): mass properties, geometry and aero coefficients, each
//! coefficient element either a constant or a named table over breakpoints in α, β and
//! optionally Mach, interpolated multilinearly. Tables never extrapolate: a query outside the
//! breakpoints is an error naming the table and the axis.
//!
//! The format is documented in `docs/model-format.md`; `fixtures/aircraft/paper-fighter-tabular.toml`
//! is a complete example (the built-in fighter tabulated by [`tabulate_paper_fighter`]).

use std::fmt::Write as _;

use nalgebra::{Matrix3, Matrix3x4, Vector3};
use toml::{Table, Value};

use crate::model::{paper_fighter_coeffs, Aero, AeroCoeffs, Aircraft, MassGeometry, ModelError};

/// The format version this crate reads and writes.
pub const MODEL_FORMAT: i64 = 1;

const AXES: [&str; 3] = ["alpha", "beta", "mach"];
const BREAKPOINT_KEYS: [&str; 3] = ["alpha_rad", "beta_rad", "mach"];

/// The 48 coefficient elements in a fixed order: cf0, ct0 (3 each), cfw, ctw (3×3 row-major),
/// cfh, cth (3×4 row-major).
const COEFF_SHAPES: [(&str, usize, usize); 6] = [
    ("cf0", 3, 1),
    ("ct0", 3, 1),
    ("cfw", 3, 3),
    ("ctw", 3, 3),
    ("cfh", 3, 4),
    ("cth", 3, 4),
];
const N_ELEMS: usize = 48;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Elem {
    Const(f64),
    Table(usize),
}

#[derive(Debug, Clone, PartialEq)]
struct Table1 {
    name: String,
    /// Indices into [`AXES`], in the order of `values`' nesting (first = outermost).
    axes: Vec<usize>,
    /// Row-major values, last axis fastest.
    values: Vec<f64>,
}

/// Coefficients given as constants and tables over breakpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct TabularAero {
    breakpoints: [Option<Vec<f64>>; 3],
    elems: [Elem; N_ELEMS],
    tables: Vec<Table1>,
    /// For each axis, the first table that uses it (for error messages and range checks).
    axis_user: [Option<usize>; 3],
}

/// A model file that could not be read; names the file, the field and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The path.
        file: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not TOML.
    #[error("{file}: not valid TOML: {message}")]
    Toml {
        /// The path.
        file: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A field missing or of the wrong shape.
    #[error("{file}: field `{field}`: expected {expected}")]
    Field {
        /// The path.
        file: String,
        /// Dotted path of the field.
        field: String,
        /// What was expected.
        expected: String,
    },
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err(&self, field: impl Into<String>, expected: impl Into<String>) -> ModelFileError {
        ModelFileError::Field {
            file: self.file.to_string(),
            field: field.into(),
            expected: expected.into(),
        }
    }

    fn table<'t>(&self, t: &'t Table, key: &str, path: &str) -> Result<&'t Table, ModelFileError> {
        match t.get(key) {
            Some(Value::Table(x)) => Ok(x),
            Some(_) => Err(self.err(join(path, key), "a table")),
            None => Err(self.err(join(path, key), "a table (missing)")),
        }
    }

    fn number(&self, v: &Value, field: &str) -> Result<f64, ModelFileError> {
        let x = match v {
            Value::Float(f) => *f,
            Value::Integer(i) => *i as f64,
            _ => return Err(self.err(field, "a number")),
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(field, "a finite number"))
        }
    }

    fn num_field(&self, t: &Table, key: &str, path: &str) -> Result<f64, ModelFileError> {
        match t.get(key) {
            Some(v) => self.number(v, &join(path, key)),
            None => Err(self.err(join(path, key), "a number (missing)")),
        }
    }

    fn array<'t>(
        &self,
        v: &'t Value,
        field: &str,
        len: Option<usize>,
    ) -> Result<&'t [Value], ModelFileError> {
        match v {
            Value::Array(a) => match len {
                Some(n) if a.len() != n => {
                    Err(self.err(field, format!("an array of {n} entries, found {}", a.len())))
                }
                _ => Ok(a),
            },
            _ => Err(self.err(
                field,
                match len {
                    Some(n) => format!("an array of {n} entries"),
                    None => "an array".to_string(),
                },
            )),
        }
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl TabularAero {
    /// Whether any table has a Mach axis.
    pub fn is_mach_dependent(&self) -> bool {
        self.axis_user[2].is_some()
    }

    /// Coefficients at (α, β, M) by multilinear interpolation.
    pub fn coeffs(&self, alpha: f64, beta: f64, mach: f64) -> Result<AeroCoeffs, ModelError> {
        let q = [alpha, beta, mach];
        // Interval index and weight along each axis that some table uses.
        let mut loc = [(0usize, 0.0f64); 3];
        for ax in 0..3 {
            let (Some(user), Some(bp)) = (self.axis_user[ax], &self.breakpoints[ax]) else {
                continue;
            };
            let x = q[ax];
            let (lo, hi) = (bp[0], bp[bp.len() - 1]);
            if !(x >= lo && x <= hi) {
                return Err(ModelError::OutOfRange {
                    table: self.tables[user].name.clone(),
                    axis: AXES[ax],
                    value: x,
                    min: lo,
                    max: hi,
                });
            }
            if bp.len() == 1 {
                loc[ax] = (0, 0.0);
                continue;
            }
            let i = bp.partition_point(|&b| b <= x).clamp(1, bp.len() - 1) - 1;
            loc[ax] = (i, (x - bp[i]) / (bp[i + 1] - bp[i]));
        }
        let mut out = [0.0; N_ELEMS];
        for (o, e) in out.iter_mut().zip(&self.elems) {
            *o = match *e {
                Elem::Const(c) => c,
                Elem::Table(t) => self.interp(&self.tables[t], &loc),
            };
        }
        Ok(unpack(&out))
    }

    fn interp(&self, t: &Table1, loc: &[(usize, f64); 3]) -> f64 {
        let d = t.axes.len();
        let mut sum = 0.0;
        for corner in 0..(1usize << d) {
            let mut w = 1.0;
            let mut flat = 0usize;
            for (k, &ax) in t.axes.iter().enumerate() {
                let n = self.breakpoints[ax].as_ref().map_or(1, Vec::len);
                let (i, f) = loc[ax];
                let up = (corner >> k) & 1 == 1;
                let idx = if up { (i + 1).min(n - 1) } else { i };
                w *= if up { f } else { 1.0 - f };
                flat = flat * n + idx;
            }
            if w != 0.0 {
                sum += w * t.values[flat];
            }
        }
        sum
    }
}

fn unpack(x: &[f64; N_ELEMS]) -> AeroCoeffs {
    AeroCoeffs {
        cf0: Vector3::new(x[0], x[1], x[2]),
        ct0: Vector3::new(x[3], x[4], x[5]),
        cfw: Matrix3::from_row_slice(&x[6..15]),
        ctw: Matrix3::from_row_slice(&x[15..24]),
        cfh: Matrix3x4::from_row_slice(&x[24..36]),
        cth: Matrix3x4::from_row_slice(&x[36..48]),
    }
}

/// Reads a model file from disk.
pub fn load_model_file(path: &std::path::Path) -> Result<Aircraft, ModelFileError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ModelFileError::Io {
        file: file.clone(),
        source,
    })?;
    parse_model(&text, &file)
}

/// Parses a model file's text; `file` names it in errors.
pub fn parse_model(text: &str, file: &str) -> Result<Aircraft, ModelFileError> {
    let cx = Ctx { file };
    let root: Table = text
        .parse()
        .map_err(|e: toml::de::Error| ModelFileError::Toml {
            file: file.to_string(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
    match root.get("format") {
        Some(Value::Integer(MODEL_FORMAT)) => {}
        Some(_) => return Err(cx.err("format", format!("the integer {MODEL_FORMAT}"))),
        None => return Err(cx.err("format", format!("the integer {MODEL_FORMAT} (missing)"))),
    }
    let name = match root.get("name") {
        Some(Value::String(s)) if !s.is_empty() => s.clone(),
        _ => return Err(cx.err("name", "a non-empty string")),
    };

    let mass_t = cx.table(&root, "mass", "")?;
    let geo = cx.table(&root, "geometry", "")?;
    let env = cx.table(&root, "environment", "")?;
    let inertia_v = mass_t
        .get("inertia_kgm2")
        .ok_or_else(|| cx.err("mass.inertia_kgm2", "a 3×3 array of numbers (missing)"))?;
    let rows = cx.array(inertia_v, "mass.inertia_kgm2", Some(3))?;
    let mut j = Matrix3::zeros();
    for (r, row) in rows.iter().enumerate() {
        let field = format!("mass.inertia_kgm2[{r}]");
        for (c, v) in cx.array(row, &field, Some(3))?.iter().enumerate() {
            j[(r, c)] = cx.number(v, &format!("{field}[{c}]"))?;
        }
    }
    let mass = MassGeometry {
        mass_kg: cx.num_field(mass_t, "mass_kg", "mass")?,
        inertia_kgm2: j,
        wing_area_m2: cx.num_field(geo, "wing_area_m2", "geometry")?,
        span_m: cx.num_field(geo, "span_m", "geometry")?,
        chord_m: cx.num_field(geo, "chord_m", "geometry")?,
        air_density_kgpm3: cx.num_field(env, "air_density_kgpm3", "environment")?,
        gravity_mps2: cx.num_field(env, "gravity_mps2", "environment")?,
        speed_of_sound_mps: match env.get("speed_of_sound_mps") {
            Some(v) => cx.number(v, "environment.speed_of_sound_mps")?,
            None => 340.29,
        },
    };
    mass.validate().map_err(|e| match e {
        ModelError::Invalid { field, expected } => {
            let section = match field.as_str() {
                "mass_kg" | "inertia_kgm2" => "mass",
                "air_density_kgpm3" | "gravity_mps2" | "speed_of_sound_mps" => "environment",
                _ => "geometry",
            };
            cx.err(format!("{section}.{field}"), expected)
        }
        other => cx.err("mass", other.to_string()),
    })?;

    // Breakpoints: strictly increasing finite lists.
    let mut breakpoints: [Option<Vec<f64>>; 3] = [None, None, None];
    if let Some(bp_v) = root.get("breakpoints") {
        let Value::Table(bp_t) = bp_v else {
            return Err(cx.err("breakpoints", "a table"));
        };
        for key in bp_t.keys() {
            if !BREAKPOINT_KEYS.contains(&key.as_str()) {
                return Err(cx.err(
                    format!("breakpoints.{key}"),
                    "one of alpha_rad, beta_rad, mach",
                ));
            }
        }
        for (ax, key) in BREAKPOINT_KEYS.iter().enumerate() {
            let Some(v) = bp_t.get(*key) else { continue };
            let field = format!("breakpoints.{key}");
            let arr = cx.array(v, &field, None)?;
            if arr.is_empty() {
                return Err(cx.err(field, "a non-empty array"));
            }
            let mut xs = Vec::with_capacity(arr.len());
            for (i, x) in arr.iter().enumerate() {
                xs.push(cx.number(x, &format!("{field}[{i}]"))?);
            }
            if let Some(i) = xs.windows(2).position(|w| w[1] <= w[0]) {
                return Err(cx.err(
                    format!("{field}[{}]", i + 1),
                    format!(
                        "strictly increasing breakpoints ({} follows {})",
                        xs[i + 1],
                        xs[i]
                    ),
                ));
            }
            breakpoints[ax] = Some(xs);
        }
    }

    // Tables.
    let mut tables = Vec::new();
    let mut table_index = std::collections::BTreeMap::new();
    if let Some(tv) = root.get("tables") {
        let Value::Table(tt) = tv else {
            return Err(cx.err("tables", "a table of named tables"));
        };
        for (tname, body) in tt {
            let path = format!("tables.{tname}");
            let Value::Table(body) = body else {
                return Err(cx.err(path, "a table with `axes` and `values`"));
            };
            let axes_v = body
                .get("axes")
                .ok_or_else(|| cx.err(format!("{path}.axes"), "a list of axis names (missing)"))?;
            let axes_arr = cx.array(axes_v, &format!("{path}.axes"), None)?;
            if axes_arr.is_empty() || axes_arr.len() > 3 {
                return Err(cx.err(
                    format!("{path}.axes"),
                    "one to three of \"alpha\", \"beta\", \"mach\"",
                ));
            }
            let mut axes = Vec::new();
            for (i, a) in axes_arr.iter().enumerate() {
                let field = format!("{path}.axes[{i}]");
                let ax = match a {
                    Value::String(s) => AXES.iter().position(|n| n == s),
                    _ => None,
                }
                .ok_or_else(|| cx.err(&field, "\"alpha\", \"beta\" or \"mach\""))?;
                if axes.contains(&ax) {
                    return Err(cx.err(field, "each axis at most once"));
                }
                if breakpoints[ax].is_none() {
                    return Err(cx.err(
                        field,
                        format!(
                            "an axis with breakpoints (add breakpoints.{})",
                            BREAKPOINT_KEYS[ax]
                        ),
                    ));
                }
                axes.push(ax);
            }
            let shape: Vec<usize> = axes
                .iter()
                .map(|&ax| breakpoints[ax].as_ref().map_or(0, Vec::len))
                .collect();
            let values_v = body.get("values").ok_or_else(|| {
                cx.err(
                    format!("{path}.values"),
                    "a nested array of numbers (missing)",
                )
            })?;
            let mut values = Vec::with_capacity(shape.iter().product());
            flatten(
                &cx,
                values_v,
                &shape,
                &axes,
                &format!("{path}.values"),
                &mut values,
            )?;
            table_index.insert(tname.clone(), tables.len());
            tables.push(Table1 {
                name: tname.clone(),
                axes,
                values,
            });
        }
    }

    // Coefficients.
    let aero_t = cx.table(&root, "aero", "")?;
    for key in aero_t.keys() {
        if !COEFF_SHAPES.iter().any(|(k, _, _)| k == key) {
            return Err(cx.err(format!("aero.{key}"), "one of cf0, ct0, cfw, ctw, cfh, cth"));
        }
    }
    let mut elems = [Elem::Const(0.0); N_ELEMS];
    let mut used = vec![false; tables.len()];
    let mut k = 0;
    for (key, nr, nc) in COEFF_SHAPES {
        let field = format!("aero.{key}");
        let v = aero_t.get(key).ok_or_else(|| {
            cx.err(
                &field,
                if nc == 1 {
                    "an array of 3 entries (missing)".to_string()
                } else {
                    format!("a {nr}×{nc} array (missing)")
                },
            )
        })?;
        let rows = cx.array(v, &field, Some(nr))?;
        for (r, row) in rows.iter().enumerate() {
            let cells: Vec<(&Value, String)> = if nc == 1 {
                vec![(row, format!("{field}[{r}]"))]
            } else {
                let f = format!("{field}[{r}]");
                cx.array(row, &f, Some(nc))?
                    .iter()
                    .enumerate()
                    .map(|(c, x)| (x, format!("{f}[{c}]")))
                    .collect()
            };
            for (cell, cfield) in cells {
                elems[k] = match cell {
                    Value::String(s) => {
                        let t = *table_index.get(s).ok_or_else(|| {
                            cx.err(&cfield, format!("a number or the name of a table under [tables] (no table `{s}`)"))
                        })?;
                        used[t] = true;
                        Elem::Table(t)
                    }
                    other => Elem::Const(cx.number(other, &cfield).map_err(|_| {
                        cx.err(&cfield, "a number or the name of a table under [tables]")
                    })?),
                };
                k += 1;
            }
        }
    }
    if let Some(t) = used.iter().position(|u| !u) {
        return Err(cx.err(
            format!("tables.{}", tables[t].name),
            "a table that some aero coefficient uses",
        ));
    }
    let mut axis_user = [None; 3];
    for (ti, t) in tables.iter().enumerate() {
        for &ax in &t.axes {
            axis_user[ax].get_or_insert(ti);
        }
    }
    Ok(Aircraft {
        name,
        mass,
        aero: Aero::Tabular(Box::new(TabularAero {
            breakpoints,
            elems,
            tables,
            axis_user,
        })),
        source_text: Some(text.to_string()),
    })
}

fn flatten(
    cx: &Ctx<'_>,
    v: &Value,
    shape: &[usize],
    axes: &[usize],
    field: &str,
    out: &mut Vec<f64>,
) -> Result<(), ModelFileError> {
    let Some((&n, rest)) = shape.split_first() else {
        out.push(cx.number(v, field)?);
        return Ok(());
    };
    let arr = cx.array(v, field, None)?;
    if arr.len() != n {
        return Err(cx.err(
            field,
            format!(
                "{n} entries, one per breakpoint of {} (found {})",
                BREAKPOINT_KEYS[axes[0]],
                arr.len()
            ),
        ));
    }
    for (i, x) in arr.iter().enumerate() {
        flatten(cx, x, rest, &axes[1..], &format!("{field}[{i}]"), out)?;
    }
    Ok(())
}

/// Writes the built-in paper fighter (eqs 28–37) as a model file over the given breakpoints.
/// The committed `fixtures/aircraft/paper-fighter-tabular.toml` is this function's output for
/// [`PAPER_TABLE_ALPHA`] and [`PAPER_TABLE_BETA`]; a test keeps the two in step.
pub fn tabulate_paper_fighter(alpha: &[f64], beta: &[f64]) -> String {
    let m = MassGeometry::paper_fighter();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# The paper's Section VI fighter (eqs 28-37) tabulated over alpha and beta.\n\
         # Written by trim_solver::tabular::tabulate_paper_fighter; format: docs/model-format.md.\n\
         format = {MODEL_FORMAT}\nname = \"paper-fighter-tabular\"\n"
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
        m.air_density_kgpm3, m.gravity_mps2, m.speed_of_sound_mps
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

#[cfg(test)]
mod tests {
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
             regenerate it with `cargo run -p trim-solver --example tabulate_paper_fighter > fixtures/aircraft/paper-fighter-tabular.toml`"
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
        let mini = r#"
format = 1
name = "mini"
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
[breakpoints]
alpha_rad = [0, 0.1, 0.2]
[tables.t]
axes = ["alpha"]
values = [1, 2]
[aero]
cf0 = ["t", 0, 0]
ct0 = [0, 0, 0]
cfw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
ctw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
cfh = [[1, 0, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]]
cth = [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
"#;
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

    #[test]
    fn mach_axis_interpolates() {
        let text = r#"
format = 1
name = "mach"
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
alpha_rad = [0, 1]
mach = [0, 1, 2]
[tables.t]
axes = ["mach", "alpha"]
values = [[0, 1], [10, 11], [20, 21]]
[aero]
cf0 = ["t", 0, 0]
ct0 = [0, 0, 0]
cfw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
ctw = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
cfh = [[1, 0, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]]
cth = [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
"#;
        let ac = parse_model(text, "m.toml").unwrap();
        assert!(ac.is_mach_dependent());
        let c = ac.coeffs(0.5, 0.0, 1.5).unwrap();
        assert!((c.cf0.x - 15.5).abs() < 1e-12, "{}", c.cf0.x);
        assert!(ac.coeffs(0.5, 0.0, 2.5).is_err());
    }
}
