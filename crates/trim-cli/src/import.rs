//! `trim-mcap import FILE.xml [--json] [--altitude-m H] [--set P=V] [--jsbsim-root DIR]`:
//! imports a JSBSim aircraft and says what was imported, what the FCS schedules, what was
//! frozen, and how closely the tables reproduce the aero functions; a refused aircraft is an
//! error naming the function and why (exit 1). docs/jsbsim.md.
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use crate::exit::{CliError, EXIT_OK};
use crate::model_arg::{import_jsbsim, parse_set};

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The JSBSim aircraft file (`aircraft/NAME/NAME.xml`).
    file: PathBuf,
    /// The altitude the model is built at, m (a switch on calibrated airspeed is exact there).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    altitude_m: f64,
    /// Freeze a property, `PROPERTY=VALUE` (repeatable).
    #[arg(long = "set", value_name = "PROPERTY=VALUE", value_parser = parse_set)]
    set: Vec<(String, f64)>,
    /// The JSBSim root holding `engine/` (default: two folders above the file).
    #[arg(long, value_name = "DIR")]
    jsbsim_root: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Also write the imported model as a model file (TOML, format 2; docs/model-format.md),
    /// which `--model` reads back to the same model (without the JSBSim names of its
    /// variables).
    #[arg(short = 'o', long = "out", value_name = "MODEL.toml")]
    out: Option<PathBuf>,
}

const CONTROLS: [&str; 3] = ["aileron_rad", "elevator_rad", "rudder_rad"];

pub fn run(a: ImportArgs) -> Result<u8, CliError> {
    let t = std::time::Instant::now();
    let imported = import_jsbsim(
        &a.file.display().to_string(),
        a.altitude_m,
        &a.set,
        a.jsbsim_root.as_deref(),
    )?;
    let import_ms = t.elapsed().as_secs_f64() * 1e3;
    let r = &imported.report;
    let ac = &imported.aircraft;
    if let Some(out) = &a.out {
        write_model_file(out, &a, ac, r)?;
    }
    let mut out = std::io::stdout().lock();
    if a.json {
        let v = json!({
            "name": r.name,
            "file": r.file,
            "altitude_m": r.altitude_m,
            "import_ms": import_ms,
            "functions": r.functions,
            "terms": r.terms,
            "tables": r.tables,
            "control_cells": ac.cell_count(),
            "mach_dependent": ac.is_mach_dependent(),
            "weight_lbs": r.weight_lbs,
            "cg_in": r.cg_in,
            "mass_kg": ac.mass.mass_kg,
            "inertia_kgm2": (0..3).map(|i| (0..3).map(|j| ac.mass.inertia_kgm2[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "cg_m": [ac.cg_m.x, ac.cg_m.y, ac.cg_m.z],
            "engines": r.engines,
            "surfaces": r.surfaces.iter().map(|s| json!({
                "property": s.property,
                "control": CONTROLS[s.control],
                "factor": s.factor,
                "range_rad": s.range_rad.map(|(lo, hi)| [lo, hi]),
            })).collect::<Vec<_>>(),
            "scheduled": r.scheduled,
            "frozen": r.frozen.iter().map(|(k, v)| json!({"property": k, "value": v})).collect::<Vec<_>>(),
            "switches": r.ramps.iter().map(|(ax, lo, hi)| json!({"axis": ax.name(), "ramp": [lo, hi]})).collect::<Vec<_>>(),
            "check": {"max_difference": r.check.error, "states": r.check.states, "at": r.check.at},
        });
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else {
        write!(out, "{}", r.text())?;
        writeln!(out, "imported in {import_ms:.1} ms")?;
    }
    Ok(EXIT_OK)
}

/// The model file, written under a temporary name and renamed into place whole.
fn write_model_file(
    out: &std::path::Path,
    a: &ImportArgs,
    ac: &trim_solver::model::Aircraft,
    r: &trim_jsbsim::Report,
) -> Result<(), CliError> {
    let target = crate::outputs::check_output(out, "--out", &[a.file.as_path()])?;
    crate::cleanup::watch_all(std::slice::from_ref(&target));
    let sets: Vec<String> = a.set.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let header = format!(
        "# Imported from {} by `trim-mcap import` at {} m{}.\n# The JSBSim aircraft keeps its licence; this file is derived from it. docs/jsbsim.md.\n",
        r.file,
        r.altitude_m,
        if sets.is_empty() { String::new() } else { format!(" with --set {}", sets.join(" --set ")) },
    );
    let text = trim_solver::model::write_model(ac, &header)
        .ok_or_else(|| CliError::error(anyhow::anyhow!("--out: the model is not tabular")))?;
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = target.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, text.as_bytes())
        .and_then(|_| std::fs::rename(&tmp, &target))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            CliError::error(anyhow::anyhow!(
                "--out {}: cannot write: {e}",
                out.display()
            ))
        })?;
    Ok(())
}
