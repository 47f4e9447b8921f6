#!/bin/bash
# Reports each finished sensitivity run on its own and keeps what the comparison needs:
#
#   tools/collect-sensitivity.sh DEST runs/sens-base runs/sens-dt2 ...
#
# For each RUN_DIR (an output folder of scenarios/sensitivity.rhai) writes DEST/<name>/ with
# the run's manifest.ron and its own `unjam report` (report.csv and report.md; the figures
# and the series are left out to keep the repository small: the manifest's script and
# overrides rerun it). Then `python3 tools/sensitivity-table.py base=DEST/base/report.csv ...`.
set -euo pipefail
dest=${1:?usage: tools/collect-sensitivity.sh DEST RUN_DIR...}
shift
cd "$(dirname "$0")/.."
for src in "$@"; do
    name=$(basename "$src")
    name=${name#sens-}
    manifest=$(find "$src" -maxdepth 2 -name manifest.ron | head -n 1)
    if ! grep -q "status: Finished" "$manifest"; then
        echo "skip $src (not finished)" >&2
        continue
    fi
    mkdir -p "$dest/$name"
    cp "$manifest" "$dest/$name/"
    tmp=$(mktemp -d)
    ./target/release/unjam report "$src" --out "$tmp" > /dev/null
    cp "$tmp/report.csv" "$tmp/report.md" "$dest/$name/"
    rm -rf "$tmp"
    echo "$src → $dest/$name" >&2
done
