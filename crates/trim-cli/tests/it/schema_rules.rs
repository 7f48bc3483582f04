//! One validation of every message against its channel's schema, on every path: a message that
//! breaks a type, presence, length, minimum or allowed-value rule of its schema is counted as a
//! schema violation, left out of the analysis and reported (exit 3), with `--out` and without,
//! whether or not the analysis reads the field.
use crate::generate::{gen, SMALL};
use crate::hostile::{analyze_json, rewrite, stderr, trims};

type Edit = fn(&mut serde_json::Value);

/// (what, the topic kind it edits, the edit, the field the report names).
const CASES: [(&str, &str, Edit, &str); 9] = [
    (
        "a string where a number belongs, in a field analyze does not keep",
        "/branch_",
        |v| v["residual"] = "tiny".into(),
        "residual",
    ),
    (
        "a required field missing",
        "/branch_",
        |v| drop(v.as_object_mut().unwrap().remove("stable")),
        "stable",
    ),
    (
        "a required field null",
        "/branch_",
        |v| v["stable"] = serde_json::Value::Null,
        "stable",
    ),
    (
        "a fixed-length array one short",
        "/branch_",
        |v| drop(v["eigenvalues_re"].as_array_mut().unwrap().pop()),
        "eigenvalues_re_7",
    ),
    (
        "a fixed-length array one long",
        "/branch_",
        |v| v["eigenvalues_re"].as_array_mut().unwrap().push(0.0.into()),
        "eigenvalues_re_7",
    ),
    (
        "an integer below its minimum",
        "/branch_",
        |v| v["unstable_count"] = (-1).into(),
        "unstable_count",
    ),
    (
        "a status code the schema does not list",
        "/branch_",
        |v| v["status_code"] = 99.into(),
        "status_code",
    ),
    (
        "an empty event",
        "/trim/events",
        |v| *v = serde_json::json!({}),
        "kind",
    ),
    (
        "a variable-length array that is not one",
        "/trim/points",
        |v| v["root_status_codes"] = 3.into(),
        "root_status_codes",
    ),
];

#[test]
fn every_rule_of_the_schema_is_checked_on_every_path() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q", "--stability"])
        .status
        .success());
    let good = dir.path().join("s.mcap");
    let (o, all) = analyze_json(&good, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(all["files"][0]["schema_violations"], 0);
    for (k, (what, topic, edit, field)) in CASES.into_iter().enumerate() {
        let bad = dir.path().join(format!("bad{k}.mcap"));
        let mut done = false;
        rewrite(&good, &bad, |t, _, data| {
            if done || !t.contains(topic) {
                return Some(data);
            }
            done = true;
            let mut v: serde_json::Value = serde_json::from_slice(&data).unwrap();
            edit(&mut v);
            Some(serde_json::to_vec(&v).unwrap())
        });
        assert!(done, "{what}: the sweep has a {topic} message");
        for extra in [
            &[][..],
            &[
                "--out",
                dir.path().join(format!("out{k}")).to_str().unwrap(),
            ][..],
        ] {
            let (o, v) = analyze_json(&bad, extra);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(3), "{what} {extra:?}: {err}");
            assert_eq!(v["files"][0]["schema_violations"], 1, "{what} {extra:?}");
            assert!(
                err.contains(&format!("`{field}`")),
                "{what} {extra:?}: {err}"
            );
            if topic == "/branch_" {
                assert_eq!(
                    trims(&v),
                    trims(&all) - 1,
                    "{what}: the trim is not counted"
                );
            }
        }
    }
}

/// Throttle limits on a model without an engine: the thrust is not judged, and the summary
/// says so (JSON null, "not judged") instead of a saturation of 0 %.
#[test]
fn throttle_limits_without_an_engine_are_not_judged() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "s.mcap", &["-q"]).status.success());
    let limits = dir.path().join("limits.toml");
    let mut text = String::from("[thrust]\nunit = \"throttle\"\nmin = 0.0\nmax = 1.0\n");
    for s in ["aileron", "elevator", "rudder"] {
        text += &format!("[{s}]\nunit = \"deg\"\nmin = -20.0\nmax = 20.0\n");
    }
    std::fs::write(&limits, text).unwrap();
    let file = dir.path().join("s.mcap");
    let (o, v) = analyze_json(&file, &["--saturation", limits.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for b in v["branches"].as_array().unwrap() {
        let f = &b["saturated_fraction"];
        assert!(f["thrust"].is_null(), "{f}");
        assert!(f["elevator"].is_number() && f["any"].is_number(), "{f}");
    }
    let o = crate::bin()
        .arg("analyze")
        .arg(&file)
        .args(["--saturation", limits.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("not judged"));
}
