//! Aircraft model files (TOML, formats 1 and 2, documented in docs/model-format.md): mass
//! properties, geometry, environment and the coefficient elements, each a constant, a named
//! table or (format 2) a sum of terms; format 2 adds the CG, an atmosphere, an engine, control
//! axes and extrapolation (`file_parts.rs`). Errors name the file, the field and what was expected.

use nalgebra::Matrix3;
use toml::{Table, Value};

use super::aircraft::{Aero, Aircraft, AircraftParts};
use super::coeffs::ModelError;
use super::file_ctx::Ctx;
pub use super::file_ctx::ModelFileError;
use super::file_parts;
use super::mass::MassGeometry;
use super::table::{TabularAero, BREAKPOINT_KEYS, FORMAT1_AXES};
use super::table_builder::{Axis, CoeffArray, TableBuildError, TabularAeroBuilder};

/// The newest model-file format this crate reads (it reads every older one too).
pub const MODEL_FORMAT: i64 = 2;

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
    let root: Table = text
        .parse()
        .map_err(|e: toml::de::Error| ModelFileError::Toml {
            file: file.to_string(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
    let format = match root.get("format") {
        Some(Value::Integer(f @ 1..=MODEL_FORMAT)) => *f,
        other => {
            let cx = Ctx { file, format: 1 };
            let missing = if other.is_none() { " (missing)" } else { "" };
            return Err(cx.err(
                "format",
                format!("the integer 1 or {MODEL_FORMAT}{missing}"),
            ));
        }
    };
    let cx = Ctx { file, format };
    let v2 = format >= 2;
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
            "engine",
        ][..if v2 { 9 } else { 8 }],
    )?;
    let atmosphere = file_parts::atmosphere(&cx, env)?;
    let mass = mass_geometry(&cx, mass_t, geo, env)?;
    let aero = tabular_aero(&cx, &root, v2)?;
    let engine = match root.get("engine") {
        Some(v) => Some(file_parts::engine(&cx, v)?),
        None => None,
    };
    let cg_m = match geo.get("cg_m") {
        Some(v) => file_parts::vector3(&cx, v, "geometry.cg_m")?,
        None => nalgebra::Vector3::zeros(),
    };
    let (engine, engine_momentum_kgm2ps) = match engine {
        Some((e, h)) => (Some(e), h),
        None => (None, nalgebra::Vector3::zeros()),
    };
    let mut ac = Aircraft::from_parts(AircraftParts {
        name,
        mass,
        atmosphere,
        aero: Aero::Tabular(Box::new(aero)),
        cg_m,
        engine,
        engine_momentum_kgm2ps,
    })
    .map_err(|e| builder_error(&cx, e))?;
    ac.source_text = Some(text.to_string());
    Ok(ac)
}

/// The aircraft builder's error as a model-file error naming the file's field.
fn builder_error(cx: &Ctx<'_>, e: ModelError) -> ModelFileError {
    match e {
        ModelError::Invalid { field, expected } => {
            let section = match field.as_str() {
                "mass_kg" | "inertia_kgm2" => "mass",
                "air_density_kgpm3" | "gravity_mps2" | "speed_of_sound_mps" | "atmosphere" => {
                    "environment"
                }
                "engine_momentum_kgm2ps" => {
                    return cx.err("engine.angular_momentum_kgm2ps", expected)
                }
                _ => "geometry",
            };
            cx.err(format!("{section}.{field}"), expected)
        }
        other => cx.err("mass", other.to_string()),
    }
}

/// `[mass]`, and the numbers of `[geometry]` and `[environment]` (the air comes from the
/// atmosphere, in [`Aircraft::from_parts`]).
fn mass_geometry(
    cx: &Ctx<'_>,
    mass_t: &Table,
    geo: &Table,
    env: &Table,
) -> Result<MassGeometry, ModelFileError> {
    cx.known_keys(mass_t, "mass", &["mass_kg", "inertia_kgm2"])?;
    cx.known_keys(
        geo,
        "geometry",
        &["wing_area_m2", "span_m", "chord_m", "cg_m"][..if cx.format >= 2 { 4 } else { 3 }],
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
    Ok(MassGeometry {
        mass_kg: cx.num_field(mass_t, "mass_kg", "mass")?,
        inertia_kgm2: j,
        wing_area_m2: cx.num_field(geo, "wing_area_m2", "geometry")?,
        span_m: cx.num_field(geo, "span_m", "geometry")?,
        chord_m: cx.num_field(geo, "chord_m", "geometry")?,
        gravity_mps2: cx.num_field(env, "gravity_mps2", "environment")?,
    })
}

/// The field of a model file a builder's error is about.
fn field_of(e: &TableBuildError) -> String {
    let idx = |i: &Option<usize>| i.map_or(String::new(), |i| format!("[{i}]"));
    match e {
        TableBuildError::Breakpoints { axis, index, .. } => {
            format!("breakpoints.{}{}", axis.breakpoint_key(), idx(index))
        }
        TableBuildError::TableAxes { table, index, .. } => {
            format!("tables.{table}.axes{}", idx(index))
        }
        TableBuildError::TableValues { table, .. } => format!("tables.{table}.values"),
        TableBuildError::Term {
            array, row, col, ..
        } => {
            if array.shape().1 == 1 {
                format!("aero.{}[{row}]", array.name())
            } else {
                format!("aero.{}[{row}][{col}]", array.name())
            }
        }
        TableBuildError::Unused { table } => format!("tables.{table}"),
    }
}

/// The `[breakpoints]`, `[tables]` and `[aero]` sections read into the builder, which checks
/// them; its errors are given the field they are about.
fn tabular_aero(cx: &Ctx<'_>, root: &Table, v2: bool) -> Result<TabularAero, ModelFileError> {
    let build_err = |e: TableBuildError| cx.err(field_of(&e), e.expected());
    let axis_ok = |ax: Axis| v2 || (ax as usize) < FORMAT1_AXES || ax == Axis::Mach;
    let mut b = TabularAeroBuilder::new();
    breakpoints(cx, root, &mut b, &axis_ok, &build_err)?;
    tables(cx, root, &mut b, &axis_ok, &build_err)?;
    aero(cx, root, &mut b)?;
    b.build().map_err(build_err)
}

/// `[breakpoints]` into the builder (the axes the file's format knows).
fn breakpoints(
    cx: &Ctx<'_>,
    root: &Table,
    b: &mut TabularAeroBuilder,
    axis_ok: &dyn Fn(Axis) -> bool,
    build_err: &dyn Fn(TableBuildError) -> ModelFileError,
) -> Result<(), ModelFileError> {
    if let Some(bp_v) = root.get("breakpoints") {
        let Value::Table(bp_t) = bp_v else {
            return Err(cx.err("breakpoints", "a table"));
        };
        let keys: Vec<&str> = Axis::ALL
            .into_iter()
            .filter(|&a| axis_ok(a))
            .map(Axis::breakpoint_key)
            .chain((cx.format >= 2).then_some("extrapolate"))
            .chain((cx.format >= 2).then_some("clamp"))
            .chain((cx.format >= 2).then_some("data_range"))
            .chain((cx.format >= 2).then_some("jumps"))
            .chain((cx.format >= 2).then_some("schedules"))
            .collect();
        cx.known_keys(bp_t, "breakpoints", &keys)?;
        if let Some(v) = bp_t.get("extrapolate") {
            let on = v
                .as_bool()
                .ok_or_else(|| cx.err("breakpoints.extrapolate", "true or false"))?;
            b.extrapolate(on);
        }
        if let Some(v) = bp_t.get("clamp") {
            let on = v
                .as_bool()
                .ok_or_else(|| cx.err("breakpoints.clamp", "true or false"))?;
            if on && bp_t.get("extrapolate").and_then(Value::as_bool) == Some(true) {
                return Err(cx.err(
                    "breakpoints.clamp",
                    "false when `extrapolate = true` (tables either clamp or extrapolate)",
                ));
            }
            b.clamp(on);
        }
        file_parts::data_ranges_and_jumps(cx, bp_t, b)?;
        file_parts::schedules(cx, bp_t, b)?;
        for axis in Axis::ALL {
            let Some(v) = bp_t.get(axis.breakpoint_key()) else {
                continue;
            };
            let field = format!("breakpoints.{}", axis.breakpoint_key());
            let arr = cx.array(v, &field, None)?;
            let mut xs = Vec::with_capacity(arr.len());
            for (i, x) in arr.iter().enumerate() {
                xs.push(cx.number(x, &format!("{field}[{i}]"))?);
            }
            b.breakpoints(axis, xs).map_err(build_err)?;
        }
    }
    Ok(())
}

/// `[tables]` into the builder: each table's axes checked, its nested values read.
fn tables(
    cx: &Ctx<'_>,
    root: &Table,
    b: &mut TabularAeroBuilder,
    axis_ok: &dyn Fn(Axis) -> bool,
    build_err: &dyn Fn(TableBuildError) -> ModelFileError,
) -> Result<(), ModelFileError> {
    if let Some(tv) = root.get("tables") {
        let Value::Table(tt) = tv else {
            return Err(cx.err("tables", "a table of named tables"));
        };
        let names: Vec<String> = Axis::ALL
            .into_iter()
            .filter(|&a| axis_ok(a))
            .map(|a| format!("\"{}\"", a.name()))
            .collect();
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
                    format!("one to three of {}", names.join(", ")),
                ));
            }
            let mut axes = Vec::new();
            for (i, a) in axes_arr.iter().enumerate() {
                let ax = match a {
                    Value::String(s) => Axis::from_name(s).filter(|&a| axis_ok(a)),
                    _ => None,
                }
                .ok_or_else(|| {
                    cx.err(
                        format!("{path}.axes[{i}]"),
                        format!("one of {}", names.join(", ")),
                    )
                })?;
                axes.push(ax);
            }
            let shape = b.table_shape(tname, &axes).map_err(build_err)?;
            let values_v = body.get("values").ok_or_else(|| {
                cx.err(
                    format!("{path}.values"),
                    "a nested array of numbers (missing)",
                )
            })?;
            let mut values = Vec::with_capacity(shape.iter().product());
            let ax_idx: Vec<usize> = axes.iter().map(|&a| a as usize).collect();
            flatten(
                cx,
                values_v,
                &shape,
                &ax_idx,
                &format!("{path}.values"),
                &mut values,
            )?;
            b.table(tname, &axes, values).map_err(build_err)?;
        }
    }
    Ok(())
}

/// `[aero]`: every element of the six arrays, each a sum of terms, into the builder.
fn aero(cx: &Ctx<'_>, root: &Table, b: &mut TabularAeroBuilder) -> Result<(), ModelFileError> {
    let aero_t = cx.table(root, "aero", "")?;
    for key in aero_t.keys() {
        let format2 = cx.format >= 2
            && (key == "force_axes" || CoeffArray::ALL.iter().any(|a| a.name() == key));
        let format1 = CoeffArray::ALL
            .iter()
            .any(|a| !a.is_quadratic() && a.name() == key);
        if !format2 && !format1 {
            let expected = if cx.format >= 2 {
                "one of cf0, ct0, cfw, ctw, cfh, cth, cfhh, cthh, force_axes"
            } else {
                "one of cf0, ct0, cfw, ctw, cfh, cth (cfhh, cthh and force_axes: format = 2)"
            };
            return Err(cx.err(format!("aero.{key}"), expected));
        }
    }
    if let Some(v) = aero_t.get("force_axes") {
        match v.as_str() {
            Some("body") => b.wind_axis_forces(false),
            Some("wind") => b.wind_axis_forces(true),
            _ => {
                return Err(cx.err(
                    "aero.force_axes",
                    "\"body\" or \"wind\" (rows −drag, side, −lift)",
                ))
            }
        };
    }
    for array in CoeffArray::ALL {
        let (nr, nc) = array.shape();
        let field = format!("aero.{}", array.name());
        // The quadratic arrays are optional (format 2; checked above).
        if array.is_quadratic() && !aero_t.contains_key(array.name()) {
            continue;
        }
        let v = aero_t.get(array.name()).ok_or_else(|| {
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
            let entries: Vec<(usize, &Value, String)> = if nc == 1 {
                vec![(0, row, format!("{field}[{r}]"))]
            } else {
                let f = format!("{field}[{r}]");
                cx.array(row, &f, Some(nc))?
                    .iter()
                    .enumerate()
                    .map(|(c, x)| (c, x, format!("{f}[{c}]")))
                    .collect()
            };
            for (c, entry, cfield) in entries {
                for t in file_parts::element(cx, entry, &cfield, b)? {
                    b.term(array, r, c, t)
                        .map_err(|e| cx.err(&cfield, e.expected()))?;
                }
            }
        }
    }
    Ok(())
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
