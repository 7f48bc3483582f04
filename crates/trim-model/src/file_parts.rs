//! The parts of the model file beyond the mass and the tables (docs/model-format.md), for
//! both formats: coefficient elements and their terms; and what format 2 adds: the atmosphere,
//! elements as sums of terms, vectors, and the engine.

use nalgebra::Vector3;
use toml::{Table, Value};

use super::atmosphere::Atmosphere;
use super::engine::{Engine, EngineError, GearSegment};
use super::engine::{ThrustTable, ThrustTerm};
use super::file_ctx::{Ctx, ModelFileError};
use super::table_builder::{TableId, TabularAeroBuilder, TermSpec};

/// `[environment]`: constant air (format 1's keys) or, in format 2, a named atmosphere.
pub(super) fn atmosphere(cx: &Ctx<'_>, env: &Table) -> Result<Atmosphere, ModelFileError> {
    let constant = ["air_density_kgpm3", "gravity_mps2", "speed_of_sound_mps"];
    if cx.format >= 2 && env.contains_key("atmosphere") {
        cx.known_keys(env, "environment", &["atmosphere", "gravity_mps2"])?;
        return match env.get("atmosphere") {
            Some(Value::String(s)) if s == "stevens-lewis-adc" => Ok(Atmosphere::StevensLewisAdc),
            Some(Value::String(s)) if s == "us-standard-1976" => Ok(Atmosphere::UsStandard1976),
            Some(Value::String(s)) if s == "jsbsim-standard" => Ok(Atmosphere::JsbsimStandard),
            _ => Err(cx.err(
                "environment.atmosphere",
                "\"us-standard-1976\", \"jsbsim-standard\" or \"stevens-lewis-adc\"",
            )),
        };
    }
    let allowed: &[&str] = if cx.format >= 2 {
        &[
            "air_density_kgpm3",
            "gravity_mps2",
            "speed_of_sound_mps",
            "atmosphere",
        ]
    } else {
        &constant
    };
    cx.known_keys(env, "environment", allowed)?;
    let density_kgpm3 = cx.num_field(env, "air_density_kgpm3", "environment")?;
    let speed_of_sound_mps = match env.get("speed_of_sound_mps") {
        Some(v) => cx.number(v, "environment.speed_of_sound_mps")?,
        None => 340.29,
    };
    Ok(Atmosphere::Constant {
        density_kgpm3,
        speed_of_sound_mps,
    })
}

/// A 3-vector of numbers.
pub(super) fn vector3(
    cx: &Ctx<'_>,
    v: &Value,
    field: &str,
) -> Result<Vector3<f64>, ModelFileError> {
    let a = cx.array(v, field, Some(3))?;
    let mut out = Vector3::zeros();
    for (i, x) in a.iter().enumerate() {
        out[i] = cx.number(x, &format!("{field}[{i}]"))?;
    }
    Ok(out)
}

/// One coefficient element: a number, a table's name, or (format 2) one term as an inline
/// table or a sum of them as an array; the tables are the builder's so far.
pub(super) fn element(
    cx: &Ctx<'_>,
    v: &Value,
    field: &str,
    tables: &TabularAeroBuilder,
) -> Result<Vec<TermSpec>, ModelFileError> {
    let what = if cx.format >= 2 {
        "a number, the name of a table under [tables], a term {table, times, scale, beta_poly, odd_in_beta} or an array of terms"
    } else {
        "a number or the name of a table under [tables]"
    };
    let lookup = |s: &str, f: &str| {
        tables
            .table_id(s)
            .ok_or_else(|| cx.err(f, format!("{what} (no table `{s}`)")))
    };
    match v {
        Value::String(s) => Ok(vec![TermSpec::table(lookup(s, field)?)]),
        Value::Integer(_) | Value::Float(_) => Ok(vec![TermSpec::constant(cx.number(v, field)?)]),
        Value::Table(t) if cx.format >= 2 => Ok(vec![term(cx, t, field, &lookup)?]),
        Value::Array(a) if cx.format >= 2 => a
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let f = format!("{field}[{i}]");
                match x {
                    Value::Table(t) => term(cx, t, &f, &lookup),
                    _ => Err(cx.err(f, "a term {table, times, scale, beta_poly, odd_in_beta}")),
                }
            })
            .collect(),
        _ => Err(cx.err(field, what)),
    }
}

fn term(
    cx: &Ctx<'_>,
    t: &Table,
    field: &str,
    lookup: &dyn Fn(&str, &str) -> Result<TableId, ModelFileError>,
) -> Result<TermSpec, ModelFileError> {
    cx.known_keys(
        t,
        field,
        &["table", "times", "scale", "beta_poly", "odd_in_beta"],
    )?;
    let table = match t.get("table") {
        Some(Value::String(s)) => Some(lookup(s, &format!("{field}.table"))?),
        Some(_) => return Err(cx.err(format!("{field}.table"), "the name of a table")),
        None => None,
    };
    let mut times = Vec::new();
    if let Some(v) = t.get("times") {
        let f = format!("{field}.times");
        for (i, x) in cx.array(v, &f, None)?.iter().enumerate() {
            let fi = format!("{f}[{i}]");
            match x {
                Value::String(s) => times.push(lookup(s, &fi)?),
                _ => return Err(cx.err(fi, "the name of a table")),
            }
        }
    }
    let scale = match t.get("scale") {
        Some(v) => cx.number(v, &format!("{field}.scale"))?,
        None => 1.0,
    };
    let mut beta_poly = Vec::new();
    if let Some(v) = t.get("beta_poly") {
        let f = format!("{field}.beta_poly");
        for (i, c) in cx.array(v, &f, None)?.iter().enumerate() {
            beta_poly.push(cx.number(c, &format!("{f}[{i}]"))?);
        }
    }
    let odd_in_beta = match t.get("odd_in_beta") {
        Some(v) => v
            .as_bool()
            .ok_or_else(|| cx.err(format!("{field}.odd_in_beta"), "true or false"))?,
        None => false,
    };
    Ok(TermSpec {
        table,
        times,
        scale,
        beta_poly,
        odd_in_beta,
    })
}

fn numbers(cx: &Ctx<'_>, t: &Table, key: &str, path: &str) -> Result<Vec<f64>, ModelFileError> {
    let field = format!("{path}.{key}");
    let v = t
        .get(key)
        .ok_or_else(|| cx.err(&field, "an array of numbers (missing)"))?;
    let a = cx.array(v, &field, None)?;
    if a.is_empty() {
        return Err(cx.err(field, "a non-empty array of numbers"));
    }
    a.iter()
        .enumerate()
        .map(|(i, x)| cx.number(x, &format!("{field}[{i}]")))
        .collect()
}

/// `[engine]`: thrust tables per power level over (mach, altitude_m), the gearing and the
/// engine's angular momentum.
pub(super) fn engine(cx: &Ctx<'_>, v: &Value) -> Result<(Engine, Vector3<f64>), ModelFileError> {
    let p = "engine";
    if cx.format < 2 {
        return Err(cx.err(p, "no [engine] in format 1 (use format = 2)"));
    }
    let Value::Table(t) = v else {
        return Err(cx.err(p, "a table"));
    };
    let momentum = match t.get("angular_momentum_kgm2ps") {
        Some(v) => vector3(cx, v, "engine.angular_momentum_kgm2ps")?,
        None => Vector3::zeros(),
    };
    if t.contains_key("levels") {
        return Ok((engine_terms(cx, t)?, momentum));
    }
    cx.known_keys(
        t,
        p,
        &[
            "angular_momentum_kgm2ps",
            "mach",
            "altitude_m",
            "power_levels",
            "thrust_n",
            "throttle_to_power",
        ],
    )?;
    let mach = numbers(cx, t, "mach", p)?;
    let altitude_m = numbers(cx, t, "altitude_m", p)?;
    let power_levels = numbers(cx, t, "power_levels", p)?;
    // The nesting is the file's; every check of the values is `Engine::new`'s.
    let levels = power_levels.len().min(super::engine::MAX_POWER_LEVELS + 1);
    let tv = t.get("thrust_n").ok_or_else(|| {
        cx.err(
            "engine.thrust_n",
            "one Mach × altitude table per power level (missing)",
        )
    })?;
    let tables = cx.array(tv, "engine.thrust_n", Some(levels))?;
    let mut thrust_n = Vec::new();
    for (k, lv) in tables.iter().enumerate() {
        let f = format!("engine.thrust_n[{k}]");
        let mut vals = Vec::with_capacity(mach.len() * altitude_m.len());
        for (i, row) in cx.array(lv, &f, Some(mach.len()))?.iter().enumerate() {
            let fr = format!("{f}[{i}]");
            for (j, x) in cx
                .array(row, &fr, Some(altitude_m.len()))?
                .iter()
                .enumerate()
            {
                vals.push(cx.number(x, &format!("{fr}[{j}]"))?);
            }
        }
        thrust_n.push(vals);
    }
    let gp = "engine.throttle_to_power";
    let gearing = gearing(cx, t)?;
    let engine = Engine::new(mach, altitude_m, power_levels, thrust_n, gearing).map_err(|e| {
        let idx = |i: &Option<usize>| i.map_or(String::new(), |i| format!("[{i}]"));
        let field = match &e {
            EngineError::List { list, index, .. } => format!("{p}.{list}{}", idx(index)),
            EngineError::Thrust { level, .. } => format!("{p}.thrust_n[{level}]"),
            EngineError::Gearing {
                part: "segments", ..
            } => gp.to_string(),
            EngineError::Gearing { part, index, .. } => format!("{gp}.{part}{}", idx(index)),
        };
        cx.err(field, e.expected())
    })?;
    Ok((engine, momentum))
}

/// `[engine.throttle_to_power]`: the gearing's segments, as the file gives them (their
/// values are checked by `Engine::new`).
fn gearing(cx: &Ctx<'_>, t: &Table) -> Result<Vec<GearSegment>, ModelFileError> {
    let gp = "engine.throttle_to_power";
    let g = cx.table(t, "throttle_to_power", "engine")?;
    cx.known_keys(g, gp, &["upto", "slope", "offset", "squared"])?;
    let upto = numbers(cx, g, "upto", gp)?;
    let slope = numbers(cx, g, "slope", gp)?;
    let offset = numbers(cx, g, "offset", gp)?;
    if slope.len() != upto.len() || offset.len() != upto.len() {
        return Err(cx.err(gp, "`upto`, `slope` and `offset` of the same length"));
    }
    let mut squared = vec![false; upto.len()];
    if let Some(v) = g.get("squared") {
        let f = format!("{gp}.squared");
        let a = cx.array(v, &f, Some(upto.len()))?;
        for (i, x) in a.iter().enumerate() {
            squared[i] = x
                .as_bool()
                .ok_or_else(|| cx.err(format!("{f}[{i}]"), "true or false"))?;
        }
    }
    Ok((0..upto.len())
        .map(|i| GearSegment {
            squared: squared[i],
            ..GearSegment::linear(upto[i], slope[i], offset[i])
        })
        .collect())
}

/// An engine whose levels are sums of products of clamped tables (`Engine::from_terms`):
/// `power_levels`, `levels` (per level, terms `{ scale, tables = [names] }`), `[engine.tables.NAME]`
/// (`mach`, `altitude_m`, `values` Mach outer) and the gearing.
///
/// One piece: the `[engine]` section of this form read key by key in the order
/// docs/model-format.md lists them, each checked with its own message.
fn engine_terms(cx: &Ctx<'_>, t: &Table) -> Result<Engine, ModelFileError> {
    let p = "engine";
    cx.known_keys(
        t,
        p,
        &[
            "angular_momentum_kgm2ps",
            "power_levels",
            "levels",
            "tables",
            "throttle_to_power",
        ],
    )?;
    let power_levels = numbers(cx, t, "power_levels", p)?;
    let tables_t = cx.table(t, "tables", p)?;
    let mut tables = std::collections::BTreeMap::new();
    for (name, v) in tables_t {
        let f = format!("engine.tables.{name}");
        let Value::Table(tt) = v else {
            return Err(cx.err(f, "a table with mach, altitude_m and values"));
        };
        cx.known_keys(tt, &f, &["mach", "altitude_m", "values"])?;
        let mach = numbers(cx, tt, "mach", &f)?;
        let alt = numbers(cx, tt, "altitude_m", &f)?;
        let fv = format!("{f}.values");
        let rows = cx.array(
            tt.get("values")
                .ok_or_else(|| cx.err(&fv, "a Mach × altitude array (missing)"))?,
            &fv,
            Some(mach.len()),
        )?;
        let mut values = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            let fr = format!("{fv}[{i}]");
            for (j, x) in cx.array(r, &fr, Some(alt.len()))?.iter().enumerate() {
                values.push(cx.number(x, &format!("{fr}[{j}]"))?);
            }
        }
        tables.insert(
            name.clone(),
            ThrustTable {
                mach,
                altitude_m: alt,
                values,
            },
        );
    }
    let lv = t.get("levels").expect("checked by the caller");
    let mut levels = Vec::new();
    for (k, l) in cx
        .array(lv, "engine.levels", Some(power_levels.len()))?
        .iter()
        .enumerate()
    {
        let fl = format!("engine.levels[{k}]");
        let mut terms = Vec::new();
        for (i, x) in cx.array(l, &fl, None)?.iter().enumerate() {
            let ft = format!("{fl}[{i}]");
            let Value::Table(tt) = x else {
                return Err(cx.err(ft, "a term { scale, tables }"));
            };
            cx.known_keys(tt, &ft, &["scale", "tables"])?;
            let scale = match tt.get("scale") {
                Some(v) => cx.number(v, &format!("{ft}.scale"))?,
                None => 1.0,
            };
            let mut tabs = Vec::new();
            if let Some(v) = tt.get("tables") {
                for (j, n) in cx
                    .array(v, &format!("{ft}.tables"), None)?
                    .iter()
                    .enumerate()
                {
                    let fj = format!("{ft}.tables[{j}]");
                    let found = n.as_str().and_then(|n| tables.get(n));
                    tabs.push(
                        found.cloned().ok_or_else(|| {
                            cx.err(fj, "the name of a table under [engine.tables]")
                        })?,
                    );
                }
            }
            terms.push(ThrustTerm {
                scale,
                tables: tabs,
            });
        }
        levels.push(terms);
    }
    let gearing = gearing(cx, t)?;
    Engine::from_terms(power_levels, levels, gearing).map_err(|e| cx.err(p, e.expected()))
}

/// `[breakpoints]`' `data_range = { alpha_rad = [lo, hi], ... }` and
/// `jumps = [{ axis, lo, hi }]` (imported models: the tables' own range, and switches).
pub(super) fn data_ranges_and_jumps(
    cx: &Ctx<'_>,
    bp: &Table,
    b: &mut TabularAeroBuilder,
) -> Result<(), ModelFileError> {
    if let Some(v) = bp.get("data_range") {
        let Value::Table(r) = v else {
            return Err(cx.err("breakpoints.data_range", "a table of [lo, hi] per axis"));
        };
        for (k, v) in r {
            let f = format!("breakpoints.data_range.{k}");
            let axis = super::table_builder::Axis::ALL
                .into_iter()
                .find(|a| a.breakpoint_key() == k)
                .ok_or_else(|| cx.err(&f, "an axis's breakpoint key (alpha_rad, mach, ...)"))?;
            let a = cx.array(v, &f, Some(2))?;
            b.data_range(
                axis,
                cx.number(&a[0], &format!("{f}[0]"))?,
                cx.number(&a[1], &format!("{f}[1]"))?,
            );
        }
    }
    if let Some(v) = bp.get("jumps") {
        for (i, j) in cx.array(v, "breakpoints.jumps", None)?.iter().enumerate() {
            let f = format!("breakpoints.jumps[{i}]");
            let Value::Table(jt) = j else {
                return Err(cx.err(f, "{ axis, lo, hi }"));
            };
            cx.known_keys(jt, &f, &["axis", "lo", "hi"])?;
            let axis = jt
                .get("axis")
                .and_then(Value::as_str)
                .and_then(super::table_builder::Axis::from_name)
                .ok_or_else(|| {
                    cx.err(format!("{f}.axis"), "an axis name (alpha, beta, mach, ...)")
                })?;
            let get = |k: &str| -> Result<f64, ModelFileError> {
                cx.number(
                    jt.get(k)
                        .ok_or_else(|| cx.err(format!("{f}.{k}"), "a number (missing)"))?,
                    &format!("{f}.{k}"),
                )
            };
            b.jump(axis, get("lo")?, get("hi")?);
        }
    }
    Ok(())
}

/// `[breakpoints]`' `schedules = { aileron_rad = { mach = [...], gain = [...] } }`: the
/// control axes that read their deflection through a Mach schedule (`table_cells.rs`).
pub(super) fn schedules(
    cx: &Ctx<'_>,
    bp: &Table,
    b: &mut TabularAeroBuilder,
) -> Result<(), ModelFileError> {
    let Some(v) = bp.get("schedules") else {
        return Ok(());
    };
    let Value::Table(r) = v else {
        return Err(cx.err(
            "breakpoints.schedules",
            "a table of { mach, gain } per control axis",
        ));
    };
    for (k, v) in r {
        let f = format!("breakpoints.schedules.{k}");
        let axis = super::table_builder::Axis::ALL
            .into_iter()
            .find(|a| a.is_control() && a.breakpoint_key() == k)
            .ok_or_else(|| {
                cx.err(
                    &f,
                    "a control axis's breakpoint key (aileron_rad, elevator_rad, rudder_rad)",
                )
            })?;
        let Value::Table(st) = v else {
            return Err(cx.err(&f, "{ mach = [...], gain = [...] }"));
        };
        cx.known_keys(st, &f, &["mach", "gain"])?;
        let read = |key: &str| -> Result<Vec<f64>, ModelFileError> {
            let field = format!("{f}.{key}");
            let v = st
                .get(key)
                .ok_or_else(|| cx.err(&field, "an array of numbers (missing)"))?;
            cx.array(v, &field, None)?
                .iter()
                .enumerate()
                .map(|(i, x)| cx.number(x, &format!("{field}[{i}]")))
                .collect()
        };
        let s = super::control_schedule::ControlSchedule::new(read("mach")?, read("gain")?)
            .map_err(|e| cx.err(&f, e))?;
        b.schedule(axis, s).map_err(|e| cx.err(&f, e.expected()))?;
    }
    Ok(())
}
