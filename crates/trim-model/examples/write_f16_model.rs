//! Writes the Stevens & Lewis F-16 model file from the book's tables:
//! `cargo run -p trim-model --example write_f16_model` (run from the repository root) writes
//! `fixtures/aircraft/stevens-lewis-f16.toml`.
use trim_model::f16::stevens_lewis_f16_toml;

fn main() {
    let src = "fixtures/aircraft/source/stevens-lewis-f16-tables.json";
    let out = "fixtures/aircraft/stevens-lewis-f16.toml";
    let json = std::fs::read_to_string(src).unwrap_or_else(|e| panic!("{src}: {e}"));
    let text = stevens_lewis_f16_toml(&json).unwrap_or_else(|e| panic!("{src}: {e}"));
    std::fs::write(out, text).unwrap_or_else(|e| panic!("{out}: {e}"));
    println!("wrote {out}");
}
