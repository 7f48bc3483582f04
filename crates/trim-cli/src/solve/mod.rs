//! `trim-mcap solve subsonic|mach|condition`: every trim at one point, as a table or as
//! JSON. `condition.rs` solves a flight condition, `output.rs` prints.
use anyhow::anyhow;
use clap::{Args, Subcommand};
use serde_json::json;
use trim_solver::mach::MachSolver;
use trim_solver::numeric::{multistart_mach, multistart_subsonic, MultiStart, NumericParams};
use trim_solver::subsonic::SubsonicSolver;

use crate::exit::CliError;
use crate::model_arg::ModelArgs;

mod checks;
mod condition;
mod jsbsim_ic;
mod linear_out;
mod output;

use checks::{finite, within, MAX_AIRSPEED_MPS, MAX_ANGLE_RAD, MAX_TURN_RATE_RADPS};
use output::{emit, Print};

#[derive(Debug, Args)]
pub struct SolveArgs {
    #[command(subcommand)]
    mode: SolveMode,
}

#[derive(Debug, Subcommand)]
enum SolveMode {
    /// Mach effects ignored: every trim at (θ, φ, α, β), at most two (eqs 13–27).
    Subsonic(SubsonicArgs),
    /// Mach effects included: every trim at (‖v‖, α, β, ψ̇), up to eight per control cell
    /// (eqs 38–57).
    Mach(MachArgs),
    /// Every trim at a flight condition: airspeed, altitude, climb angle, turn rate, sideslip.
    Condition(condition::ConditionArgs),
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
    #[command(flatten)]
    model: ModelArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also the stability of every real trim: eigenvalues of the linearised dynamics
    /// (controls held), named modes, stable or not.
    #[arg(long)]
    stability: bool,
    /// Also the linear model of every real trim: A, B, C, D of the twelve-state 6-DOF
    /// (docs/linear-models.md), the reduced model the stability uses, and the longitudinal and
    /// lateral blocks of wings-level trims.
    #[arg(long)]
    linearize: bool,
    /// Keep only trims inside every table of the model (α, β, Mach, altitude, each control):
    /// the others are reported with status `outside_tables` (the model file's `extrapolate =
    /// true` finds trims of the extrapolated tables too; without this flag they are marked
    /// `extrapolated`).
    #[arg(long)]
    within_tables: bool,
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
    /// JSBSim models: write one JSBSim initialization file per real trim into DIR
    /// (`trim-K.xml`, the K-th real trim of the output).
    #[arg(long, value_name = "DIR")]
    jsbsim_ic: Option<std::path::PathBuf>,
}

impl Common {
    fn print(&self) -> Print<'_> {
        Print {
            json: self.json,
            stability: self.stability,
            linearize: self.linearize,
            within_tables: self.within_tables,
            jsbsim_ic: self.jsbsim_ic.as_deref(),
        }
    }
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
        SolveMode::Condition(a) => condition::run(a),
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
    let ac = a.common.model.resolve()?;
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
            c.print(),
            Some(numeric_summary(&ms, c.starts, c.seed)),
        );
    }
    let mut solver = SubsonicSolver::new(&ac).map_err(CliError::usage)?;
    let roots = solver.solve_all(theta, phi, alpha, beta).to_vec();
    emit(&ac, "subsonic", inputs, &roots, a.common.print(), None)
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
    let ac = a.common.model.resolve()?;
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
        "altitude_m": ac.altitude_m,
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
            c.print(),
            Some(numeric_summary(&ms, c.starts, c.seed)),
        );
    }
    let mut solver = MachSolver::new(&ac);
    let cells = solver.solve_cells(airspeed, alpha, beta, turn);
    let cases: Vec<&str> = cells.iter().map(|c| c.case.name()).collect();
    inputs["case"] = if cases.len() == 1 {
        json!(cases[0])
    } else {
        json!(cases)
    };
    let roots: Vec<_> = cells.iter().flat_map(|c| c.roots).collect();
    emit(&ac, "mach", inputs, &roots, a.common.print(), None)
}
