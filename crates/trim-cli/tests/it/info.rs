use crate::bin;
use std::collections::BTreeMap;
use std::path::Path;

use crate::generate::{gen, messages, SMALL};

#[test]
fn info_reports_what_the_file_holds() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "i.mcap", &["-q", "--viz"])
        .status
        .success());
    let file = dir.path().join("i.mcap");
    let out = bin().arg("info").arg(&file).arg("--json").output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut want: BTreeMap<String, u64> = BTreeMap::new();
    for (t, _, _) in messages(&file) {
        *want.entry(t).or_default() += 1;
    }
    let got: BTreeMap<String, u64> = v["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["topic"].as_str().unwrap().to_string(),
                c["message_count"].as_u64().unwrap(),
            )
        })
        .filter(|(_, n)| *n > 0)
        .collect();
    assert_eq!(got, want);
    assert_eq!(
        v["message_count"].as_u64().unwrap(),
        want.values().sum::<u64>()
    );
    assert_eq!(v["compression"][0]["compression"], "zstd");
    assert_eq!(v["metadata"]["trim-mcap"]["mode"], "subsonic");
    assert_eq!(v["attachments"][0]["name"], "sweep.toml");
    let schema_of = |topic: &str| {
        v["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["topic"] == topic)
            .unwrap()["schema_name"]
            .clone()
    };
    assert_eq!(
        schema_of("/viz/branch_0/attitude"),
        "foxglove.FrameTransform"
    );
    assert_eq!(schema_of("/viz/branch_0/helix"), "foxglove.SceneUpdate");
    assert_eq!(schema_of("/viz/log"), "foxglove.Log");
    let text = bin().arg("info").arg(&file).output().unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("/trim/subsonic/branch_0"));
}

#[test]
fn info_on_truncated_or_foreign_files_fails_clearly() {
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "t.mcap", &["-q"]).status.success());
    let bytes = std::fs::read(dir.path().join("t.mcap")).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let other = dir.path().join("sweep.toml");
    for (file, what) in [(&cut, "damaged"), (&other, "not an MCAP file")] {
        let out = bin().arg("info").arg(file).output().unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(what) && err.contains(&*file.display().to_string()),
            "{err}"
        );
    }
    let out = bin()
        .arg("info")
        .arg(dir.path().join("none.mcap"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}

/// The shipped layout is valid, every panel in the tree is configured, and every topic it
/// names is one that `generate --viz` writes for a subsonic sweep.
#[test]
fn shipped_layout_names_only_written_topics() {
    let path =
        Path::new(&std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"))
            .join("../../layouts/trim-sweep.json");
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    fn leaves(v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::String(s) => out.push(s.clone()),
            serde_json::Value::Object(m) => {
                for k in ["first", "second"] {
                    if let Some(x) = m.get(k) {
                        leaves(x, out);
                    }
                }
            }
            _ => {}
        }
    }
    let mut panels = Vec::new();
    leaves(&layout["layout"], &mut panels);
    let config = layout["configById"].as_object().unwrap();
    panels.sort();
    let mut configured: Vec<String> = config.keys().cloned().collect();
    configured.sort();
    assert_eq!(panels, configured);
    let dir = tempfile::tempdir().unwrap();
    assert!(gen(dir.path(), SMALL, "l.mcap", &["-q", "--viz"])
        .status
        .success());
    let topics: std::collections::BTreeSet<String> = messages(&dir.path().join("l.mcap"))
        .into_iter()
        .map(|m| m.0)
        .collect();
    let mut named = Vec::new();
    fn topics_in(v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    if k.starts_with('/') {
                        out.push(k.clone());
                    }
                    if let (true, Some(s)) = (
                        ["value", "topicPath", "topicToRender"].contains(&k.as_str()),
                        x.as_str(),
                    ) {
                        out.push(s.split('.').next().unwrap().to_string());
                    }
                    topics_in(x, out);
                }
            }
            serde_json::Value::Array(a) => a.iter().for_each(|x| topics_in(x, out)),
            _ => {}
        }
    }
    topics_in(&layout["configById"], &mut named);
    assert!(named.len() >= 8);
    for t in named {
        assert!(
            topics.contains(&t),
            "layout names {t}, which the sweep does not write"
        );
    }
}
