//! `--model NAME|FILE`, with `--cg-m X,Y,Z` and `--altitude-m H`: a built-in model by name, a
//! model file (TOML) or a JSBSim aircraft (`.xml`, imported at the altitude, with
//! `--jsbsim-root` and `--set`), its CG moved and its air taken at an altitude.
use anyhow::anyhow;
use clap::Args;
use nalgebra::Vector3;
use trim_solver::model::parse_model;
use trim_solver::model::{Aircraft, BUILTIN_MODELS};

use crate::exit::CliError;

/// The model flags shared by `solve` and `generate`.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// A built-in model (paper-fighter, paper-transonic, stevens-lewis-f16), a model file
    /// (TOML, docs/model-format.md) or a JSBSim aircraft (`aircraft/NAME/NAME.xml`,
    /// docs/jsbsim.md).
    #[arg(long, default_value = "paper-fighter")]
    pub model: String,
    /// JSBSim models: the JSBSim root holding `engine/` (default: two folders above the
    /// aircraft file).
    #[arg(long, value_name = "DIR")]
    pub jsbsim_root: Option<std::path::PathBuf>,
    /// JSBSim models: freeze a property the aero reads, `PROPERTY=VALUE` (repeatable; e.g.
    /// `gear/gear-pos-norm=1` for gear down).
    #[arg(long = "set", value_name = "PROPERTY=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, f64)>,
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

/// `PROPERTY=VALUE`.
pub fn parse_set(s: &str) -> Result<(String, f64), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("expected PROPERTY=VALUE, got `{s}`"))?;
    let x = v
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("expected a finite number after `=` in `{s}`"))?;
    Ok((k.trim().to_string(), x))
}

/// Whether a model argument names a JSBSim aircraft.
pub fn is_jsbsim(arg: &str) -> bool {
    arg.ends_with(".xml") || arg.ends_with(".XML")
}

/// Imports a JSBSim aircraft at an altitude.
pub fn import_jsbsim(
    arg: &str,
    altitude_m: f64,
    set: &[(String, f64)],
    root: Option<&std::path::Path>,
) -> Result<trim_jsbsim::Imported, CliError> {
    let opts = trim_jsbsim::Options {
        altitude_m,
        set: set.iter().cloned().collect(),
        jsbsim_root: root.map(std::path::Path::to_path_buf),
    };
    trim_jsbsim::import(std::path::Path::new(arg), &opts)
        .map_err(|e| CliError::error(anyhow!("{e}")))
}

/// A built-in name or the path of a model file (a JSBSim aircraft is imported at sea level;
/// `ModelArgs::resolve` imports it at `--altitude-m`).
pub fn resolve_model(arg: &str) -> Result<Aircraft, CliError> {
    if is_jsbsim(arg) && std::path::Path::new(arg).exists() {
        return Ok(import_jsbsim(arg, 0.0, &[], None)?.aircraft);
    }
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
        let ac = if is_jsbsim(&self.model) && std::path::Path::new(&self.model).exists() {
            let h = self.altitude_m.unwrap_or(0.0);
            import_jsbsim(&self.model, h, &self.set, self.jsbsim_root.as_deref())?.aircraft
        } else {
            if !self.set.is_empty() || self.jsbsim_root.is_some() {
                return Err(CliError::usage(anyhow!(
                    "--set and --jsbsim-root apply to JSBSim models (`.xml`) only"
                )));
            }
            resolve_model(&self.model)?
        };
        place(
            ac,
            self.cg_m.map(|c| (c, "--cg-m")),
            self.altitude_m.map(|h| (h, "--altitude-m")),
        )
    }
}
