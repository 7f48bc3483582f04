//! `--model NAME|FILE`: a built-in model by name, or a model file.
use anyhow::anyhow;
use trim_solver::model::parse_model;
use trim_solver::model::{Aircraft, BUILTIN_MODELS};

use crate::exit::CliError;

/// A built-in name (`paper-fighter`, `paper-transonic`) or the path of a model file.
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
