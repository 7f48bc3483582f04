//! One JSBSim aircraft file into a [`trim_model::Aircraft`] at an altitude: the documents
//! read, the properties resolved, the aero assembled, the mass totalled, the engines taken,
//! and the result compared with the functions themselves at random states.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use roxmltree::{Document, Node};
use trim_model::units::{FT_M, SLUG_KG};
use trim_model::{Aero, Aircraft, AircraftParts, Atmosphere, CoeffArray, MassGeometry, TermSpec};

use crate::assemble::{self, AeroAxis, AxisFunction, Reference};
use crate::error::ImportError;
use crate::expr::{Expr, Var};
use crate::mass::{self, LB_TO_SLUG};
use crate::report::Report;
use crate::resolve::{Def, Resolver, Taken};
use crate::{check, fcs, propulsion, surfaces, xml};

/// Standard gravity, m/s² (JSBSim's g0 of its standard atmosphere; the checks on JSBSim fly
/// a planet whose surface gravity is this).
pub const GRAVITY_MPS2: f64 = 9.80665;

/// How to import.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The altitude the model is built at, m (the calibrated airspeed a switch reads is a
    /// function of Mach there).
    pub altitude_m: f64,
    /// `--set PROPERTY=VALUE`: properties frozen at a value instead of their default or
    /// their definition.
    pub set: BTreeMap<String, f64>,
    /// The JSBSim root holding `engine/` (default: two folders up from the file, the
    /// layout `ROOT/aircraft/NAME/NAME.xml`).
    pub jsbsim_root: Option<PathBuf>,
}

/// An imported aircraft and what the import did.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The model.
    pub aircraft: Aircraft,
    /// What was imported, frozen, scheduled, and how well the model reproduces the functions.
    pub report: Report,
}

/// The defaults of properties nothing defines: gear up, flaps, speed brake and spoilers
/// retracted, out of ground effect, no weight on wheels, thrust reversers stowed.
fn defaults(engines: usize) -> BTreeMap<String, f64> {
    let mut d: BTreeMap<String, f64> = [
        ("gear/gear-pos-norm", 0.0),
        ("gear/gear-cmd-norm", 0.0),
        ("aero/h_b-mac-ft", 1000.0),
        ("aero/h_b-cg-ft", 1000.0),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    for i in 0..engines {
        d.insert(format!("propulsion/engine[{i}]/reverser-angle-rad"), 0.0);
    }
    d
}

/// Imports the aircraft file at `path`: the steps in order, each a call (documents, mass,
/// resolver, functions, assembly, engine, aircraft, check, report).
///
/// One piece: it is the list of the import's steps, one call each, in the order their inputs
/// need.
pub fn import(path: &Path, opts: &Options) -> Result<Imported, ImportError> {
    let file = path.display().to_string();
    let text = read(path)?;
    let doc = parse(&file, &text)?;
    let root = doc.root_element();
    if root.tag_name().name() != "fdm_config" {
        return Err(ImportError::Element {
            file,
            element: root.tag_name().name().into(),
            expected: "a JSBSim aircraft (<fdm_config>)".into(),
        });
    }
    let aircraft_dir = path.parent().unwrap_or(Path::new("."));
    let jsbsim_root = opts
        .jsbsim_root
        .clone()
        .unwrap_or_else(|| aircraft_dir.join("..").join(".."));
    // Systems files: their functions and components may be read by the aero.
    let system_texts = system_files(root, aircraft_dir, &jsbsim_root)?;
    let system_docs: Vec<(String, Document)> = system_texts
        .iter()
        .map(|(f, t)| parse(f, t).map(|d| (f.clone(), d)))
        .collect::<Result<_, _>>()?;

    let metrics = mass::metrics(&file, root)?;
    let engine_dirs = [aircraft_dir.join("Engines"), jsbsim_root.join("engine")];
    let prop = propulsion::propulsion(&file, root, &engine_dirs)?;
    let totals = mass::mass_balance(&file, root, &prop.tanks)?;

    let mut res = Resolver::new(metrics.span_ft, metrics.chord_ft, metrics.area_ft2);
    res.set = opts.set.clone();
    res.defaults = defaults(prop.engines.len());
    let atmosphere = Atmosphere::JsbsimStandard;
    let air = atmosphere
        .air(opts.altitude_m)
        .map_err(|e| ImportError::Model {
            file: file.clone(),
            message: format!("altitude {} m: {e}", opts.altitude_m),
        })?;
    let pressure_psf =
        air.density_kgpm3 * air.speed_of_sound_mps.powi(2) / 1.4 / 47.880_258_980_335_84;
    flight_constants(
        &mut res,
        &file,
        root,
        metrics,
        &totals,
        &air,
        opts.altitude_m,
        pressure_psf,
    )?;
    let mut docs: Vec<(&str, Node)> = vec![(file.as_str(), root)];
    for (f, d) in &system_docs {
        docs.push((f.as_str(), d.root_element()));
    }
    collect_definitions(&mut res, &docs);
    let surfaces = pin_controls(&mut res, root, prop.engines.len());

    let functions = axis_functions(&file, root, &res)?;
    let mach_of_vc = |vc: f64| check::mach_of_vc(vc, pressure_psf);
    let vc_of_mach = |m: f64| check::vc_of_mach(m, pressure_psf);
    let reference = Reference {
        area_ft2: metrics.area_ft2,
        span_ft: metrics.span_ft,
        chord_ft: metrics.chord_ft,
    };
    let thrust_terms = thrust_terms(&prop, &totals, metrics);
    let ranges: [Option<(f64, f64)>; 3] = std::array::from_fn(|c| {
        surfaces
            .iter()
            .find(|s| s.control == c && s.range_rad.is_some())
            .and_then(|s| s.range_rad)
    });
    // Without a stated range, ±0.5 rad (29°) stands for a surface's travel.
    let spans = ranges.map(|r| r.unwrap_or((-0.5, 0.5)));
    let assembled = assemble::assemble(
        &functions,
        reference,
        &mach_of_vc,
        &vc_of_mach,
        &thrust_terms,
        &spans,
        &ranges,
    )
    .map_err(|r| ImportError::Refused {
        file: file.clone(),
        part: format!("function {}", r.function),
        reason: r.reason,
    })?;
    let engine = propulsion::engine(&file, &res, &prop)?;

    let mass = mass_geometry(&totals, metrics);
    // The CG from the aero reference point, body axes, m.
    let cg_m = -mass::structural_to_body(totals.cg_in, metrics.aero_rp_in) * FT_M;
    let name = root
        .attribute("name")
        .unwrap_or("jsbsim-aircraft")
        .to_string();
    let ac = Aircraft::from_parts(AircraftParts {
        name: name.clone(),
        mass,
        atmosphere,
        aero: Aero::Tabular(Box::new(assembled.aero.clone())),
        cg_m,
        engine,
        engine_momentum_kgm2ps: Vector3::zeros(),
    })
    .and_then(|a| a.at_altitude(opts.altitude_m))
    .map_err(|e| ImportError::Model {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let mut ac = ac;
    let worst = checked(
        &file,
        &functions,
        &assembled.aero,
        reference,
        pressure_psf,
        ranges,
    )?;
    let taken = res.taken.borrow().clone();
    let frozen: Vec<(String, f64)> = taken
        .iter()
        .filter_map(|(k, t)| match t {
            Taken::Frozen(v) => Some((k.clone(), *v)),
            Taken::Scheduled => None,
        })
        .collect();
    let used = res.used_controls.borrow().clone();
    let mut surfaces = surfaces;
    surfaces.retain(|s| used.contains(&s.property));
    ac.source_names = Some(source_names(
        &file,
        &res,
        &surfaces,
        prop.engines.len(),
        opts.altitude_m,
        &frozen,
    ));
    let report = Report {
        name,
        file: file.clone(),
        altitude_m: opts.altitude_m,
        functions: functions.iter().map(|f| f.name.clone()).collect(),
        terms: assembled.terms,
        tables: assembled.tables,
        surfaces,
        frozen,
        scheduled: taken
            .iter()
            .filter(|(_, t)| **t == Taken::Scheduled)
            .map(|(k, _)| k.clone())
            .collect(),
        engines: prop.engines.iter().map(|e| e.name.clone()).collect(),
        weight_lbs: totals.weight_lbs,
        cg_in: totals.cg_in,
        ramps: {
            let mut r = assembled.ramps;
            r.sort_by(|a, b| (a.0, a.1).partial_cmp(&(b.0, b.1)).expect("finite"));
            r.dedup();
            r
        },
        check: worst,
        cells: cell_lines(&assembled.aero),
    };
    Ok(Imported {
        aircraft: ac,
        report,
    })
}

fn read(path: &Path) -> Result<String, ImportError> {
    std::fs::read_to_string(path).map_err(|e| ImportError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })
}

fn parse<'i>(file: &str, text: &'i str) -> Result<Document<'i>, ImportError> {
    xml::parse_document(file, text)
}

/// The thrust's columns of C^{fh} and C^{τh}: along body x through the engines' mean point,
/// force (1, 0, 0), moment r × x̂ = (0, r_z, −r_y) over B.
fn thrust_terms(
    prop: &propulsion::Propulsion,
    totals: &mass::MassTotals,
    metrics: mass::Metrics,
) -> impl Fn(&mut trim_model::TabularAeroBuilder) -> Result<(), trim_model::TableBuildError> {
    let b_ft = [metrics.span_ft, metrics.chord_ft, metrics.span_ft];
    let n = prop.engines.len();
    let mean = (n > 0).then(|| {
        prop.engines
            .iter()
            .map(|e| mass::structural_to_body(totals.cg_in, e.location_in))
            .sum::<Vector3<f64>>()
            / n as f64
    });
    move |b| {
        b.term(CoeffArray::Cfh, 0, 0, TermSpec::constant(1.0))?;
        if let Some(r) = mean {
            b.term(CoeffArray::Cth, 1, 0, TermSpec::constant(r.z / b_ft[1]))?;
            b.term(CoeffArray::Cth, 2, 0, TermSpec::constant(-r.y / b_ft[2]))?;
        }
        Ok(())
    }
}

/// Mass, inertia and geometry in SI.
fn mass_geometry(totals: &mass::MassTotals, metrics: mass::Metrics) -> MassGeometry {
    MassGeometry {
        mass_kg: totals.weight_lbs * LB_TO_SLUG * SLUG_KG,
        inertia_kgm2: totals.inertia_slugft2 * (SLUG_KG * FT_M * FT_M),
        wing_area_m2: metrics.area_ft2 * FT_M * FT_M,
        span_m: metrics.span_ft * FT_M,
        chord_m: metrics.chord_ft * FT_M,
        gravity_mps2: GRAVITY_MPS2,
    }
}

/// The JSBSim names of a trim's variables: the surfaces (and their FCS images), the
/// magnitudes FGFCS computes of them, the throttle per engine, the frozen configuration.
fn source_names(
    file: &str,
    res: &Resolver<'_, '_>,
    surfaces: &[crate::report::Surface],
    engines: usize,
    altitude_m: f64,
    frozen: &[(String, f64)],
) -> trim_model::SourceNames {
    trim_model::SourceNames {
        format: "jsbsim".into(),
        file: file.to_string(),
        controls: surfaces
            .iter()
            .map(|s| (s.property.clone(), s.control, s.factor))
            .collect(),
        magnitudes: res
            .magnitudes
            .borrow()
            .iter()
            .filter_map(|(m, base)| {
                surfaces
                    .iter()
                    .find(|s| &s.property == base)
                    .map(|s| (m.clone(), s.control, s.factor))
            })
            .collect(),
        throttles: (0..engines)
            .map(|i| format!("fcs/throttle-cmd-norm[{i}]"))
            .collect(),
        built_at_altitude_m: altitude_m,
        frozen: frozen.to_vec(),
    }
}

/// The tables against the functions; a model not reproduced within [`check::TOLERANCE`] is
/// refused with where it differs most.
fn checked(
    file: &str,
    functions: &[AxisFunction],
    aero: &trim_model::TabularAero,
    reference: Reference,
    pressure_psf: f64,
    ranges: [Option<(f64, f64)>; 3],
) -> Result<check::Worst, ImportError> {
    let worst = check::compare(functions, aero, reference, pressure_psf, ranges).map_err(|m| {
        ImportError::Model {
            file: file.to_string(),
            message: m,
        }
    })?;
    if worst.error > check::TOLERANCE {
        return Err(ImportError::Model {
            file: file.to_string(),
            message: format!(
                "the imported model differs from the functions by {:.3e} (coefficient units) at {}: a function is not of the form the tables reproduce exactly",
                worst.error, worst.at
            ),
        });
    }
    Ok(worst)
}

/// The texts of the `<system file=…>` documents: the aircraft's `Systems/` (or `systems/`),
/// then the root's `systems/`, as JSBSim looks for them.
fn system_files(
    root: Node<'_, '_>,
    aircraft_dir: &Path,
    jsbsim_root: &Path,
) -> Result<Vec<(String, String)>, ImportError> {
    let mut out = Vec::new();
    for s in xml::children(root, "system") {
        let Some(name) = s.attribute("file") else {
            continue;
        };
        let file_name = if name.ends_with(".xml") {
            name.to_string()
        } else {
            format!("{name}.xml")
        };
        let candidates = [
            aircraft_dir.join("Systems").join(&file_name),
            aircraft_dir.join("systems").join(&file_name),
            jsbsim_root.join("systems").join(&file_name),
        ];
        let found = candidates
            .iter()
            .find(|p| p.exists())
            .ok_or_else(|| ImportError::Io {
                file: candidates[0].display().to_string(),
                message: format!(
                    "system file `{name}` not found (also looked in {})",
                    candidates[2].display()
                ),
            })?;
        out.push((found.display().to_string(), read(found)?));
    }
    Ok(out)
}

/// The constants the aero may read: metrics, the altitude and its air, the weight.
#[allow(clippy::too_many_arguments)]
fn flight_constants(
    res: &mut Resolver<'_, '_>,
    file: &str,
    root: Node<'_, '_>,
    metrics: mass::Metrics,
    totals: &mass::MassTotals,
    air: &trim_model::Air,
    altitude_m: f64,
    pressure_psf: f64,
) -> Result<(), ImportError> {
    let h_ft = altitude_m / FT_M;
    for (k, v) in [
        ("metrics/Sw-sqft", metrics.area_ft2),
        ("metrics/bw-ft", metrics.span_ft),
        ("metrics/cbarw-ft", metrics.chord_ft),
        ("position/h-sl-ft", h_ft),
        ("position/h-agl-ft", h_ft),
        ("atmosphere/P-psf", pressure_psf),
        (
            "atmosphere/rho-slugs_ft3",
            air.density_kgpm3 / SLUG_KG * FT_M.powi(3),
        ),
        ("inertia/weight-lbs", totals.weight_lbs),
        ("inertia/mass-slugs", totals.weight_lbs * LB_TO_SLUG),
    ] {
        res.constants.insert(k.to_string(), v);
    }
    if let Some(m) = xml::child(root, "metrics") {
        for (tag, prop) in [
            ("htailarea", "metrics/Sh-sqft"),
            ("htailarm", "metrics/lh-ft"),
            ("vtailarea", "metrics/Sv-sqft"),
            ("vtailarm", "metrics/lv-ft"),
        ] {
            if let Some(v) = xml::child_value(file, m, tag)? {
                res.constants.insert(prop.into(), v);
            }
        }
    }
    Ok(())
}

/// The trim's unknowns in the resolver: the surfaces (and their FCS images) and the
/// throttle command; and the LIFT functions `aero/cl-squared` is built from.
fn pin_controls(
    res: &mut Resolver<'_, '_>,
    root: Node<'_, '_>,
    engines: usize,
) -> Vec<crate::report::Surface> {
    res.lift_functions = xml::child(root, "aerodynamics")
        .map(|a| {
            xml::children(a, "axis")
                .filter(|x| x.attribute("name") == Some("LIFT"))
                .flat_map(|x| xml::children(x, "function"))
                .filter_map(|f| f.attribute("name").map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let surfaces = surfaces::find_surfaces(res, root);
    res.controls
        .insert("fcs/throttle-cmd-norm".into(), Expr::Var(Var::Throttle));
    for i in 0..engines.max(1) {
        res.controls.insert(
            format!("fcs/throttle-cmd-norm[{i}]"),
            Expr::Var(Var::Throttle),
        );
    }

    surfaces
}

/// Every named `<function>` (aerodynamics and systems) and every FCS component
/// (flight_control, autopilot, system channels) by the properties it writes.
fn collect_definitions<'a, 'i>(res: &mut Resolver<'a, 'i>, docs: &[(&'a str, Node<'a, 'i>)]) {
    for &(file, root) in docs {
        for n in root.descendants().filter(|n| n.is_element()) {
            let tag = n.tag_name().name();
            let parent = n
                .parent_element()
                .map(|p| p.tag_name().name())
                .unwrap_or("");
            if tag == "function" && parent != "fcs_function" {
                if let Some(name) = n.attribute("name") {
                    res.functions
                        .insert(name.to_string(), Def { file, node: n });
                }
            } else if parent == "channel" {
                for out in fcs::outputs(n) {
                    res.components.insert(out, Def { file, node: n });
                }
            }
        }
    }
}

/// The functions of `<aerodynamics>`' axes, resolved.
fn axis_functions(
    file: &str,
    root: Node<'_, '_>,
    res: &Resolver<'_, '_>,
) -> Result<Vec<AxisFunction>, ImportError> {
    let aero = xml::child(root, "aerodynamics").ok_or_else(|| ImportError::Element {
        file: file.to_string(),
        element: "aerodynamics".into(),
        expected: "an <aerodynamics> section".into(),
    })?;
    let mut out = Vec::new();
    for axis in xml::children(aero, "axis") {
        let aname = axis.attribute("name").unwrap_or("");
        let a = AeroAxis::parse(aname).ok_or_else(|| ImportError::Element {
            file: file.to_string(),
            element: xml::path(axis),
            expected: format!("an axis DRAG, SIDE, LIFT, X, Y, Z, AXIAL, NORMAL, ROLL, PITCH or YAW (found `{aname}`)"),
        })?;
        if let Some(frame) = axis.attribute("frame") {
            if frame != "BODY" {
                return Err(ImportError::Refused {
                    file: file.to_string(),
                    part: xml::path(axis),
                    reason: format!("moments in the {frame} frame are not yet taken"),
                });
            }
        }
        for f in xml::children(axis, "function") {
            let name = f.attribute("name").unwrap_or("(unnamed)").to_string();
            // A diagnostic (docs/jsbsim.md): only the functions whose name holds the text,
            // to find the one the comparison with the tables flags.
            if let Ok(only) = std::env::var("TRIM_MCAP_JSBSIM_ONLY") {
                if !name.contains(&only) {
                    continue;
                }
            }
            let e = res.resolve(file, &name, f)?;
            out.push(AxisFunction {
                axis: a,
                name,
                expr: e,
            });
        }
    }
    Ok(out)
}

/// The report's lines on the control cells: per deflection they divide, its segments'
/// breakpoints, and the Mach schedule its axis reads it through.
fn cell_lines(aero: &trim_model::TabularAero) -> Vec<String> {
    let names = ["aileron", "elevator", "rudder"];
    let mut out = Vec::new();
    for col in aero.cell_controls() {
        let bp = aero.axis_breakpoints(3 + col).unwrap_or(&[]);
        let fmt = |b: &f64| {
            if b.abs() < 1e-3 && *b != 0.0 {
                format!("{b:.4e}")
            } else {
                format!("{b:.6}")
            }
        };
        let list = bp.iter().map(fmt).collect::<Vec<_>>().join(", ");
        out.push(match aero.schedule(col) {
            None => format!(
                "{} in {} segments, breakpoints [{list}] rad",
                names[col - 1],
                bp.len().saturating_sub(1)
            ),
            Some(s) => format!(
                "{} in {} segments of x = δ·g(M), breakpoints [{list}] (δ = x / g(M): they move with Mach), g over Mach {:?} = {:?} (a scheduled_gain)",
                names[col - 1],
                bp.len().saturating_sub(1),
                s.mach(),
                s.gain()
            ),
        });
    }
    if !out.is_empty() {
        out.push(format!(
            "{} cells in all (each affine in every deflection; cells that agree at a condition's Mach are solved once)",
            aero.cell_count()
        ));
    }
    out
}
