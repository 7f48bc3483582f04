//! The limits file of `analyze --saturation`: actuator limits, an optional α/β envelope, and
//! the `[classify]` thresholds.
//!
//! ```toml
//! [thrust]
//! unit = "thrust_over_weight"   # or "n", or "throttle" (models with an engine: 0 idle,
//!                               # 1 maximum thrust at each trim's Mach and altitude)
//! min = 0.0
//! max = 1.0
//! [aileron]                     # also [elevator], [rudder]
//! unit = "deg"                  # or "rad"
//! min = -21.5
//! max = 21.5
//! [envelope]                    # optional
//! unit = "deg"
//! alpha_min = -10.0
//! alpha_max = 45.0
//! beta_min = -20.0
//! beta_max = 20.0
//! [classify]                    # optional; defaults below
//! cruise_min_speed_ratio = 1.0
//! ```

use toml::{Table, Value};

/// The four actuators, in the order used everywhere.
pub const ACTUATORS: [&str; 4] = ["thrust", "aileron", "elevator", "rudder"];

/// One actuator's range, in SI units (thrust as T/mg or N, deflections in rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower limit.
    pub min: f64,
    /// Upper limit.
    pub max: f64,
}

/// How thrust limits are stated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThrustUnit {
    /// As T/mg.
    OverWeight,
    /// In newtons.
    Newton,
    /// As the throttle the thrust needs (models with an engine: 0 is idle, 1 maximum thrust at
    /// each trim's own Mach and altitude, the `throttle` column of the Trim message).
    Throttle,
}

/// The α/β envelope, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// α range.
    pub alpha: Range,
    /// β range.
    pub beta: Range,
}

/// Thresholds of the cruise / spin / other classification. See the README for the reasoning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classify {
    /// Cruise: ‖v‖/v_c at least this (enough dynamic pressure to carry the weight at C_L ≤ 1).
    pub cruise_min_speed_ratio: f64,
    /// Cruise: load factor at most this.
    pub cruise_max_load_factor: f64,
    /// Cruise: α at most this (rad).
    pub cruise_max_alpha_rad: f64,
    /// Spin: ‖v‖/v_c at most this.
    pub spin_max_speed_ratio: f64,
    /// Spin: |ψ̇|v_c/g at least this.
    pub spin_min_turn_rate_ratio: f64,
    /// Spin: α at least this (rad): spins are flown stalled.
    pub spin_min_alpha_rad: f64,
}

impl Default for Classify {
    fn default() -> Self {
        Self {
            cruise_min_speed_ratio: 1.0,
            cruise_max_load_factor: 2.0,
            cruise_max_alpha_rad: 15f64.to_radians(),
            spin_max_speed_ratio: 0.8,
            spin_min_turn_rate_ratio: 1.0,
            spin_min_alpha_rad: 20f64.to_radians(),
        }
    }
}

/// A parsed limits file.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Thrust range and how it is stated.
    pub thrust: (Range, ThrustUnit),
    /// Aileron, elevator, rudder ranges in rad.
    pub deflections: [Range; 3],
    /// Optional envelope.
    pub envelope: Option<Envelope>,
    /// Classification thresholds.
    pub classify: Classify,
    /// The file's text, recorded in the outputs.
    pub text: String,
}

/// A limits file that could not be used: names the file and the key.
#[derive(Debug, thiserror::Error)]
#[error("{file}: key `{key}`: expected {expected}")]
pub struct LimitsError {
    /// The file.
    pub file: String,
    /// Dotted key.
    pub key: String,
    /// What was expected.
    pub expected: String,
}

impl Limits {
    /// Parses a limits file's text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, LimitsError> {
        let err = |key: &str, expected: &str| LimitsError {
            file: file.into(),
            key: key.into(),
            expected: expected.into(),
        };
        let root: Table = text.parse().map_err(|e: toml::de::Error| LimitsError {
            file: file.into(),
            key: "(file)".into(),
            expected: format!("valid TOML ({})", e.to_string().trim().replace('\n', " ")),
        })?;
        for k in root.keys() {
            if !(ACTUATORS.contains(&k.as_str()) || k == "envelope" || k == "classify") {
                return Err(err(
                    k,
                    "one of thrust, aileron, elevator, rudder, envelope, classify",
                ));
            }
        }
        let num = |t: &Table, sect: &str, key: &str| -> Result<f64, LimitsError> {
            match t.get(key) {
                Some(Value::Float(f)) if f.is_finite() => Ok(*f),
                Some(Value::Integer(i)) => Ok(*i as f64),
                Some(_) => Err(err(&format!("{sect}.{key}"), "a finite number")),
                None => Err(err(&format!("{sect}.{key}"), "a number (missing)")),
            }
        };
        let range = |t: &Table, sect: &str, lo: &str, hi: &str| -> Result<Range, LimitsError> {
            let (a, b) = (num(t, sect, lo)?, num(t, sect, hi)?);
            if a > b {
                return Err(err(
                    &format!("{sect}.{lo}"),
                    &format!("{lo} ≤ {hi} (got {a} > {b})"),
                ));
            }
            Ok(Range { min: a, max: b })
        };
        let section = |name: &str| -> Result<&Table, LimitsError> {
            match root.get(name) {
                Some(Value::Table(t)) => Ok(t),
                Some(_) => Err(err(name, "a table")),
                None => Err(err(name, "a table with unit, min and max (missing)")),
            }
        };
        let check_keys = |t: &Table, sect: &str, allowed: &[&str]| -> Result<(), LimitsError> {
            for k in t.keys() {
                if !allowed.contains(&k.as_str()) {
                    return Err(err(
                        &format!("{sect}.{k}"),
                        &format!("one of {}", allowed.join(", ")),
                    ));
                }
            }
            Ok(())
        };
        let unit = |t: &Table, sect: &str, allowed: &[&str]| -> Result<String, LimitsError> {
            match t.get("unit") {
                Some(Value::String(u)) if allowed.contains(&u.as_str()) => Ok(u.clone()),
                Some(Value::String(u)) => Err(err(
                    &format!("{sect}.unit"),
                    &format!("one of {} (got \"{u}\")", allowed.join(", ")),
                )),
                Some(_) => Err(err(&format!("{sect}.unit"), "a string")),
                None => Err(err(
                    &format!("{sect}.unit"),
                    &format!("one of {} (missing)", allowed.join(", ")),
                )),
            }
        };
        let t = section("thrust")?;
        check_keys(t, "thrust", &["unit", "min", "max"])?;
        let tu = match unit(t, "thrust", &["thrust_over_weight", "n", "throttle"])?.as_str() {
            "n" => ThrustUnit::Newton,
            "throttle" => ThrustUnit::Throttle,
            _ => ThrustUnit::OverWeight,
        };
        let thrust = (range(t, "thrust", "min", "max")?, tu);
        let mut deflections = [Range { min: 0.0, max: 0.0 }; 3];
        for (i, name) in ACTUATORS[1..].iter().enumerate() {
            let t = section(name)?;
            check_keys(t, name, &["unit", "min", "max"])?;
            let k = if unit(t, name, &["deg", "rad"])? == "deg" {
                std::f64::consts::PI / 180.0
            } else {
                1.0
            };
            let r = range(t, name, "min", "max")?;
            deflections[i] = Range {
                min: r.min * k,
                max: r.max * k,
            };
        }
        let envelope = match root.get("envelope") {
            None => None,
            Some(Value::Table(t)) => {
                check_keys(
                    t,
                    "envelope",
                    &["unit", "alpha_min", "alpha_max", "beta_min", "beta_max"],
                )?;
                let k = if unit(t, "envelope", &["deg", "rad"])? == "deg" {
                    std::f64::consts::PI / 180.0
                } else {
                    1.0
                };
                let a = range(t, "envelope", "alpha_min", "alpha_max")?;
                let b = range(t, "envelope", "beta_min", "beta_max")?;
                Some(Envelope {
                    alpha: Range {
                        min: a.min * k,
                        max: a.max * k,
                    },
                    beta: Range {
                        min: b.min * k,
                        max: b.max * k,
                    },
                })
            }
            Some(_) => return Err(err("envelope", "a table")),
        };
        let mut classify = Classify::default();
        if let Some(c) = root.get("classify") {
            let Value::Table(c) = c else {
                return Err(err("classify", "a table"));
            };
            let keys = [
                "cruise_min_speed_ratio",
                "cruise_max_load_factor",
                "cruise_max_alpha_deg",
                "spin_max_speed_ratio",
                "spin_min_turn_rate_ratio",
                "spin_min_alpha_deg",
            ];
            check_keys(c, "classify", &keys)?;
            let get = |k: &str, d: f64| -> Result<f64, LimitsError> {
                if c.contains_key(k) {
                    num(c, "classify", k)
                } else {
                    Ok(d)
                }
            };
            let d = Classify::default();
            classify = Classify {
                cruise_min_speed_ratio: get("cruise_min_speed_ratio", d.cruise_min_speed_ratio)?,
                cruise_max_load_factor: get("cruise_max_load_factor", d.cruise_max_load_factor)?,
                cruise_max_alpha_rad: get(
                    "cruise_max_alpha_deg",
                    d.cruise_max_alpha_rad.to_degrees(),
                )?
                .to_radians(),
                spin_max_speed_ratio: get("spin_max_speed_ratio", d.spin_max_speed_ratio)?,
                spin_min_turn_rate_ratio: get(
                    "spin_min_turn_rate_ratio",
                    d.spin_min_turn_rate_ratio,
                )?,
                spin_min_alpha_rad: get("spin_min_alpha_deg", d.spin_min_alpha_rad.to_degrees())?
                    .to_radians(),
            };
            if classify.cruise_max_load_factor < 1.0 {
                return Err(err("classify.cruise_max_load_factor", "a load factor ≥ 1"));
            }
        }
        Ok(Self {
            thrust,
            deflections,
            envelope,
            classify,
            text: text.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
[thrust]
unit = "thrust_over_weight"
min = 0.0
max = 1.0
[aileron]
unit = "deg"
min = -21.5
max = 21.5
[elevator]
unit = "deg"
min = -25
max = 25
[rudder]
unit = "rad"
min = -0.5
max = 0.5
"#;

    fn key_of(text: &str) -> String {
        Limits::parse(text, "l.toml").unwrap_err().key
    }

    #[test]
    fn parses_and_converts() {
        let l = Limits::parse(OK, "l.toml").unwrap();
        assert!((l.deflections[0].max - 21.5f64.to_radians()).abs() < 1e-15);
        assert_eq!(l.deflections[2].max, 0.5);
        assert_eq!(l.thrust.1, ThrustUnit::OverWeight);
        assert!(l.envelope.is_none());
    }

    #[test]
    fn bad_limits_name_the_key() {
        assert_eq!(
            key_of(&OK.replace("min = -25\nmax = 25", "min = 25\nmax = -25")),
            "elevator.min"
        );
        assert_eq!(
            key_of(&format!(
                "{OK}\n[flaps]\nunit = \"deg\"\nmin = 0\nmax = 1\n"
            )),
            "flaps"
        );
        assert_eq!(key_of(&OK.replace("unit = \"rad\"\n", "")), "rudder.unit");
        assert_eq!(
            key_of(&OK.replace("max = 21.5", "max = \"lots\"")),
            "aileron.max"
        );
        assert_eq!(
            key_of(&OK.replace("unit = \"thrust_over_weight\"", "unit = \"lbf\"")),
            "thrust.unit"
        );
        assert_eq!(
            key_of(&format!("{OK}\n[classify]\nspin_speed = 1\n")),
            "classify.spin_speed"
        );
        let e = Limits::parse(&OK.replace("[rudder]", "[rudder_x]"), "l.toml").unwrap_err();
        assert_eq!(e.key, "rudder_x");
        assert!(e.to_string().contains("l.toml"));
    }
}
