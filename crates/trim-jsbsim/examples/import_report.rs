//! Imports one JSBSim aircraft and prints the report: `cargo run -p trim-jsbsim --example
//! import_report -- PATH/aircraft/f16/f16.xml [ALTITUDE_M]`.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&args[1]);
    let altitude_m = args
        .get(2)
        .map_or(0.0, |a| a.parse().expect("altitude in m"));
    let opts = trim_jsbsim::Options {
        altitude_m,
        ..Default::default()
    };
    match trim_jsbsim::import(path, &opts) {
        Ok(i) => print!("{}", i.report.text()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
