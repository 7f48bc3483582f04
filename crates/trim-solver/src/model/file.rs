//! Aircraft model files (TOML, format documented in docs/model-format.md): mass properties,
//! geometry, environment and the coefficient elements, each a constant or a named table.
//! Errors name the file, the field and what was expected.

use nalgebra::Matrix3;
use toml::{Table, Value};

use super::aircraft::{Aero, Aircraft};
use super::coeffs::ModelError;
use super::mass::MassGeometry;
use super::table::{Elem, Table1, TabularAero, AXES, BREAKPOINT_KEYS, COEFF_SHAPES, N_ELEMS};

/// The format version this crate reads and writes.
pub const MODEL_FORMAT: i64 = 1;

/// A model file that could not be read; names the file, the field and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The file could not be read.
    #[error("{file}: cannot read")]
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
    /// An error naming the first key of `t` that is not in `allowed`.
    fn known_keys(&self, t: &Table, path: &str, allowed: &[&str]) -> Result<(), ModelFileError> {
        match t.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.err(
                join(path, k),
                format!("one of {} (unknown key)", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }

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
    // A misspelt key must not fall back to a default silently (`speed_of_sound` for
    // `speed_of_sound_mps`).
    cx.known_keys(
        &root,
        "",
        &[
            "format",
            "name",
            "mass",
            "geometry",
            "environment",
            "breakpoints",
            "tables",
            "aero",
        ],
    )?;
    cx.known_keys(mass_t, "mass", &["mass_kg", "inertia_kgm2"])?;
    cx.known_keys(geo, "geometry", &["wing_area_m2", "span_m", "chord_m"])?;
    cx.known_keys(
        env,
        "environment",
        &["air_density_kgpm3", "gravity_mps2", "speed_of_sound_mps"],
    )?;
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
    Ok(Aircraft {
        name,
        mass,
        aero: Aero::Tabular(Box::new(TabularAero::new(breakpoints, elems, tables))),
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
