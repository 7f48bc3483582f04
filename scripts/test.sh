#!/usr/bin/env bash
# The test command (README): every Rust test in the workspace, in the optimised test profile.
# Cross-reader tests (Python mcap, pymcap-cli doctor, @mcap/core) run when those readers are
# installed (.ci/install-readers.sh); CI sets TRIM_MCAP_REQUIRE_READERS=1 so that a missing
# reader fails instead of skipping.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
