//! Writes `schemas/*.json` from the code: `cargo run -p trim-sweep --example write_schemas`.
fn main() {
    let dir = &format!(
        "{}/../../schemas",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR")
    );
    std::fs::create_dir_all(dir).expect("create schemas/");
    for (name, schema) in trim_sweep::schema::all_schemas() {
        let text = serde_json::to_string_pretty(&schema).expect("schema JSON") + "\n";
        std::fs::write(format!("{dir}/{name}"), text).expect("write schema");
        println!("schemas/{name}");
    }
}
