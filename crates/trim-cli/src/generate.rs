//! `trim-mcap generate`: a sweep of the trim set into MCAP.
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use clap::Args;
use trim_sweep::spec::{SweepSpec, DEFAULT_SWEEP};
use trim_sweep::{generate, GenerateOptions};

use crate::exit::{CliError, EXIT_LOSSES, EXIT_OK};
use crate::model_arg::{parse_cg, parse_set, place, resolve_model};
use crate::outputs::check_output;

#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Sweep file (TOML). Without it, the embedded default: the paper fighter around Fig. 1.
    #[arg(long)]
    sweep: Option<PathBuf>,
    /// Output MCAP file.
    #[arg(short, long, default_value = "trim-sweep.mcap")]
    output: PathBuf,
    /// Write only the K-th (0-based) of N disjoint slices of the grid, e.g. `--shard 3/8`.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(u64, u64)>,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
    /// Add Foxglove 3D-panel channels: each trim's attitude (foxglove.FrameTransform), its
    /// helix and velocity (foxglove.SceneUpdate), and a foxglove.Log of notable points.
    /// Off by default: it roughly triples the file.
    #[arg(long)]
    viz: bool,
    /// Run a sweep even when its estimated size exceeds the free disk space or its estimated
    /// time exceeds a day.
    #[arg(long)]
    force: bool,
    /// CG from the model's aero reference point, body axes, m: `X,Y,Z` (overrides the sweep
    /// file's `cg_m`).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_cg)]
    cg_m: Option<[f64; 3]>,
    /// Altitude of the air, m (overrides the sweep file's `altitude_m` or altitude axis).
    #[arg(long, allow_negative_numbers = true)]
    altitude_m: Option<f64>,
    /// Also the stability of every trim: eigenvalues, stable or not, mode names (schema
    /// trim_mcap.TrimStability on the branch channels; the sweep file's `stability = true`).
    #[arg(long)]
    stability: bool,
    /// Also the linear model of every trim: A, B, C, D of the twelve-state 6-DOF (schema
    /// trim_mcap.LinearModel on `/trim/{mode}/branch_K/linear_model`; the sweep file's
    /// `linearize = true`; docs/linear-models.md).
    #[arg(long)]
    linearize: bool,
    /// Keep only trims inside every table of the model: the others are reported on
    /// `/trim/points` with status outside_tables, not written to the branch channels (the
    /// sweep file's `within_tables = true`). Without it they are written and marked
    /// (`extrapolated`).
    #[arg(long)]
    within_tables: bool,
    /// JSBSim models: the JSBSim root holding `engine/` (default: two folders above the
    /// aircraft file).
    #[arg(long, value_name = "DIR")]
    jsbsim_root: Option<PathBuf>,
    /// JSBSim models: freeze a property the aero reads, `PROPERTY=VALUE` (repeatable; e.g.
    /// `aero/alphadot-rad_sec=0`), at every altitude the model is imported at.
    #[arg(long = "set", value_name = "PROPERTY=VALUE", value_parser = parse_set)]
    set: Vec<(String, f64)>,
}

/// A condition sweep's bytes and points per second, measured with `generate` on both cores:
/// the F-16 at 4 altitudes × 3 turn rates (0, 0.15, 0.3 rad/s) × 60 airspeeds (100–250 m/s),
/// 720 points, 1 266 trims: 0.30 MB in 3.40 s; with `--viz` 2.5 MB in 3.95 s; with
/// `--stability --linearize` 2.0 MB in 4.42 s.
const CONDITION_BYTES_PER_POINT: f64 = 420.0;
const CONDITION_POINTS_PER_S: f64 = 210.0;
const CONDITION_VIZ: (f64, f64) = (3.5e3, 180.0);
/// With stability or linear models (either; both measured together).
const CONDITION_STABILITY_LINEAR: (f64, f64) = (2.8e3, 160.0);

/// What a sweep will take, from rates measured on this project's 2-core machine with the
/// default and Section IX sweeps (README, "generate"): bytes per point of the file and points
/// per second, by mode and `--viz`.
fn estimate(mode: trim_sweep::spec::Mode, viz: bool, points: u64) -> (f64, f64) {
    use trim_sweep::spec::Mode;
    let (bytes_per_point, points_per_s) = match (mode, viz) {
        (Mode::Subsonic, false) => (240.0, 3.0e5),
        (Mode::Subsonic, true) => (2.1e3, 2.0e4),
        (Mode::Mach, false) => (400.0, 3.0e4),
        (Mode::Mach, true) => (1.0e3, 1.5e4),
        (Mode::Condition, false) => (CONDITION_BYTES_PER_POINT, CONDITION_POINTS_PER_S),
        (Mode::Condition, true) => CONDITION_VIZ,
    };
    let p = points as f64;
    (p * bytes_per_point, p / points_per_s)
}

/// How many times more bytes and time a subsonic point with `branches` candidate roots takes
/// than the paper fighter's two (the rates of [`estimate`]), linear in the candidates between
/// the two models measured on this project's machine: the paper fighter (2 candidates,
/// 1/300 000 s and 240 B per point) and the F-16 (16: 4 cells × 4, 1/81 000 s and 343 B
/// per point without stability, 1/40 000 s and 500 B with it; `generate` on a 462 024-point
/// F-16 subsonic sweep, both cores).
fn subsonic_candidates_factor(branches: usize) -> (f64, f64) {
    let extra = branches.saturating_sub(2) as f64 / 14.0;
    (
        1.0 + extra * (343.0 / 240.0 - 1.0),
        1.0 + extra * (3.0e5 / 8.1e4 - 1.0),
    )
}

/// Seconds per point the model's coefficients take (every control cell, at a spread of α
/// and β), measured here: 32 evaluations per cell.
fn coefficient_cost_s(ac: &trim_solver::Aircraft) -> f64 {
    let t = std::time::Instant::now();
    let mut evals = 0u32;
    for k in 0..32 {
        let alpha = -0.2 + 0.9 * k as f64 / 31.0;
        let beta = 0.1 * ((k % 5) as f64 - 2.0) / 2.0;
        for cell in 0..ac.cell_count() {
            let _ = std::hint::black_box(ac.coeffs_in_cell(alpha, beta, 0.5, cell));
            evals += 1;
        }
    }
    t.elapsed().as_secs_f64() * ac.cell_count() as f64 / evals.max(1) as f64
}

/// How many times longer a point of `ac` takes than one of the model the rates of
/// [`estimate`] were measured on (the paper fighter for subsonic sweeps, the F-16 for Mach
/// sweeps), from their coefficients' cost measured side by side in this process; at least 1.
/// A model file with a 10⁶-term polynomial is then estimated as slow as it is.
fn model_cost_factor(ac: &trim_solver::Aircraft, mode: trim_sweep::spec::Mode) -> f64 {
    let reference = match mode {
        trim_sweep::spec::Mode::Subsonic => trim_solver::Aircraft::paper_fighter(),
        _ => trim_solver::Aircraft::stevens_lewis_f16(),
    };
    // The reference's coefficients are a fraction of its point's cost (the closed-form solve
    // is the rest): the excess of the model's over the reference's is what is added, times
    // the evaluations a point makes per cell (the set-up, and each real root's EOM check):
    // 1.7, measured on the F-16 with a 10⁶-term β polynomial (500 points in 9.3 s on one
    // core, 2.8 ms per evaluation of one cell's coefficients).
    const EVALUATIONS_PER_CELL: f64 = 1.7;
    let (model, refc) = (coefficient_cost_s(ac), coefficient_cost_s(&reference));
    // The rates are for both cores of this project's machine; the excess spreads over the
    // cores too.
    let per_point_ref = estimate(mode, false, 1).1;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let excess = EVALUATIONS_PER_CELL * (model - refc).max(0.0) / cores;
    ((per_point_ref + excess) / per_point_ref).max(1.0)
}

/// Refuses, unless `--force`, a sweep whose estimated file does not fit on the output's file
/// system or that would run for more than a day.
fn check_size(
    spec: &SweepSpec,
    ac: &trim_solver::Aircraft,
    viz: bool,
    shard: (u64, u64),
    output: &Path,
    force: bool,
) -> Result<(), CliError> {
    let points = spec.len() / shard.1.max(1);
    let (mut bytes, mut secs) = estimate(spec.mode, viz, points);
    if spec.stability || spec.linearize && spec.mode == trim_sweep::spec::Mode::Condition {
        // Measured on the default sweep (subsonic, 199 k points: 330 B and 1/130 000 s per
        // point with stability) and the F-16 envelope (Mach: 1/18 000 s per point).
        let (b, s) = match spec.mode {
            trim_sweep::spec::Mode::Subsonic => (330.0, 1.0 / 1.3e5),
            trim_sweep::spec::Mode::Mach => (500.0, 1.0 / 1.8e4),
            trim_sweep::spec::Mode::Condition => (
                CONDITION_STABILITY_LINEAR.0,
                1.0 / CONDITION_STABILITY_LINEAR.1,
            ),
        };
        bytes = bytes.max(points as f64 * b);
        secs = secs.max(points as f64 * s);
    }
    secs *= model_cost_factor(ac, spec.mode);
    if spec.mode == trim_sweep::spec::Mode::Subsonic {
        let (b, t) = subsonic_candidates_factor(trim_sweep::branch_count(spec.mode, ac));
        bytes *= b;
        secs *= t;
    }
    let dir = output
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let free = fs4::available_space(dir).ok();
    let too_big = free.is_some_and(|f| bytes > f as f64);
    let too_long = secs > 86_400.0;
    if (too_big || too_long) && !force {
        let free = free.map_or("unknown".to_string(), |f| format!("{:.3e} bytes", f as f64));
        return Err(CliError::usage(anyhow!(
            "the sweep has {points} points: about {bytes:.2e} bytes and {:.1} hours on a \
             2-core machine ({free} free in {}); pass --force to run it anyway",
            secs / 3600.0,
            dir.display()
        )));
    }
    Ok(())
}

fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("expected K/N, e.g. 0/4")?;
    let k: u64 = k.trim().parse().map_err(|_| "K must be a whole number")?;
    let n: u64 = n.trim().parse().map_err(|_| "N must be a whole number")?;
    if n == 0 || k >= n {
        return Err("expected 0 ≤ K < N".into());
    }
    Ok((k, n))
}

pub fn run(a: GenerateArgs) -> Result<u8, CliError> {
    let Swept {
        mut spec,
        ac,
        model_arg,
        per_altitude,
    } = sweep_and_model(&a)?;
    // Checked before the sweep is solved: the output is neither an input nor a folder or a
    // device, and its folder can be written in.
    let mut inputs: Vec<&Path> = Vec::new();
    if let Some(p) = &a.sweep {
        inputs.push(p);
    }
    let model_path = Path::new(&model_arg);
    if model_path.is_file() {
        inputs.push(model_path);
    }
    let output = check_output(&a.output, "-o", &inputs)?;
    spec.stability |= a.stability;
    spec.linearize |= a.linearize;
    spec.within_tables |= a.within_tables;
    let shard = a.shard.unwrap_or((0, 1));
    check_size(&spec, &ac, a.viz, shard, &output, a.force)?;
    crate::cleanup::watch_all(std::slice::from_ref(&output));
    let show = !a.quiet && std::io::stderr().is_terminal();
    let bar = show.then(|| progress_bar(spec.len() / shard.1.max(1)));
    let opts = GenerateOptions {
        shard,
        viz: a.viz,
        stability: a.stability,
        progress: bar.clone().map(|pb| {
            let shown = std::sync::atomic::AtomicBool::new(false);
            Box::new(move |n: u64| show_progress(&pb, &shown, n)) as Box<dyn Fn(u64) + Sync>
        }),
        ..GenerateOptions::default()
    };
    let t = std::time::Instant::now();
    let report = match &per_altitude {
        Some(acs) => trim_sweep::generate_at_altitudes(&spec, acs, &output, &opts)?,
        None => generate(&spec, &ac, &output, &opts)?,
    };
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    Ok(say_outcome(&a.output, &report, t.elapsed().as_secs_f64()))
}

/// The sweep file (or the embedded default) parsed, its name for messages, and its model
/// argument (a path relative to the sweep file).
fn read_sweep(a: &GenerateArgs) -> Result<(SweepSpec, String, String), CliError> {
    let (text, name, base) = match &a.sweep {
        Some(p) => {
            let text = crate::inputs::read_text(p, "sweep file")?;
            (
                text,
                p.display().to_string(),
                p.parent().map(Path::to_path_buf).unwrap_or_default(),
            )
        }
        None => (
            DEFAULT_SWEEP.to_string(),
            "(embedded default sweep)".to_string(),
            PathBuf::new(),
        ),
    };
    let spec = SweepSpec::parse(&text, &name)?;
    let model_arg = if trim_solver::Aircraft::builtin(&spec.model).is_some()
        || Path::new(&spec.model).is_absolute()
    {
        spec.model.clone()
    } else {
        base.join(&spec.model).display().to_string()
    };
    Ok((spec, name, model_arg))
}

/// The sweep file (or the embedded default) parsed, its model resolved (a path relative to
/// the sweep file) and placed (CG, every altitude checked against its atmosphere; a JSBSim
/// model imported at each altitude), and the model argument as resolved.
fn sweep_and_model(a: &GenerateArgs) -> Result<Swept, CliError> {
    let (mut spec, name, model_arg) = read_sweep(a)?;
    if let Some(h) = a.altitude_m {
        spec.altitudes_m = Some(vec![h]);
    }
    let jsbsim = crate::model_arg::is_jsbsim(&model_arg) && Path::new(&model_arg).exists();
    if !jsbsim && (!a.set.is_empty() || a.jsbsim_root.is_some()) {
        return Err(CliError::usage(anyhow!(
            "--set and --jsbsim-root apply to JSBSim models (`.xml`) only; {name}'s model is `{model_arg}`"
        )));
    }
    let import = |h: f64| {
        crate::model_arg::import_jsbsim(&model_arg, h, &a.set, a.jsbsim_root.as_deref())
            .map(|i| i.aircraft)
            .map_err(|e| CliError::error(anyhow!("{name}: field `model`: {:#}", e.error)))
    };
    let ac = if jsbsim {
        // Imported at the sweep's (first) altitude: its switches on calibrated airspeed are
        // exact there only; the other altitudes are imported below.
        import(
            spec.altitudes_m
                .as_ref()
                .and_then(|h| h.first().copied())
                .unwrap_or(0.0),
        )?
    } else {
        resolve_model(&model_arg)
            .map_err(|e| CliError::error(anyhow!("{name}: field `model`: {:#}", e.error)))?
    };
    let cg_field = format!("{name}: field `cg_m`");
    let cg = match (a.cg_m, spec.cg_m) {
        (Some(c), _) => Some((c, "--cg-m")),
        (None, Some(c)) => Some((c, cg_field.as_str())),
        (None, None) => None,
    };
    let ac = place(ac, cg, None)?;
    // Every altitude checked against the model's atmosphere before any work; a JSBSim
    // model imported at each.
    let source = if a.altitude_m.is_some() {
        "--altitude-m".to_string()
    } else {
        format!("{name}: field `altitude_m` or `axes.altitude`")
    };
    let per_altitude = spec
        .altitudes_m
        .iter()
        .flatten()
        .enumerate()
        .map(|(i, &h)| {
            let at = if jsbsim && i > 0 {
                place(import(h)?, cg, None)?
            } else {
                ac.clone()
            };
            place(at, None, Some((h, &source)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let per_altitude = (jsbsim && per_altitude.len() > 1).then_some(per_altitude);
    if spec.mode == trim_sweep::spec::Mode::Subsonic && ac.is_mach_dependent() {
        return Err(CliError::error(anyhow!(
            "{name}: field `mode`: model `{}` depends on Mach number; use mode = \"mach\"",
            ac.name
        )));
    }
    Ok(Swept {
        spec,
        ac,
        model_arg,
        per_altitude,
    })
}

/// What [`sweep_and_model`] resolves.
struct Swept {
    spec: SweepSpec,
    /// The model, placed (at the first altitude's import for a JSBSim model).
    ac: trim_solver::Aircraft,
    /// The model argument as resolved.
    model_arg: String,
    /// A JSBSim model swept at several altitudes: imported at each, at its air.
    per_altitude: Option<Vec<trim_solver::Aircraft>>,
}

/// The progress bar of a run of `points` points (on a terminal only).
/// The progress bar of a run on a terminal: hidden for the first second (a run that ends
/// sooner prints only its summary), then drawn on stderr with the rate and an ETA.
fn progress_bar(points: u64) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::with_draw_target(
        Some(points),
        indicatif::ProgressDrawTarget::hidden(),
    );
    pb.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} points {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb
}

/// Sets the bar's position, showing the bar once the run has lasted a second.
fn show_progress(pb: &indicatif::ProgressBar, shown: &std::sync::atomic::AtomicBool, n: u64) {
    use std::sync::atomic::Ordering;
    if !shown.load(Ordering::Relaxed) && pb.elapsed().as_secs_f64() >= 1.0 {
        shown.store(true, Ordering::Relaxed);
        pb.set_draw_target(indicatif::ProgressDrawTarget::stderr());
    }
    pb.set_position(n);
}

/// The run's one-line summary and its warnings on stderr; the exit code they mean.
fn say_outcome(output: &Path, report: &trim_sweep::GenerateReport, secs: f64) -> u8 {
    eprintln!(
        "{}: {} points, {} real trims, {} points without a trim, {} messages, {:.1} MB in {:.2} s ({:.0} messages/s)",
        output.display(),
        report.points,
        report.real_trims,
        report.points_without_trim,
        report.messages,
        report.bytes as f64 / 1e6,
        secs,
        report.messages as f64 / secs
    );
    let mut code = EXIT_OK;
    if report.failed_points > 0 {
        eprintln!(
            "warning: {} points had a root that failed (see /trim/points statuses)",
            report.failed_points
        );
        code = EXIT_LOSSES;
    }
    if report.stability_failures > 0 {
        eprintln!(
            "warning: the stability of {} real trims could not be computed (written with \
             stability_evaluated false; analyze leaves them out of the stable shares)",
            report.stability_failures
        );
        code = EXIT_LOSSES;
    }
    if report.linear_failures > 0 {
        eprintln!(
            "warning: the linear model of {} real trims could not be computed (no              linear_model message for them)",
            report.linear_failures
        );
        code = EXIT_LOSSES;
    }
    code
}
