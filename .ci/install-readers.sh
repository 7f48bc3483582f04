#!/usr/bin/env bash
# Installs the third-party MCAP readers the cross-reader tests use, at pinned versions:
# the Python `mcap` package (CRC validation), pymcap-cli (`doctor`), and Foxglove's
# @mcap/core + @mcap/nodejs (npm). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check -r tests/readers/requirements.txt
(cd tests/readers && npm ci --silent --no-audit --no-fund)
