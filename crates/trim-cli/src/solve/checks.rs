//! The checks every solve applies to its numeric inputs.
use anyhow::anyhow;

use crate::exit::CliError;

pub(super) fn finite(name: &str, x: f64) -> Result<f64, CliError> {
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
pub(super) const MAX_ANGLE_RAD: f64 = 2.0 * std::f64::consts::PI;
pub(super) const MAX_AIRSPEED_MPS: f64 = 1.0e4;
pub(super) const MAX_TURN_RATE_RADPS: f64 = 1.0e3;

/// `x` (in SI units, after `--deg`) checked against `[-max, max]`.
pub(super) fn within(name: &str, x: f64, max: f64, unit: &str) -> Result<f64, CliError> {
    if x.abs() <= max {
        Ok(x)
    } else {
        Err(CliError::usage(anyhow!(
            "--{name}: {x:e} {unit} is outside the physical range ±{max} {unit}"
        )))
    }
}
