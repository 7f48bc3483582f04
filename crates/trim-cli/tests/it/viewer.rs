//! The files in a real viewer: Foxglove Studio (the `@foxglove/studio-base` 1.48.0 app
//! bundle) in headless Chromium, driven by `tests/viewer/check.mjs`, each file with the layout
//! shipped for it. What the page shows is read from the page and judged here against the file
//! itself (`trim-mcap info --json`):
//!
//! - no page error, and the Problems list empty (a schema the viewer's parser rejects shows
//!   up there, "Error in topic ...": `schema::lichtblick_violations` keeps its rules);
//! - every channel of the file in the topic list, with its schema and message count, and no
//!   topic the file does not have;
//! - every panel of the layout drawing data: plots and the state-transition panel coloured
//!   points or bars, the 3D panel the aircraft (its airframe colour), the log and raw-message
//!   panels their text.
//!
//! Screenshots go to `$CARGO_TARGET_TMPDIR/viewer/` (printed); with
//! `TRIM_MCAP_UPDATE_SCREENSHOTS=1` also to `docs/images/` for the README.
//!
//! Needs Chromium (`chromium` on PATH or `$TRIM_MCAP_CHROMIUM`), Node.js and what
//! `scripts/install-viewer.sh` installs (`$TRIM_MCAP_VIEWER_DIR`, default
//! `~/.cache/trim-mcap/viewer`). Required under the test command (TRIM_MCAP_REQUIRE_READERS=1);
//! elsewhere skipped with a `SKIPPED, NOT PASSED` line when a part is missing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{json, Value};

use crate::bin;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TRIM_MCAP_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |d| d.join(name)))
        .find(|p| p.is_file())
}

fn vendor() -> PathBuf {
    std::env::var_os("TRIM_MCAP_VIEWER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let home = std::env::var_os("HOME").unwrap_or_default();
            Path::new(&home).join(".cache/trim-mcap/viewer")
        })
}

fn run(args: &[&str]) {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "trim-mcap {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The file's channels: topic → (schema name, message count).
fn channels(file: &Path) -> BTreeMap<String, (String, u64)> {
    let out = bin().args(["info", "--json"]).arg(file).output().unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    v["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["topic"].as_str().unwrap().to_string(),
                (
                    c["schema_name"].as_str().unwrap().to_string(),
                    c["message_count"].as_u64().unwrap(),
                ),
            )
        })
        .collect()
}

/// 50 ms before the file's first `/viz/log` message, as the RFC 3339 time the viewer's
/// `time` URL parameter takes (log times count from the Unix epoch).
fn first_log(file: &Path) -> String {
    let t = crate::generate::messages(file)
        .into_iter()
        .filter(|(topic, ..)| topic == "/viz/log")
        .map(|(_, t, _)| t)
        .min()
        .expect("the sweep has a log entry");
    let t = t.saturating_sub(50_000_000);
    format!(
        "1970-01-01T00:00:{:02}.{:09}Z",
        t / 1_000_000_000,
        t % 1_000_000_000
    )
}

/// What each panel must show to count as drawing data, by the panel's type (its id's prefix).
fn judge_panel(case: &str, p: &Value) {
    let id = p["id"].as_str().unwrap();
    let kind = id.split('!').next().unwrap();
    assert!(
        p["found"].as_bool().unwrap(),
        "{case}: panel {id} not on the page"
    );
    let saturated = p["saturated_px"].as_u64().unwrap();
    let text = p["text"].as_str().unwrap();
    match kind {
        // Coloured points or bars (the panels' chrome is grey; legends are off).
        // (A plot of the current trim's eight eigenvalues draws a few points of a few pixels.)
        "Plot" | "StateTransitions" => assert!(
            saturated >= 4,
            "{case}: panel {id} draws no data ({saturated} coloured pixels)"
        ),
        // The aircraft, in its airframe colour (`viz::AIRFRAME_RGB`).
        "3D" => assert!(
            p["airframe_px"].as_u64().unwrap() >= 200,
            "{case}: panel {id} shows no aircraft ({} airframe pixels)",
            p["airframe_px"]
        ),
        "RosOut" => assert!(
            text.contains("grid point"),
            "{case}: panel {id} shows no log entry: {text:?}"
        ),
        "RawMessages" => assert!(
            text.contains("grid_index"),
            "{case}: panel {id} shows no message: {text:?}"
        ),
        _ => panic!("{case}: panel {id}: no rule for panels of type {kind}"),
    }
}

fn judge(case: &Value, file: &Path) {
    let name = case["name"].as_str().unwrap();
    assert_eq!(
        case["page_errors"],
        json!([]),
        "{name}: the page reported errors"
    );
    assert_eq!(
        case["problems"],
        json!([]),
        "{name}: the viewer lists problems"
    );
    let shown: BTreeMap<String, (String, u64)> = case["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            (
                t["topic"].as_str().unwrap().to_string(),
                (
                    t["schema"].as_str().unwrap_or("").to_string(),
                    t["count"].as_u64().unwrap_or(u64::MAX),
                ),
            )
        })
        .collect();
    assert_eq!(
        shown,
        channels(file),
        "{name}: the topic list differs from the file"
    );
    for p in case["panels"].as_array().unwrap() {
        judge_panel(name, p);
    }
}

/// `report.html` of `analyze --out` in the same Chromium: no error, every section with its
/// content, the plots drawn inline.
fn judge_report(r: &Value) {
    assert_eq!(r["page_errors"], json!([]), "report.html: page errors");
    let sections: BTreeMap<&str, &Value> = r["sections"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (s["id"].as_str().unwrap(), s))
        .collect();
    for id in [
        "files",
        "branches",
        "saturation",
        "events",
        "plots",
        "classify",
    ] {
        let s = sections
            .get(id)
            .unwrap_or_else(|| panic!("report.html: no section {id}: {r}"));
        assert!(
            s["text_chars"].as_u64().unwrap() > 20,
            "report.html: section {id} is empty"
        );
    }
    // A row per branch (two) and the header; a row per event kind and per listed event.
    assert!(sections["branches"]["rows"].as_u64().unwrap() >= 3);
    assert!(sections["events"]["rows"].as_u64().unwrap() >= 4);
    // Two plots per branch, each drawn (its marks on the page).
    assert_eq!(r["svgs"].as_u64().unwrap(), 4, "report.html: plots {r}");
    eprintln!("viewer: report.html screenshot {}", r["screenshot"]);
}

#[test]
fn foxglove_studio_shows_every_channel_and_every_panel() {
    let required = std::env::var("TRIM_MCAP_REQUIRE_READERS").is_ok_and(|v| v == "1");
    let chromium = chromium();
    let vendor = vendor();
    let viewer = repo().join("tests/viewer");
    let have_bundle = vendor.join("studio-base/assets/index.js").is_file();
    let have_puppeteer = viewer.join("node_modules/puppeteer-core").is_dir();
    if chromium.is_none() || !have_bundle || !have_puppeteer {
        let what = format!(
            "Chromium {:?} (apt-get install chromium, or TRIM_MCAP_CHROMIUM), the Foxglove bundle in {} {have_bundle}, puppeteer-core {have_puppeteer} (scripts/install-viewer.sh)",
            chromium, vendor.display()
        );
        assert!(!required, "the viewer test needs {what}");
        eprintln!("SKIPPED, NOT PASSED: viewer test: needs {what}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name);
    let fixture = |name: &str| repo().join("fixtures/sweeps").join(name);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    // (a) a small subsonic sweep with --viz and stability; (b) its annotated copy; (c) an
    // F-16 Mach sweep with --viz.
    let subsonic = d("subsonic.mcap");
    run(&[
        "generate",
        "-q",
        "--viz",
        "--sweep",
        &s(&fixture("viewer-subsonic.toml")),
        "-o",
        &s(&subsonic),
    ]);
    let annotated = d("annotated.mcap");
    let analysis = d("analysis");
    run(&[
        "analyze",
        &s(&subsonic),
        "--annotate",
        &s(&annotated),
        "--out",
        &s(&analysis),
        "--saturation",
        &s(&repo().join("fixtures/limits.toml")),
    ]);
    let mach = d("f16-mach.mcap");
    run(&[
        "generate",
        "-q",
        "--viz",
        "--sweep",
        &s(&fixture("viewer-f16-mach.toml")),
        "-o",
        &s(&mach),
    ]);
    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer");
    // Each file opens just before its first log entry (check.mjs then plays it for a
    // moment): the log panel shows what arrives while playing.
    let cases = [
        ("subsonic", &subsonic, "trim-sweep", first_log(&subsonic)),
        ("annotated", &annotated, "trim-sweep", first_log(&annotated)),
        ("f16-mach", &mach, "trim-sweep-mach", first_log(&mach)),
    ];
    let job = json!({
        "vendor": vendor,
        "chromium": chromium,
        "layouts": repo().join("layouts"),
        "screenshots": shots,
        "report": s(&analysis.join("report.html")),
        "cases": cases.iter().map(|(name, file, layout, time)| json!({
            "name": name, "file": file, "layout": layout, "time": time,
        })).collect::<Vec<_>>(),
    });
    let job_file = d("job.json");
    std::fs::write(&job_file, serde_json::to_vec_pretty(&job).unwrap()).unwrap();
    let t0 = std::time::Instant::now();
    let out = Command::new("node")
        .arg(viewer.join("check.mjs"))
        .arg(&job_file)
        .current_dir(&viewer)
        .output()
        .expect("node runs");
    assert!(
        out.status.success(),
        "check.mjs failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "check.mjs report: {e}: {}",
            String::from_utf8_lossy(&out.stdout)
        )
    });
    for ((_, file, _, _), case) in cases.iter().zip(report["cases"].as_array().unwrap()) {
        eprintln!(
            "viewer: {} in {:.1} s, {} topics, screenshot {}",
            case["name"],
            case["seconds"].as_f64().unwrap(),
            case["topics"].as_array().unwrap().len(),
            case["screenshot"].as_str().unwrap()
        );
        judge(case, file);
    }
    judge_report(&report["report"]);
    eprintln!("viewer: all cases in {:.1} s", t0.elapsed().as_secs_f64());
    if std::env::var("TRIM_MCAP_UPDATE_SCREENSHOTS").is_ok_and(|v| v == "1") {
        let images = repo().join("docs/images");
        std::fs::create_dir_all(&images).unwrap();
        for name in cases.iter().map(|c| c.0).chain(["report"]) {
            std::fs::copy(
                shots.join(format!("{name}.png")),
                images.join(format!("viewer-{name}.png")),
            )
            .unwrap();
        }
    }
}
