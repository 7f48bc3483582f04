#!/usr/bin/env bash
# The test command (README), and all that CI runs (.ci/run calls it): the pinned third-party
# readers and the viewer (Foxglove Studio's bundle; Chromium from the system) installed into a
# cache folder, formatting, lints, the layout rules, the API docs, and
# every test of the workspace in the release profile (the same artifacts as `cargo build
# --release` and the benches, so polars is compiled once). Cross-reader tests are required:
# a missing reader fails them instead of skipping them.
#
# Build outputs go where cargo puts them for every other command: $CARGO_TARGET_DIR when it is
# set (CI sets it to a cache folder outside the clone), ./target otherwise, so the README's
# `cargo run --release -p trim-cli -- generate` and this script share one build.
set -euo pipefail
cd "$(dirname "$0")/.."

cache="${TRIM_MCAP_CACHE:-$HOME/.cache/trim-mcap}"
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"

echo "== third-party MCAP readers (pinned; in $cache/readers)"
bash scripts/install-readers.sh "$cache/readers"
export PATH="$cache/readers/venv/bin:$PATH"
export TRIM_MCAP_REQUIRE_READERS=1

echo "== viewer (Foxglove Studio's app bundle and puppeteer-core, pinned; in $cache/viewer)"
bash scripts/install-viewer.sh "$cache/viewer"
export TRIM_MCAP_VIEWER_DIR="$cache/viewer"
command -v chromium >/dev/null 2>&1 || [ -n "${TRIM_MCAP_CHROMIUM:-}" ] || {
    echo "error: the viewer test needs Chromium: apt-get install chromium (Debian), or set TRIM_MCAP_CHROMIUM" >&2
    exit 1
}

echo "== format"
cargo fmt --all -- --check

echo "== layout (file length, import cycles)"
python3 scripts/check_layout.py --self-test
python3 scripts/check_layout.py
python3 scripts/make_layouts.py --check

echo "== lints"
cargo clippy --workspace --all-targets --release -- -D warnings

echo "== API docs"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --release

echo "== tests"
cargo test --workspace --release
