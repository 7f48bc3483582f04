//! The axes of a condition sweep (`mode = "condition"`): which may be left out, and the
//! load factor as the alternative to the turn rate.
//!
//! ```toml
//! mode = "condition"
//! model = "stevens-lewis-f16"
//! [axes.altitude]              # outermost; or `altitude_m = 3000.0`
//! unit = "m"
//! values = [0.0, 5000.0, 10000.0]
//! [axes.turn_rate]             # or [axes.load_factor] with unit = "g" (n ≥ 1)
//! unit = "radps"               # or "deg/s"
//! values = [0.0, 0.1, 0.2]
//! [axes.climb_angle]           # optional, 0 when absent; "rad" or "deg"
//! [axes.beta]                  # optional, 0 when absent
//! [axes.airspeed]              # fastest: the axis families are tracked along
//! unit = "mps"                 # or "kt", "ft/s", "mach" (at each altitude's speed of sound)
//! start = 100.0
//! stop = 250.0
//! step = 10.0
//! ```
//!
//! A load factor n is a level or climbing coordinated turn at that n: the specific force's
//! magnitude over g, so n² = 1 + (‖v‖ cos γ ψ̇ / g)² and ψ̇ = g √(n² − 1) / (‖v‖ cos γ),
//! turning right. It is converted at each point (it depends on the airspeed and γ there).

use toml::{Table, Value};

use trim_solver::Aircraft;

/// Units of a condition sweep's turn axis (`g` under `[axes.load_factor]` only).
pub(crate) const TURN_UNITS: &[&str] = &["radps", "deg/s", "g"];

/// Units of a condition sweep's airspeed axis.
pub(crate) const AIRSPEED_UNITS: &[&str] = &["mps", "kt", "ft/s", "mach"];

/// The turn rate ψ̇ (rad/s) of a coordinated turn at load factor `n` (≥ 1), airspeed `v` and
/// climb angle `gamma`, with gravity `g`.
pub fn turn_rate_of_load_factor(n: f64, v: f64, gamma: f64, g: f64) -> f64 {
    g * (n * n - 1.0).max(0.0).sqrt() / (v * gamma.cos())
}

/// A condition sweep's grid point in SI units: the Mach axis times the altitude's speed of
/// sound, the load factor as ψ̇ ([`turn_rate_of_load_factor`]); the other axes are SI already
/// ([`crate::spec::SweepSpec::resolve`]).
pub fn resolve_point(p: [f64; 4], units: &[String; 4], ac: &Aircraft) -> [f64; 4] {
    let v = if units[3] == "mach" {
        p[3] * ac.air.speed_of_sound_mps
    } else {
        p[3]
    };
    let turn = if units[0] == "g" {
        turn_rate_of_load_factor(p[0], v, p[1], ac.mass.gravity_mps2)
    } else {
        p[0]
    };
    [turn, p[1], p[2], v]
}

/// The axes table with a condition sweep's defaults filled in (β and γ zero, no turn) and
/// `[axes.load_factor]` moved to the turn axis with unit `g`; `err(field, expected)` makes
/// the error.
pub(crate) fn with_defaults<E>(axes: &Table, err: &dyn Fn(&str, &str) -> E) -> Result<Table, E> {
    let mut out = axes.clone();
    let zero = |unit: &str| {
        let mut t = Table::new();
        t.insert("unit".into(), Value::String(unit.into()));
        t.insert("values".into(), Value::Array(vec![Value::Float(0.0)]));
        Value::Table(t)
    };
    if let Some(Value::Table(t)) = axes.get("turn_rate") {
        if t.get("unit").and_then(Value::as_str) == Some("g") {
            return Err(err(
                "axes.turn_rate.unit",
                "radps or deg/s (a load factor goes in [axes.load_factor])",
            ));
        }
    }
    if let Some(lf) = out.remove("load_factor") {
        if axes.contains_key("turn_rate") {
            return Err(err(
                "axes.load_factor",
                "either [axes.turn_rate] or [axes.load_factor], not both",
            ));
        }
        let Value::Table(t) = &lf else {
            return Err(err("axes.load_factor", "a table"));
        };
        if t.get("unit").and_then(Value::as_str) != Some("g") {
            return Err(err("axes.load_factor.unit", "\"g\""));
        }
        out.insert("turn_rate".into(), lf);
    }
    for (name, unit) in [
        ("turn_rate", "radps"),
        ("climb_angle", "rad"),
        ("beta", "rad"),
    ] {
        if !out.contains_key(name) {
            out.insert(name.into(), zero(unit));
        }
    }
    Ok(out)
}
