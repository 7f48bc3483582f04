//! A tabular aircraft written as a model file (format 2, docs/model-format.md) that
//! [`crate::parse_model`] reads back to the same model: what `trim-mcap import -o` writes.

use toml::{Table, Value};

use super::aircraft::{Aero, Aircraft};
use super::atmosphere::Atmosphere;
use super::engine::{Engine, Level, ThrustTable};
use super::table::{TabularAero, AXES, BREAKPOINT_KEYS, COEFF_SHAPES, FIRST_CONTROL_AXIS};
use super::table_term::Term;

fn num(x: f64) -> Value {
    Value::Float(x)
}

fn nums(xs: &[f64]) -> Value {
    Value::Array(xs.iter().map(|&x| num(x)).collect())
}

/// `values` nested by `shape` (first outermost, last fastest).
fn nested(values: &[f64], shape: &[usize]) -> Value {
    match shape {
        [] | [_] => nums(values),
        [n, rest @ ..] => {
            let stride: usize = rest.iter().product();
            Value::Array(
                (0..*n)
                    .map(|i| nested(&values[i * stride..(i + 1) * stride], rest))
                    .collect(),
            )
        }
    }
}

/// The model as model-file text, or `None` for a model that is not tabular.
pub fn write_model(ac: &Aircraft, header: &str) -> Option<String> {
    let Aero::Tabular(t) = &ac.aero else {
        return None;
    };
    let mut root = Table::new();
    root.insert("format".into(), Value::Integer(2));
    root.insert("name".into(), Value::String(ac.name.clone()));
    let m = &ac.mass;
    let mut mass = Table::new();
    mass.insert("mass_kg".into(), num(m.mass_kg));
    let j = &m.inertia_kgm2;
    mass.insert(
        "inertia_kgm2".into(),
        Value::Array(
            (0..3)
                .map(|r| nums(&[j[(r, 0)], j[(r, 1)], j[(r, 2)]]))
                .collect(),
        ),
    );
    root.insert("mass".into(), Value::Table(mass));
    let mut geo = Table::new();
    geo.insert("wing_area_m2".into(), num(m.wing_area_m2));
    geo.insert("span_m".into(), num(m.span_m));
    geo.insert("chord_m".into(), num(m.chord_m));
    geo.insert("cg_m".into(), nums(ac.cg_m.as_slice()));
    root.insert("geometry".into(), Value::Table(geo));
    let mut env = Table::new();
    env.insert("gravity_mps2".into(), num(m.gravity_mps2));
    match ac.atmosphere {
        Atmosphere::Constant {
            density_kgpm3,
            speed_of_sound_mps,
        } => {
            env.insert("air_density_kgpm3".into(), num(density_kgpm3));
            env.insert("speed_of_sound_mps".into(), num(speed_of_sound_mps));
        }
        a => {
            env.insert("atmosphere".into(), Value::String(a.name().into()));
        }
    }
    root.insert("environment".into(), Value::Table(env));
    if let Some(e) = &ac.engine {
        root.insert("engine".into(), Value::Table(engine(e, ac)));
    }
    breakpoints_and_tables(t, &mut root);
    root.insert("aero".into(), Value::Table(aero(t)));
    let text = toml::to_string(&root).ok()?;
    Some(format!("{header}{text}"))
}

fn breakpoints_and_tables(t: &TabularAero, root: &mut Table) {
    let mut bp = Table::new();
    if t.extrapolate {
        bp.insert("extrapolate".into(), Value::Boolean(true));
    }
    if t.clamp {
        bp.insert("clamp".into(), Value::Boolean(true));
    }
    for (i, b) in t.breakpoints.iter().enumerate() {
        if let (Some(b), Some(_)) = (b, t.axis_user[i]) {
            bp.insert(BREAKPOINT_KEYS[i].into(), nums(b));
        }
    }
    let mut ranges = Table::new();
    for (i, r) in t.data_ranges.iter().enumerate() {
        if let Some((lo, hi)) = r {
            ranges.insert(BREAKPOINT_KEYS[i].into(), nums(&[*lo, *hi]));
        }
    }
    if !ranges.is_empty() {
        bp.insert("data_range".into(), Value::Table(ranges));
    }
    if !t.jumps.is_empty() {
        let jumps = t
            .jumps
            .iter()
            .map(|&(ax, lo, hi)| {
                let mut j = Table::new();
                j.insert("axis".into(), Value::String(AXES[ax].into()));
                j.insert("lo".into(), num(lo));
                j.insert("hi".into(), num(hi));
                Value::Table(j)
            })
            .collect();
        bp.insert("jumps".into(), Value::Array(jumps));
    }
    let mut schedules = Table::new();
    for col in 1..=3 {
        if let Some(sc) = t.schedule(col) {
            let mut e = Table::new();
            e.insert("mach".into(), nums(sc.mach()));
            e.insert("gain".into(), nums(sc.gain()));
            schedules.insert(
                BREAKPOINT_KEYS[FIRST_CONTROL_AXIS + col - 1].into(),
                Value::Table(e),
            );
        }
    }
    if !schedules.is_empty() {
        bp.insert("schedules".into(), Value::Table(schedules));
    }
    root.insert("breakpoints".into(), Value::Table(bp));
    let mut tables = Table::new();
    for tab in &t.tables {
        let mut e = Table::new();
        e.insert(
            "axes".into(),
            Value::Array(
                tab.axes
                    .iter()
                    .map(|&a| Value::String(AXES[a].into()))
                    .collect(),
            ),
        );
        let shape: Vec<usize> = tab
            .axes
            .iter()
            .map(|&a| t.breakpoints[a].as_ref().map_or(1, Vec::len))
            .collect();
        e.insert("values".into(), nested(&tab.values, &shape));
        tables.insert(tab.name.clone(), Value::Table(e));
    }
    if !tables.is_empty() {
        root.insert("tables".into(), Value::Table(tables));
    }
}

fn term(t: &TabularAero, term: &Term) -> Value {
    let mut e = Table::new();
    if let Some(ti) = term.table {
        e.insert("table".into(), Value::String(t.tables[ti].name.clone()));
    }
    if !term.times.is_empty() {
        e.insert(
            "times".into(),
            Value::Array(
                term.times
                    .iter()
                    .map(|&ti| Value::String(t.tables[ti].name.clone()))
                    .collect(),
            ),
        );
    }
    e.insert("scale".into(), num(term.scale));
    if !term.beta_poly.is_empty() {
        e.insert("beta_poly".into(), nums(&term.beta_poly));
    }
    if term.odd_in_beta {
        e.insert("odd_in_beta".into(), Value::Boolean(true));
    }
    Value::Table(e)
}

fn aero(t: &TabularAero) -> Table {
    let mut aero = Table::new();
    if t.wind_forces {
        aero.insert("force_axes".into(), Value::String("wind".into()));
    }
    let mut offset = 0;
    for (name, rows, cols) in COEFF_SHAPES {
        let element = |k: usize| {
            let (start, len) = t.elems[k];
            Value::Array(
                t.terms[start..start + len]
                    .iter()
                    .map(|x| term(t, x))
                    .collect(),
            )
        };
        let v = if cols == 1 {
            Value::Array((0..rows).map(|r| element(offset + r)).collect())
        } else {
            Value::Array(
                (0..rows)
                    .map(|r| {
                        Value::Array((0..cols).map(|c| element(offset + r * cols + c)).collect())
                    })
                    .collect(),
            )
        };
        // The quadratic arrays only when some element has a term (format 1 has none).
        let used = (offset..offset + rows * cols).any(|k| t.elems[k].1 > 0);
        if used || !name.ends_with("hh") {
            aero.insert(name.into(), v);
        }
        offset += rows * cols;
    }
    aero
}

/// One piece: the `[engine]` section written key by key in the order docs/model-format.md lists
/// them.
fn engine(e: &Engine, ac: &Aircraft) -> Table {
    let mut t = Table::new();
    let h = ac.engine_momentum_kgm2ps;
    if h != nalgebra::Vector3::zeros() {
        t.insert("angular_momentum_kgm2ps".into(), nums(h.as_slice()));
    }
    t.insert("power_levels".into(), nums(&e.power_levels));
    let grids: Option<Vec<&Vec<f64>>> = e
        .levels
        .iter()
        .map(|l| match l {
            Level::Grid(g) => Some(g),
            Level::Terms(_) => None,
        })
        .collect();
    match grids {
        Some(grids) => {
            t.insert("mach".into(), nums(&e.mach));
            t.insert("altitude_m".into(), nums(&e.altitude_m));
            let shape = [e.mach.len(), e.altitude_m.len()];
            t.insert(
                "thrust_n".into(),
                Value::Array(grids.iter().map(|g| nested(g, &shape)).collect()),
            );
        }
        None => {
            // Tables shared between levels are written once, by their place.
            let mut tables = Table::new();
            let mut names: Vec<(&ThrustTable, String)> = Vec::new();
            let mut levels = Vec::new();
            for l in &e.levels {
                let Level::Terms(terms) = l else { continue };
                let mut out = Vec::new();
                for term in terms {
                    let mut refs = Vec::new();
                    for tab in &term.tables {
                        let name = match names.iter().find(|n| n.0 == tab) {
                            Some(n) => n.1.clone(),
                            None => {
                                let name = format!("t{}", names.len());
                                let mut tt = Table::new();
                                tt.insert("mach".into(), nums(&tab.mach));
                                tt.insert("altitude_m".into(), nums(&tab.altitude_m));
                                tt.insert(
                                    "values".into(),
                                    nested(&tab.values, &[tab.mach.len(), tab.altitude_m.len()]),
                                );
                                tables.insert(name.clone(), Value::Table(tt));
                                names.push((tab, name.clone()));
                                name
                            }
                        };
                        refs.push(Value::String(name));
                    }
                    let mut tv = Table::new();
                    tv.insert("scale".into(), num(term.scale));
                    tv.insert("tables".into(), Value::Array(refs));
                    out.push(Value::Table(tv));
                }
                levels.push(Value::Array(out));
            }
            t.insert("levels".into(), Value::Array(levels));
            t.insert("tables".into(), Value::Table(tables));
        }
    }
    let mut g = Table::new();
    g.insert(
        "upto".into(),
        nums(&e.gearing.iter().map(|s| s.upto).collect::<Vec<_>>()),
    );
    g.insert(
        "slope".into(),
        nums(&e.gearing.iter().map(|s| s.slope).collect::<Vec<_>>()),
    );
    g.insert(
        "offset".into(),
        nums(&e.gearing.iter().map(|s| s.offset).collect::<Vec<_>>()),
    );
    if e.gearing.iter().any(|s| s.squared) {
        g.insert(
            "squared".into(),
            Value::Array(
                e.gearing
                    .iter()
                    .map(|s| Value::Boolean(s.squared))
                    .collect(),
            ),
        );
    }
    t.insert("throttle_to_power".into(), Value::Table(g));
    t
}
