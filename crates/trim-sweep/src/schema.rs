//! JSON Schemas of the messages, in the subset Lichtblick accepts: root `"type": "object"`, no
//! `$ref`, no type arrays, no `null`, no arrays of arrays. The files in `schemas/` are these
//! functions' output; a test fails when they drift.

use serde_json::{json, Map, Value};

use crate::spec::Mode;

/// Schema name of the branch messages.
pub const TRIM_SCHEMA_NAME: &str = "trim_mcap.Trim";

/// Schema name of the `/trim/points` messages of a mode.
pub fn point_schema_name(mode: Mode) -> String {
    match mode {
        Mode::Subsonic => "trim_mcap.SubsonicPoint".into(),
        Mode::Mach => "trim_mcap.MachPoint".into(),
    }
}

fn num(d: &str) -> Value {
    json!({"type": "number", "description": d})
}
fn int(d: &str) -> Value {
    json!({"type": "integer", "minimum": 0, "description": d})
}
fn boolean(d: &str) -> Value {
    json!({"type": "boolean", "description": d})
}
fn string(d: &str) -> Value {
    json!({"type": "string", "description": d})
}
fn numbers(n: usize, d: &str) -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n, "description": d})
}

fn object(title: &str, description: &str, fields: Vec<(&str, Value)>) -> Value {
    let required: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
    let mut props = Map::new();
    for (k, v) in fields {
        props.insert(k.to_string(), v);
    }
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": props,
        "required": required,
    })
}

/// The branch message ([`crate::TrimMessage`]).
pub fn trim_schema() -> Value {
    let status_enum: Vec<Value> = trim_solver::RootStatus::ALL
        .iter()
        .map(|s| json!({"title": s.name(), "const": s.code()}))
        .collect();
    object(
        TRIM_SCHEMA_NAME,
        "One real trim on one branch of the trim set. Body axes x forward, y right, z down.",
        vec![
            (
                "grid_index",
                int("index of the grid point in the whole sweep"),
            ),
            ("branch", int("branch (channel) number")),
            ("mode", string("subsonic or mach")),
            (
                "status",
                string("root status name; always real on branch channels"),
            ),
            (
                "status_code",
                json!({"type": "integer", "description": "root status code", "oneOf": status_enum}),
            ),
            (
                "speed_ratio",
                num("airspeed over v_c = sqrt(mg / (rho S / 2))"),
            ),
            ("airspeed_mps", num("airspeed, m/s")),
            ("mach", num("Mach number")),
            ("turn_rate_ratio", num("heading rate times v_c / g")),
            ("turn_rate_radps", num("heading rate, rad/s")),
            ("theta_rad", num("pitch angle, rad")),
            ("phi_rad", num("roll angle, rad")),
            ("alpha_rad", num("angle of attack, rad")),
            ("beta_rad", num("sideslip angle, rad")),
            ("e3", numbers(3, "inertial down direction in body axes")),
            (
                "h",
                numbers(
                    4,
                    "h of eq (3): [T/mg, (V/v_c)^2 da, (V/v_c)^2 de, (V/v_c)^2 dr]",
                ),
            ),
            ("thrust_over_weight", num("thrust over weight")),
            ("thrust_n", num("thrust, N")),
            (
                "aileron_rad",
                num("aileron deflection, rad (0 where deflections_defined is false)"),
            ),
            ("elevator_rad", num("elevator deflection, rad")),
            ("rudder_rad", num("rudder deflection, rad")),
            (
                "deflections_defined",
                boolean("false at zero airspeed, where deflections do not act"),
            ),
            (
                "residual",
                num("scaled residual on the full equations of motion"),
            ),
            (
                "near_double_root",
                boolean("the point's roots nearly coincide"),
            ),
        ],
    )
}

/// The `/trim/points` message of a mode ([`crate::PointMessage`]).
pub fn point_schema(mode: Mode) -> Value {
    let mut fields = vec![(
        "grid_index",
        int("index of the grid point in the whole sweep"),
    )];
    let desc = |f: &str| match f {
        "alpha_rad" => "angle of attack, rad",
        "beta_rad" => "sideslip angle, rad",
        "theta_rad" => "pitch angle, rad",
        "phi_rad" => "roll angle, rad",
        "airspeed_mps" => "airspeed, m/s",
        _ => "heading rate, rad/s",
    };
    for f in mode.param_fields() {
        fields.push((f, num(desc(f))));
    }
    fields.extend([
        ("real_count", int("real trims at this point")),
        ("no_real_trim", boolean("true where no trim exists")),
        ("root_status_codes", json!({"type": "array", "items": {"type": "integer"}, "description": "status code of each branch's root, branch order"})),
        ("root_statuses", string("status names, comma-separated, branch order")),
    ]);
    object(
        &point_schema_name(mode),
        "The status of every candidate root at one grid point.",
        fields,
    )
}

/// Every committed schema: (file name under `schemas/`, schema).
pub fn all_schemas() -> Vec<(String, Value)> {
    vec![
        (format!("{TRIM_SCHEMA_NAME}.json"), trim_schema()),
        (
            format!("{}.json", point_schema_name(Mode::Subsonic)),
            point_schema(Mode::Subsonic),
        ),
        (
            format!("{}.json", point_schema_name(Mode::Mach)),
            point_schema(Mode::Mach),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_schemas_match_the_code() {
        let dir = &format!(
            "{}/../../schemas",
            std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR")
        );
        for (name, schema) in all_schemas() {
            let want = serde_json::to_string_pretty(&schema).unwrap() + "\n";
            let got = std::fs::read_to_string(format!("{dir}/{name}")).unwrap_or_default();
            assert!(got == want, "schemas/{name} drifted from the code: run `cargo run -p trim-sweep --example write_schemas`");
        }
    }

    #[test]
    fn schemas_stay_in_the_lichtblick_subset() {
        fn walk(v: &Value) {
            match v {
                Value::Object(m) => {
                    assert!(!m.contains_key("$ref"));
                    if let Some(t) = m.get("type") {
                        assert!(t.is_string(), "type arrays are not accepted: {t}");
                        assert_ne!(t, "null");
                    }
                    if m.get("type") == Some(&json!("array")) {
                        assert_ne!(
                            m["items"]["type"], "array",
                            "arrays of arrays are not accepted"
                        );
                    }
                    m.values().for_each(walk);
                }
                Value::Array(a) => a.iter().for_each(walk),
                _ => {}
            }
        }
        for (_, s) in all_schemas() {
            assert_eq!(s["type"], "object");
            walk(&s);
        }
    }
}
