//! `trim-mcap solve subsonic|mach`: every trim at one point, as a table or as JSON.
use std::io::Write;

use anyhow::anyhow;
use clap::{Args, Subcommand};
use serde_json::json;
use trim_solver::mach::MachSolver;
use trim_solver::model::Aircraft;
use trim_solver::numeric::{multistart_mach, multistart_subsonic, MultiStart, NumericParams};
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Root;

use crate::exit::{CliError, EXIT_OK};
use crate::model_arg::resolve_model;

#[derive(Debug, Args)]
pub struct SolveArgs {
    #[command(subcommand)]
    mode: SolveMode,
}

#[derive(Debug, Subcommand)]
enum SolveMode {
    /// Mach effects ignored: every trim at (θ, φ, α, β), at most two (eqs 13–27).
    Subsonic(SubsonicArgs),
    /// Mach effects included: every trim at (‖v‖, α, β, ψ̇), up to eight (eqs 38–57).
    Mach(MachArgs),
}

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("speed").required(true).args(["speed_ratio", "airspeed_mps"])))]
#[command(group(clap::ArgGroup::new("turn").required(true).args(["turn_rate_ratio", "turn_rate_radps"])))]
struct MachArgs {
    /// Airspeed as ‖v‖/v_c.
    #[arg(long)]
    speed_ratio: Option<f64>,
    /// Airspeed in m/s.
    #[arg(long)]
    airspeed_mps: Option<f64>,
    /// Angle of attack α.
    #[arg(long, allow_negative_numbers = true)]
    alpha: f64,
    /// Sideslip angle β.
    #[arg(long, allow_negative_numbers = true)]
    beta: f64,
    /// Heading rate as ψ̇v_c/g.
    #[arg(long, allow_negative_numbers = true)]
    turn_rate_ratio: Option<f64>,
    /// Heading rate in rad/s.
    #[arg(long, allow_negative_numbers = true)]
    turn_rate_radps: Option<f64>,
    #[command(flatten)]
    common: Common,
}

#[derive(Debug, Args)]
struct Common {
    /// Read every angle in degrees instead of radians.
    #[arg(long)]
    deg: bool,
    /// A built-in model (paper-fighter, paper-transonic) or a model file (TOML).
    #[arg(long, default_value = "paper-fighter")]
    model: String,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// `closed-form` (every trim, the paper's formulas) or `numeric` (Levenberg–Marquardt on
    /// the six trim equations from `--starts` random starts: what iterative trimmers do).
    #[arg(long, value_enum, default_value_t = Method::ClosedForm)]
    method: Method,
    /// Number of starts for `--method numeric`.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    starts: u64,
    /// Seed of the starts for `--method numeric` (the same seed gives the same starts).
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Method {
    ClosedForm,
    Numeric,
}

/// The `numeric` object of the JSON output: how the starts ended.
fn numeric_summary(ms: &MultiStart, starts: u64, seed: u64) -> serde_json::Value {
    json!({
        "starts": starts,
        "seed": seed,
        "converged": ms.converged,
        "failed": ms.failed,
        "distinct_trims": ms.trims.len(),
        "evaluations": ms.evaluations,
    })
}

#[derive(Debug, Args)]
struct SubsonicArgs {
    /// Pitch angle θ.
    #[arg(long, allow_negative_numbers = true)]
    theta: f64,
    /// Roll angle φ.
    #[arg(long, allow_negative_numbers = true)]
    phi: f64,
    /// Angle of attack α.
    #[arg(long, allow_negative_numbers = true)]
    alpha: f64,
    /// Sideslip angle β.
    #[arg(long, allow_negative_numbers = true)]
    beta: f64,
    #[command(flatten)]
    common: Common,
}

pub fn run(args: SolveArgs) -> Result<u8, CliError> {
    match args.mode {
        SolveMode::Subsonic(a) => subsonic(a),
        SolveMode::Mach(a) => mach(a),
    }
}

fn finite(name: &str, x: f64) -> Result<f64, CliError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(CliError::usage(anyhow!(
            "--{name}: expected a finite number, got {x}"
        )))
    }
}

/// The physical range of a solve's inputs: beyond it a value is a typo, not flight (and the
/// algebra would overflow). Angles within one turn, airspeed below 10 km/s (Mach ~30),
/// heading rate below 1000 rad/s.
const MAX_ANGLE_RAD: f64 = 2.0 * std::f64::consts::PI;
const MAX_AIRSPEED_MPS: f64 = 1.0e4;
const MAX_TURN_RATE_RADPS: f64 = 1.0e3;

/// `x` (in SI units, after `--deg`) checked against `[-max, max]`.
fn within(name: &str, x: f64, max: f64, unit: &str) -> Result<f64, CliError> {
    if x.abs() <= max {
        Ok(x)
    } else {
        Err(CliError::usage(anyhow!(
            "--{name}: {x:e} {unit} is outside the physical range ±{max} {unit}"
        )))
    }
}

fn subsonic(a: SubsonicArgs) -> Result<u8, CliError> {
    let k = if a.common.deg {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    let angle = |name: &str, x: f64| within(name, finite(name, x)? * k, MAX_ANGLE_RAD, "rad");
    let theta = angle("theta", a.theta)?;
    let phi = angle("phi", a.phi)?;
    let alpha = angle("alpha", a.alpha)?;
    let beta = angle("beta", a.beta)?;
    let ac = resolve_model(&a.common.model)?;
    let inputs = json!({"theta_rad": theta, "phi_rad": phi, "alpha_rad": alpha, "beta_rad": beta});
    if a.common.method == Method::Numeric {
        // The numerical trim needs no Mach-independence: it evaluates the full EOM at the
        // iterate's own Mach number.
        let c = &a.common;
        let ms = multistart_subsonic(
            &ac,
            [theta, phi, alpha, beta],
            c.starts as usize,
            c.seed,
            &NumericParams::default(),
        );
        return emit(
            &ac,
            "subsonic",
            inputs,
            &ms.trims,
            c.json,
            Some(numeric_summary(&ms, c.starts, c.seed)),
        );
    }
    let mut solver = SubsonicSolver::new(&ac).map_err(CliError::usage)?;
    let sol = solver.solve(theta, phi, alpha, beta);
    emit(&ac, "subsonic", inputs, &sol.roots, a.common.json, None)
}

fn mach(a: MachArgs) -> Result<u8, CliError> {
    let k = if a.common.deg {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    let angle = |name: &str, x: f64| within(name, finite(name, x)? * k, MAX_ANGLE_RAD, "rad");
    let alpha = angle("alpha", a.alpha)?;
    let beta = angle("beta", a.beta)?;
    let ac = resolve_model(&a.common.model)?;
    let (vc, g) = (ac.vc_mps(), ac.mass.gravity_mps2);
    let airspeed = match (a.speed_ratio, a.airspeed_mps) {
        (Some(r), _) => finite("speed-ratio", r)? * vc,
        (_, Some(v)) => finite("airspeed-mps", v)?,
        _ => unreachable!("clap requires one of the speed arguments"),
    };
    if airspeed < 0.0 {
        return Err(CliError::usage(anyhow!(
            "airspeed must be non-negative, got {airspeed} m/s"
        )));
    }
    let airspeed = within("airspeed-mps", airspeed, MAX_AIRSPEED_MPS, "m/s")?;
    let turn = match (a.turn_rate_ratio, a.turn_rate_radps) {
        (Some(r), _) => finite("turn-rate-ratio", r)? * g / vc,
        (_, Some(p)) => finite("turn-rate-radps", p)?,
        _ => unreachable!("clap requires one of the turn-rate arguments"),
    };
    let turn = within("turn-rate-radps", turn, MAX_TURN_RATE_RADPS, "rad/s")?;
    let mut inputs = json!({
        "airspeed_mps": airspeed, "speed_ratio": airspeed / vc, "alpha_rad": alpha, "beta_rad": beta,
        "turn_rate_radps": turn, "turn_rate_ratio": turn * vc / g, "mach": ac.mach(airspeed),
    });
    if a.common.method == Method::Numeric {
        let c = &a.common;
        let ms = multistart_mach(
            &ac,
            airspeed,
            alpha,
            beta,
            turn,
            c.starts as usize,
            c.seed,
            &NumericParams::default(),
        );
        return emit(
            &ac,
            "mach",
            inputs,
            &ms.trims,
            c.json,
            Some(numeric_summary(&ms, c.starts, c.seed)),
        );
    }
    let mut solver = MachSolver::new(&ac);
    let sol = solver.solve(airspeed, alpha, beta, turn);
    inputs["case"] = json!(sol.case.name());
    emit(&ac, "mach", inputs, &sol.roots, a.common.json, None)
}

fn emit(
    ac: &Aircraft,
    mode: &str,
    inputs: serde_json::Value,
    roots: &[Root],
    as_json: bool,
    numeric: Option<serde_json::Value>,
) -> Result<u8, CliError> {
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
            "model": {"name": ac.name, "vc_mps": ac.vc_mps(), "mach_dependent": ac.is_mach_dependent()},
            "inputs": inputs,
            "real_count": roots.iter().filter(|r| r.is_real()).count(),
            "solutions": roots,
        });
        if let Some(n) = numeric {
            v["numeric"] = n;
        }
        serde_json::to_writer_pretty(&mut out, &v)?;
        writeln!(out)?;
    } else {
        write!(out, "{}", table(ac, mode, &inputs, roots))?;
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

/// The human table: one row per candidate root.
pub fn table(ac: &Aircraft, mode: &str, inputs: &serde_json::Value, roots: &[Root]) -> String {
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
        "{:>2}  {:<26} {:>9} {:>9} {:>10} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9}\n",
        "#",
        "status",
        "V/v_c",
        "V m/s",
        "psidot*vc/g",
        "psidot r/s",
        "theta",
        "phi",
        "T/W",
        "d_a deg",
        "d_e deg",
        "d_r deg"
    );
    let f = |x: f64, w: usize, p: usize| {
        if x.is_finite() {
            format!("{x:>w$.p$}")
        } else {
            format!("{:>w$}", "-")
        }
    };
    let deg = 180.0 / std::f64::consts::PI;
    for (i, r) in roots.iter().enumerate() {
        s += &format!(
            "{:>2}  {:<26} {} {} {} {} {} {} {} {} {} {}",
            i,
            r.status.name(),
            f(r.speed_ratio, 9, 4),
            f(r.airspeed_mps, 9, 2),
            f(r.turn_rate_ratio, 10, 4),
            f(r.turn_rate_radps, 9, 4),
            f(r.theta_rad, 8, 4),
            f(r.phi_rad, 8, 4),
            f(r.thrust_over_weight, 9, 4),
            f(r.aileron_rad * deg, 9, 3),
            f(r.elevator_rad * deg, 9, 3),
            f(r.rudder_rad * deg, 9, 3),
        );
        if r.is_real() {
            s += &format!("  residual {:.1e}", r.residual);
        }
        s.push('\n');
    }
    s += "\nangles in rad, deflections in deg; '-' where the status leaves a value undefined\n";
    s
}
