//! The `trim-mcap` binary: everything lives in the `trim_cli` library.
fn main() -> std::process::ExitCode {
    trim_cli::run()
}
