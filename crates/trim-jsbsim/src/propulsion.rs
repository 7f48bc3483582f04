//! `<propulsion>`: the tanks' fuel (a mass at a point) and the engines. Turbine engines with a
//! direct thruster are imported at steady state exactly as FGTurbine::Trim computes their
//! thrust: idle = Mil·I(M, h), military = idle + (Mil − idle)·L(M, h), maximum = Max·A(M, h)
//! (augmentation method 2), linear in N2norm² between idle and military and in the
//! augmentation command above, the tables over Mach and density altitude clamped at their
//! ends. Other engines are refused with the reason.

use std::path::{Path, PathBuf};

use roxmltree::Node;
use trim_model::units::{FT_M, LBF_N};
use trim_model::{Engine, GearSegment, ThrustTable, ThrustTerm};

use crate::expr::{Expr, Var};
use crate::fcs;
use crate::resolve::Resolver;

use crate::error::ImportError;
use crate::mass::PointMass;
use crate::xml;

/// One engine: its tables and where it pushes.
#[derive(Debug, Clone, PartialEq)]
pub struct Turbine {
    /// The engine file's name (`F100-PW-229`).
    pub name: String,
    /// Thrust tables per power level, one engine, N: idle, military, (maximum).
    pub levels: Vec<Vec<ThrustTerm>>,
    /// The thruster's location, structural frame, in.
    pub location_in: [f64; 3],
}

/// What `<propulsion>` holds.
#[derive(Debug, Clone, Default)]
pub struct Propulsion {
    /// Fuel in the tanks.
    pub tanks: Vec<PointMass>,
    /// The engines, in order.
    pub engines: Vec<Turbine>,
}

/// Reads the tanks and the engines; engine files are looked for in `engine_dirs` in order
/// (the aircraft's `Engines/`, then the root's `engine/`, as JSBSim does).
pub fn propulsion(
    file: &str,
    root: Node<'_, '_>,
    engine_dirs: &[PathBuf],
) -> Result<Propulsion, ImportError> {
    let mut out = Propulsion::default();
    let Some(p) = xml::child(root, "propulsion") else {
        return Ok(out);
    };
    for t in xml::children(p, "tank") {
        let loc = xml::child(t, "location").ok_or_else(|| ImportError::Element {
            file: file.to_string(),
            element: xml::path(t),
            expected: "a <location>".into(),
        })?;
        out.tanks.push(PointMass {
            weight_lbs: xml::child_value(file, t, "contents")?.unwrap_or(0.0),
            location_in: xml::location_in(file, loc)?,
        });
    }
    for e in xml::children(p, "engine") {
        let name = e.attribute("file").unwrap_or("").to_string();
        let thruster = xml::child(e, "thruster").ok_or_else(|| ImportError::Element {
            file: file.to_string(),
            element: xml::path(e),
            expected: "a <thruster>".into(),
        })?;
        if thruster.attribute("file") != Some("direct") {
            return Err(ImportError::Refused {
                file: file.to_string(),
                part: format!("engine {name}"),
                reason: format!(
                    "thruster `{}`: only a direct thruster is taken (propellers and nozzles need their own steady balance)",
                    thruster.attribute("file").unwrap_or("")
                ),
            });
        }
        if let Some(o) = xml::child(thruster, "orient") {
            for a in ["roll", "pitch", "yaw"] {
                if xml::child_value(file, o, a)?.unwrap_or(0.0) != 0.0 {
                    return Err(ImportError::Refused {
                        file: file.to_string(),
                        part: format!("engine {name}"),
                        reason: "a thruster turned from the body x axis is not yet taken".into(),
                    });
                }
            }
        }
        let loc = match xml::child(thruster, "location") {
            Some(l) => xml::location_in(file, l)?,
            None => [0.0; 3],
        };
        let path = engine_dirs
            .iter()
            .map(|d| engine_file(d, &name))
            .find(|p| p.exists())
            .unwrap_or_else(|| engine_file(&engine_dirs[engine_dirs.len() - 1], &name));
        let text = std::fs::read_to_string(&path).map_err(|err| ImportError::Io {
            file: path.display().to_string(),
            message: err.to_string(),
        })?;
        let doc = xml::parse_document(&path.display().to_string(), &text)?;
        let levels = turbine(&path.display().to_string(), doc.root_element())?;
        out.engines.push(Turbine {
            name,
            levels,
            location_in: loc,
        });
    }
    Ok(out)
}

/// `engine/NAME.xml` (JSBSim also accepts the name with its extension).
fn engine_file(dir: &Path, name: &str) -> PathBuf {
    let with = dir.join(name);
    if with.extension().is_some_and(|e| e == "xml") {
        with
    } else {
        dir.join(format!("{name}.xml"))
    }
}

fn turbine(file: &str, root: Node<'_, '_>) -> Result<Vec<Vec<ThrustTerm>>, ImportError> {
    let kind = root.tag_name().name();
    let refused = |reason: String| ImportError::Refused {
        file: file.to_string(),
        part: kind.to_string(),
        reason,
    };
    if kind != "turbine_engine" {
        return Err(refused(match kind {
            "piston_engine" => "a piston engine turns a propeller whose steady RPM is a balance of its own: not yet taken".into(),
            other => format!("a {other} is not yet taken (turbine engines are)"),
        }));
    }
    let num = |n: &str, d: f64| -> Result<f64, ImportError> {
        Ok(xml::child_value(file, root, n)?.unwrap_or(d))
    };
    let mil = num("milthrust", 0.0)? * LBF_N;
    let max = num("maxthrust", 0.0)? * LBF_N;
    if num("injected", 0.0)? != 0.0 {
        return Err(refused("water injection is transient: not taken".into()));
    }
    // FGTurbine::Trim: (idle + milpart·N2norm²)·(1 − BleedDemand), the augmentation on top.
    let keep = 1.0 - num("bleed", 0.0)?;
    let augmented = num("augmented", 0.0)? != 0.0;
    let method = num("augmethod", 0.0)?;
    let table = |name: &str| -> Result<ThrustTable, ImportError> {
        let f = xml::children(root, "function")
            .find(|f| f.attribute("name") == Some(name))
            .ok_or_else(|| ImportError::Element {
                file: file.to_string(),
                element: format!("function {name}"),
                expected: "the engine's table (missing)".into(),
            })?;
        mach_altitude_table(file, f)
    };
    let idle = table("IdleThrust")?;
    let milt = table("MilThrust")?;
    let term = |scale: f64, tables: Vec<ThrustTable>| ThrustTerm { scale, tables };
    let mil = mil * keep;
    let mut levels = vec![
        vec![term(mil, vec![idle.clone()])],
        // Mil·I + Mil·L − Mil·I·L: FGTurbine's milthrust = (Mil − idle)·L.
        vec![
            term(mil, vec![idle.clone()]),
            term(mil, vec![milt.clone()]),
            term(-mil, vec![idle, milt]),
        ],
    ];
    if augmented {
        if method != 2.0 {
            return Err(refused(format!(
                "augmentation method {method}: only method 2 (thrust linear in the augmentation command) is taken"
            )));
        }
        levels.push(vec![term(max, vec![table("AugThrust")?])]);
    }
    Ok(levels)
}

/// A function that is one table over `velocities/mach` and `atmosphere/density-altitude`
/// (ft; density altitude is the geometric altitude on the standard day the import uses).
fn mach_altitude_table(file: &str, f: Node<'_, '_>) -> Result<ThrustTable, ImportError> {
    let err = |expected: &str| ImportError::Refused {
        file: file.to_string(),
        part: xml::path(f),
        reason: expected.to_string(),
    };
    let t = xml::child(f, "table")
        .ok_or_else(|| err("a single <table> over Mach and density altitude is taken"))?;
    let mut vars = Vec::new();
    for v in xml::children(t, "independentVar") {
        vars.push((
            v.attribute("lookup").unwrap_or("row").to_string(),
            v.text().unwrap_or("").trim().to_string(),
        ));
    }
    let mut resolve = |_: &str, _: Node<'_, '_>| Ok(crate::expr::Expr::Const(0.0));
    let tab = crate::function::table(file, t, &mut resolve)?;
    let is = |lookup: &str, name: &str| vars.iter().any(|(l, n)| l == lookup && n == name);
    let (mach, alt, transpose) =
        if is("row", "velocities/mach") && is("column", "atmosphere/density-altitude") {
            (tab.rows.clone(), tab.columns.clone(), false)
        } else if is("column", "velocities/mach") && is("row", "atmosphere/density-altitude") {
            (tab.columns.clone(), tab.rows.clone(), true)
        } else {
            return Err(err(
                "a table over velocities/mach and atmosphere/density-altitude is taken",
            ));
        };
    let (nm, na) = (mach.len(), alt.len());
    let mut values = vec![0.0; nm * na];
    for i in 0..nm {
        for j in 0..na {
            values[i * na + j] = if transpose {
                tab.data[j * nm + i]
            } else {
                tab.data[i * na + j]
            };
        }
    }
    Ok(ThrustTable {
        mach,
        altitude_m: alt.iter().map(|h| h * FT_M).collect(),
        values,
    })
}

/// The engines as one [`Engine`]: identical turbines (thrust × their number) and the
/// throttle gearing the FCS gives (ThrottlePos = k · throttle-cmd-norm).
pub fn engine(
    file: &str,
    res: &Resolver<'_, '_>,
    prop: &Propulsion,
) -> Result<Option<Engine>, ImportError> {
    let Some(first) = prop.engines.first() else {
        return Ok(None);
    };
    if prop.engines.iter().any(|e| e.levels != first.levels) {
        return Err(ImportError::Refused {
            file: file.to_string(),
            part: "propulsion".into(),
            reason: "engines of different kinds (one throttle for all is taken)".into(),
        });
    }
    let root_node = res.functions.values().next().map(|d| d.node);
    let pos = match (res.components.get("fcs/throttle-pos-norm"), root_node) {
        (Some(d), _) => {
            let mut resolve = |n: &str, at: Node<'_, '_>| res.resolve(d.file, n, at);
            fcs::component(d.file, d.node, &mut resolve)?.fold()
        }
        // FGFCS copies the command to the position when no component writes it.
        _ => Expr::Var(Var::Throttle),
    };
    let at = |x: f64| {
        let mut s = crate::expr::State::zero();
        s.throttle = x;
        pos.eval(&s)
    };
    let k = at(1.0) - at(0.0);
    if at(0.0) != 0.0 || (at(0.5) - 0.5 * k).abs() > 1e-12 || !(k > 0.0) {
        return Err(ImportError::Refused {
            file: file.to_string(),
            part: "fcs/throttle-pos-norm".into(),
            reason: "a throttle position that is not a positive multiple of the command".into(),
        });
    }
    let n = prop.engines.len() as f64;
    let levels: Vec<Vec<trim_model::ThrustTerm>> = first
        .levels
        .iter()
        .map(|l| {
            l.iter()
                .map(|t| trim_model::ThrustTerm {
                    scale: t.scale * n,
                    tables: t.tables.clone(),
                })
                .collect()
        })
        .collect();
    // Power s: N2norm² = (k·cmd)² up to the military power (k·cmd = 1), then 1 + the
    // augmentation command (k·cmd − 1) up to s = 2, the command at most 1.
    let mut gearing = vec![GearSegment {
        upto: (1.0 / k).min(1.0),
        slope: k,
        offset: 0.0,
        squared: true,
    }];
    let mut power_levels = vec![0.0, 1.0];
    if levels.len() == 3 && k > 1.0 {
        gearing.push(GearSegment::linear((2.0 / k).min(1.0), k, 0.0));
        power_levels.push(2.0);
    }
    let levels = levels.into_iter().take(power_levels.len()).collect();
    Engine::from_terms(power_levels, levels, gearing)
        .map(Some)
        .map_err(|e| ImportError::Model {
            file: file.to_string(),
            message: e.to_string(),
        })
}
