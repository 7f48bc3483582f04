#!/usr/bin/env bash
# Installs what the viewer test needs into the cache folder ($1, default
# ~/.cache/trim-mcap/viewer): Foxglove Studio's prebuilt app bundle and React, at the versions
# and integrity hashes of tests/viewer/vendor.txt (npm pack: no install of the bundle's own
# dependencies), and puppeteer-core into tests/viewer/node_modules (npm ci, pinned by the
# lock file). Chromium itself comes from the system: Debian's `chromium` package, found on
# PATH or named by $TRIM_MCAP_CHROMIUM. Skips what is already installed. Fails saying what is
# missing.
set -euo pipefail
cd "$(dirname "$0")/.."
dest="${1:-$HOME/.cache/trim-mcap/viewer}"
mkdir -p "$dest"

command -v npm >/dev/null 2>&1 || {
    echo "error: the viewer test needs npm (Node.js 18 or later)" >&2
    exit 1
}

stamp="$(sha256sum tests/viewer/vendor.txt | cut -d' ' -f1)"
if [ "$(cat "$dest/.stamp" 2>/dev/null)" != "$stamp" ]; then
    rm -rf "$dest/packs" "$dest/studio-base" "$dest/react" "$dest/react-dom"
    mkdir -p "$dest/packs"
    grep -v '^#' tests/viewer/vendor.txt | while read -r spec integrity; do
        [ -n "$spec" ] || continue
        (cd "$dest/packs" && npm pack --silent "$spec" >/dev/null)
        name="${spec%@*}"
        file="$dest/packs/$(echo "${name#@}" | tr / -)-${spec##*@}.tgz"
        got="sha512-$(python3 -c 'import base64, hashlib, sys; print(base64.b64encode(hashlib.sha512(open(sys.argv[1], "rb").read()).digest()).decode())' "$file")"
        if [ "$got" != "$integrity" ]; then
            echo "error: $spec: integrity $got, expected $integrity (tests/viewer/vendor.txt)" >&2
            exit 1
        fi
        short="${name#@foxglove/}"
        mkdir -p "$dest/$short"
        tar -xzf "$file" -C "$dest/$short" --strip-components=1
    done
    rm -rf "$dest/packs"
    echo "$stamp" >"$dest/.stamp"
fi

js_stamp="$(sha256sum tests/viewer/package.json tests/viewer/package-lock.json | sha256sum | cut -d' ' -f1)"
if [ "$(cat tests/viewer/node_modules/.stamp 2>/dev/null)" != "$js_stamp" ]; then
    # puppeteer-core downloads no browser; PUPPETEER_SKIP_DOWNLOAD is for the full package.
    (cd tests/viewer && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --silent --no-audit --no-fund)
    echo "$js_stamp" >tests/viewer/node_modules/.stamp
fi
echo "viewer: @foxglove/studio-base $(node -e 'console.log(require(process.argv[1]).version)' "$dest/studio-base/package.json"), puppeteer-core $(cd tests/viewer && node -e 'console.log(require("puppeteer-core/package.json").version)')"
