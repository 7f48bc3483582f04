//! End-to-end tests of the `trim-mcap` binary: one binary, a module per topic.
mod analyze;
mod analyze_out;
mod envelope;
mod events;
mod extrapolated;
mod f16;
mod f16_subsonic;
mod fuzz_toml;
mod generate;
mod hostile;
mod hostile_records;
mod info;
mod jsbsim;
mod jsbsim_mach;
mod linear;
mod schema_rules;
mod solve;
mod viewer;

/// Asserts that a run of the binary succeeded, printing its stderr when it did not.
#[track_caller]
pub fn assert_success(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The binary under test.
pub fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_trim-mcap"))
}

/// Whether `python3` imports every module of `modules` (a comma-separated list).
pub fn python_has(modules: &str) -> bool {
    std::process::Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .status()
        .is_ok_and(|s| s.success())
}

/// A test's third-party tools: true when present; otherwise fails under the test command
/// (TRIM_MCAP_REQUIRE_READERS=1) and elsewhere says it skipped, naming `what`.
pub fn tools_present(present: bool, what: &str) -> bool {
    if present {
        return true;
    }
    let required = std::env::var("TRIM_MCAP_REQUIRE_READERS").is_ok_and(|v| v == "1");
    assert!(
        !required,
        "{what} not installed (scripts/install-readers.sh)"
    );
    eprintln!("SKIPPED, NOT PASSED: {what} not installed; scripts/test.sh installs them (scripts/install-readers.sh)");
    false
}
