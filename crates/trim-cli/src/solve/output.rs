//! What `solve` prints: the JSON object or the human table.
use std::io::Write;

use serde_json::json;
use trim_solver::model::Aircraft;
use trim_solver::model::TableRanges;
use trim_solver::stability::{Stability, StabilityAnalyzer};
use trim_solver::{Root, RootStatus};

use super::linear_out::{attach, linear_models, lines};
use crate::exit::{CliError, EXIT_OK};

/// The `model` object of the JSON output.
pub(super) fn model_json(ac: &Aircraft) -> serde_json::Value {
    let mut v = json!({
        "name": ac.name,
        "vc_mps": ac.vc_mps(),
        "mach_dependent": ac.is_mach_dependent(),
        "control_cells": ac.cell_count(),
        "cg_m": [ac.cg_m.x, ac.cg_m.y, ac.cg_m.z],
        "altitude_m": ac.altitude_m,
        "atmosphere": ac.atmosphere.name(),
        "air_density_kgpm3": ac.air.density_kgpm3,
        "speed_of_sound_mps": ac.air.speed_of_sound_mps,
        "engine": ac.engine.is_some(),
    });
    if let Some(n) = ac.source_names.as_ref().filter(|n| n.format == "jsbsim") {
        // The properties each trim's `jsbsim` object pins: the surfaces and the FCS nodes
        // that are images of them (a check keeps the FCS off them).
        v["jsbsim_surfaces"] = json!(n
            .controls
            .iter()
            .chain(&n.magnitudes)
            .map(|c| &c.0)
            .collect::<Vec<_>>());
        v["jsbsim_built_at_altitude_m"] = json!(n.built_at_altitude_m);
    }
    v
}

/// How `solve` prints: JSON or the table, with or without each trim's stability.
#[derive(Debug, Clone, Copy)]
pub(super) struct Print<'a> {
    pub(super) json: bool,
    pub(super) stability: bool,
    /// `--linearize`.
    pub(super) linearize: bool,
    /// `--within-tables`: trims outside the model's tables are reported `outside_tables`.
    pub(super) within_tables: bool,
    /// `--jsbsim-ic DIR`: a JSBSim initialization file per real trim, in the output's order.
    pub(super) jsbsim_ic: Option<&'a std::path::Path>,
}

/// Each real root's stability (`None` for the other roots, or without `--stability`).
pub(super) fn stabilities(
    ac: &Aircraft,
    roots: &[Root],
    on: bool,
) -> Vec<Option<Result<Stability, String>>> {
    let mut st = StabilityAnalyzer::new(ac);
    roots
        .iter()
        .map(|r| (on && r.is_real()).then(|| st.analyze(r).map_err(|e| e.to_string())))
        .collect()
}

/// Marks every root's inputs that lie outside `ac`'s tables (`Root::extrapolated`, also for
/// the numerical trims, which no closed-form check saw) and, with `--within-tables`, reports
/// each real trim among them as `outside_tables`.
pub(super) fn mark_tables(ac: &Aircraft, roots: &mut [Root], within_tables: bool) {
    let ranges = TableRanges::of(ac);
    for r in roots.iter_mut() {
        r.extrapolated = ranges.outside(&r.table_inputs(ac));
        if within_tables && r.is_real() && !r.extrapolated.is_empty() {
            r.status = RootStatus::OutsideTables;
        }
    }
}

/// A solution's JSON object: the root, `extrapolated` (each input outside `ac`'s tables with
/// its value and the tables' range; empty when none) and its `stability` when computed.
pub(super) fn solution_json(
    ac: &Aircraft,
    r: &Root,
    s: &Option<Result<Stability, String>>,
) -> serde_json::Value {
    let mut v = serde_json::to_value(r).expect("a root serialises");
    v["extrapolated"] = if r.extrapolated.is_empty() {
        json!([])
    } else {
        json!(TableRanges::of(ac).details(&r.table_inputs(ac)))
    };
    if let Some(names) = ac.source_names.as_ref().filter(|n| n.format == "jsbsim") {
        if r.is_real() {
            v["jsbsim"] = jsbsim_properties(names, r);
        }
    }
    match s {
        Some(Ok(st)) => v["stability"] = serde_json::to_value(st).expect("a stability serialises"),
        Some(Err(e)) => v["stability"] = json!({ "error": e }),
        None => {}
    }
    v
}

/// A trim as JSBSim's initial-condition and control properties: airspeed, angles, body
/// rates (ω = ψ̇ e3 on a vertical helix), altitude, every surface property the aero reads
/// (and the FCS nodes that are images of them), the throttle per engine.
pub(super) fn jsbsim_properties(
    names: &trim_solver::model::SourceNames,
    r: &Root,
) -> serde_json::Value {
    let ft = trim_solver::model::units::FT_M;
    let mut m = serde_json::Map::new();
    let mut put = |k: &str, x: f64| {
        m.insert(k.to_string(), json!(x));
    };
    put("ic/vt-fps", r.airspeed_mps / ft);
    put("ic/alpha-rad", r.alpha_rad);
    put("ic/beta-rad", r.beta_rad);
    put("ic/phi-rad", r.phi_rad);
    put("ic/theta-rad", r.theta_rad);
    put("ic/psi-true-rad", 0.0);
    for (k, axis) in ["ic/p-rad_sec", "ic/q-rad_sec", "ic/r-rad_sec"]
        .iter()
        .enumerate()
    {
        put(axis, r.turn_rate_radps * r.e3[k]);
    }
    put("ic/h-sl-ft", r.altitude_m / ft);
    let defl = [r.aileron_rad, r.elevator_rad, r.rudder_rad];
    for (prop, control, factor) in &names.controls {
        put(prop, factor * defl[*control]);
    }
    for (prop, control, factor) in &names.magnitudes {
        put(prop, (factor * defl[*control]).abs());
    }
    for t in &names.throttles {
        put(t, r.throttle);
    }
    for (k, v) in &names.frozen {
        put(k, *v);
    }
    serde_json::Value::Object(m)
}

pub(super) fn emit(
    ac: &Aircraft,
    mode: &str,
    inputs: serde_json::Value,
    roots: &[Root],
    print: Print<'_>,
    numeric: Option<serde_json::Value>,
) -> Result<u8, CliError> {
    let mut roots = roots.to_vec();
    mark_tables(ac, &mut roots, print.within_tables);
    let roots = &roots[..];
    if let Some(dir) = print.jsbsim_ic {
        let real: Vec<Root> = roots.iter().filter(|r| r.is_real()).copied().collect();
        super::jsbsim_ic::write(dir, ac, &real)?;
    }
    let as_json = print.json;
    let stab = stabilities(ac, roots, print.stability);
    let lin = linear_models(ac, roots, print.linearize);
    let mut out = std::io::stdout().lock();
    let method = if numeric.is_some() {
        "numeric"
    } else {
        "closed-form"
    };
    if as_json {
        let mut v = json!({
            "mode": mode,
            "method": method,
            "model": model_json(ac),
            "inputs": inputs,
            "real_count": roots.iter().filter(|r| r.is_real()).count(),
            "solutions": roots.iter().zip(&stab).zip(&lin).map(|((r, s), l)| {
                let mut v = solution_json(ac, r, s);
                attach(&mut v, Some(l));
                v
            }).collect::<Vec<_>>(),
        });
        if let Some(n) = numeric {
            v["numeric"] = n;
        }
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else {
        write!(out, "{}", table(ac, mode, &inputs, roots, &stab))?;
        write!(out, "{}", lines(&lin))?;
        if let Some(n) = numeric {
            writeln!(
                out,
                "numeric: {} starts (seed {}): {} converged to {} distinct trims, {} failed; a numerical trim finds only what its starts reach",
                n["starts"], n["seed"], n["converged"], n["distinct_trims"], n["failed"]
            )?;
        }
    }
    Ok(EXIT_OK)
}

/// The human table: one row per candidate root (with `--stability`, the real ones say whether
/// they are stable, and their modes follow).
pub fn table(
    ac: &Aircraft,
    mode: &str,
    inputs: &serde_json::Value,
    roots: &[Root],
    stab: &[Option<Result<Stability, String>>],
) -> String {
    let mut s = String::new();
    let real = roots.iter().filter(|r| r.is_real()).count();
    let ins: Vec<String> = inputs
        .as_object()
        .map(|o| {
            o.iter()
                .map(|(k, v)| {
                    format!(
                        "{k}={}",
                        v.as_f64().map_or(v.to_string(), |x| format!("{x:.6}"))
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    s += &format!(
        "{mode} trim, model {} (v_c = {:.2} m/s), {}\n{real} real of {} candidate roots\n\n",
        ac.name,
        ac.vc_mps(),
        ins.join(" "),
        roots.len()
    );
    s += &format!(
        "{:>2}  {:<26} {:>4} {:>9} {:>9} {:>10} {:>9} {:>8} {:>8} {:>8} {:>9} {:>6} {:>9} {:>9} {:>9}\n",
        "#",
        "status",
        "cell",
        "V/v_c",
        "V m/s",
        "psidot*vc/g",
        "psidot r/s",
        "alpha",
        "theta",
        "phi",
        "T/W",
        "thtl",
        "d_a deg",
        "d_e deg",
        "d_r deg"
    );
    for (i, r) in roots.iter().enumerate() {
        s += &row(i, r, stab.get(i));
    }
    for (i, st) in stab.iter().enumerate() {
        if let Some(Ok(st)) = st {
            let modes: Vec<String> = st
                .modes
                .iter()
                .map(|m| {
                    if m.eigenvalue[1] > 0.0 {
                        format!(
                            "{} {:.4}±{:.4}i",
                            m.name.name(),
                            m.eigenvalue[0],
                            m.eigenvalue[1]
                        )
                    } else {
                        format!("{} {:.4}", m.name.name(), m.eigenvalue[0])
                    }
                })
                .collect();
            s += &format!("\nroot {i} modes: {}", modes.join(", "));
        }
    }
    if stab.iter().any(Option::is_some) {
        s.push('\n');
    }
    s += &extrapolated_lines(ac, roots);
    s += "\nangles in rad, deflections in deg; thtl: throttle (models with an engine); cell: the \
          control cell solved on; '-' where the status leaves a value undefined\n";
    s
}

/// Which inputs of each trim lie outside the model's tables (the mark `EXTRAPOLATED` in the
/// rows of [`table`]), with the values and ranges.
fn extrapolated_lines(ac: &Aircraft, roots: &[Root]) -> String {
    let mut s = String::new();
    let ranges = TableRanges::of(ac);
    for (i, r) in roots.iter().enumerate() {
        let out = ranges.details(&r.table_inputs(ac));
        let trim = r.is_real() || r.status == RootStatus::OutsideTables;
        if trim && !r.extrapolated.is_empty() && !out.is_empty() {
            let items: Vec<String> = out
                .iter()
                .map(|o| {
                    format!(
                        "{} {:.4} (tables {:.4}…{:.4})",
                        o.input, o.value, o.table_min, o.table_max
                    )
                })
                .collect();
            s += &format!(
                "\nroot {i} outside the model's tables: {}",
                items.join(", ")
            );
        }
    }
    if roots
        .iter()
        .any(|r| r.is_real() && !r.extrapolated.is_empty())
    {
        s += "\n(the model extrapolates its tables there; --within-tables reports such trims as outside_tables)\n";
    }
    s
}

/// One row of [`table`]: root `i`, and for a real trim its residual, engine range and
/// stability.
fn row(i: usize, r: &Root, stab: Option<&Option<Result<Stability, String>>>) -> String {
    let f = |x: f64, w: usize, p: usize| {
        if x.is_finite() {
            format!("{x:>w$.p$}")
        } else {
            format!("{:>w$}", "-")
        }
    };
    let deg = 180.0 / std::f64::consts::PI;
    let mut s = format!(
        "{:>2}  {:<26} {:>4} {} {} {} {} {} {} {} {} {} {} {} {}",
        i,
        r.status.name(),
        r.cell,
        f(r.speed_ratio, 9, 4),
        f(r.airspeed_mps, 9, 2),
        f(r.turn_rate_ratio, 10, 4),
        f(r.turn_rate_radps, 9, 4),
        f(r.alpha_rad, 8, 4),
        f(r.theta_rad, 8, 4),
        f(r.phi_rad, 8, 4),
        f(r.thrust_over_weight, 9, 4),
        f(r.throttle, 6, 3),
        f(r.aileron_rad * deg, 9, 3),
        f(r.elevator_rad * deg, 9, 3),
        f(r.rudder_rad * deg, 9, 3),
    );
    if r.is_real() {
        s += &format!("  residual {:.1e}", r.residual);
        if r.thrust_outside_engine {
            s += "  thrust outside the engine's range";
        }
        if !r.extrapolated.is_empty() {
            s += "  EXTRAPOLATED";
        }
        match stab {
            Some(Some(Ok(st))) if st.stable => {
                s += &format!("  stable (max Re {:.4})", st.max_real_part)
            }
            Some(Some(Ok(st))) => {
                s += &format!(
                    "  UNSTABLE: {} (max Re {:+.4})",
                    st.unstable_count, st.max_real_part
                )
            }
            Some(Some(Err(e))) => s += &format!("  stability: {e}"),
            _ => {}
        }
    }
    s.push('\n');
    s
}
