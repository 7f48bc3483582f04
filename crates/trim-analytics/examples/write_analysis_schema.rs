//! Writes `schemas/trim_mcap.Analysis.json` from the code:
//! `cargo run -p trim-analytics --example write_analysis_schema`.
fn main() {
    let path = format!(
        "{}/../../schemas/{}.json",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"),
        trim_analytics::annotate::ANALYSIS_SCHEMA_NAME
    );
    let text = serde_json::to_string_pretty(&trim_analytics::annotate::analysis_schema())
        .expect("schema JSON")
        + "\n";
    std::fs::write(&path, text).expect("write schema");
    println!("{path}");
}
