//! `--model NAME|FILE`, with `--cg-m X,Y,Z` and `--altitude-m H`: a built-in model by name or
//! a model file, its CG moved and its air taken at an altitude.
use anyhow::anyhow;
use clap::Args;
use nalgebra::Vector3;
use trim_solver::model::parse_model;
use trim_solver::model::{Aircraft, BUILTIN_MODELS};

use crate::exit::CliError;

/// The model flags shared by `solve` and `generate`.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// A built-in model (paper-fighter, paper-transonic, stevens-lewis-f16) or a model file
    /// (TOML, docs/model-format.md).
    #[arg(long, default_value = "paper-fighter")]
    pub model: String,
    /// CG from the model's aero reference point, body axes (x forward, y right, z down), m:
    /// `X,Y,Z`. The book F-16's xcg = 0.30 is `0.1725168,0,0`.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_cg)]
    pub cg_m: Option<[f64; 3]>,
    /// Altitude of the air, m (models with an atmosphere; the default is sea level).
    #[arg(long, allow_negative_numbers = true)]
    pub altitude_m: Option<f64>,
}

/// `X,Y,Z` in metres.
pub fn parse_cg(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("expected three numbers X,Y,Z in metres, got `{s}`");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p.parse::<f64>().map_err(|_| bad())?;
        if !o.is_finite() {
            return Err(bad());
        }
    }
    Ok(out)
}

/// A built-in name or the path of a model file.
pub fn resolve_model(arg: &str) -> Result<Aircraft, CliError> {
    if let Some(ac) = Aircraft::builtin(arg) {
        return Ok(ac);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(CliError::usage(anyhow!(
            "--model `{arg}`: expected a built-in model ({}) or the path of a model file, and no such file exists",
            BUILTIN_MODELS.join(", ")
        )));
    }
    let text = crate::inputs::read_text(path, "model file")?;
    Ok(parse_model(&text, &path.display().to_string())?)
}

/// The model with its CG and altitude set; `source` names where each came from in errors
/// (`--cg-m`, or a sweep file's field).
pub fn place(
    ac: Aircraft,
    cg_m: Option<([f64; 3], &str)>,
    altitude_m: Option<(f64, &str)>,
) -> Result<Aircraft, CliError> {
    let mut ac = ac;
    if let Some((cg, source)) = cg_m {
        ac = ac
            .with_cg(Vector3::from(cg))
            .map_err(|e| CliError::usage(anyhow!("{source}: {e}")))?;
    }
    if let Some((h, source)) = altitude_m {
        ac = ac
            .at_altitude(h)
            .map_err(|e| CliError::usage(anyhow!("{source}: {e}")))?;
    }
    Ok(ac)
}

impl ModelArgs {
    /// The model these flags name, placed.
    pub fn resolve(&self) -> Result<Aircraft, CliError> {
        place(
            resolve_model(&self.model)?,
            self.cg_m.map(|c| (c, "--cg-m")),
            self.altitude_m.map(|h| (h, "--altitude-m")),
        )
    }
}
