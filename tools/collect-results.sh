#!/bin/bash
# Copies the light outputs of finished runs (manifest, series, distributions, removals; not
# the snapshots or checkpoints) into a results folder that can be committed and reported on:
#
#   tools/collect-results.sh results/paper runs/paper-mu0.2 runs/paper-mu0.5 ...
#   unjam report results/paper --out results/paper/report
#
# Each run folder (one holding manifest.ron, one or two levels down) lands in DEST/<run name>.
set -euo pipefail
dest=${1:?usage: tools/collect-results.sh DEST RUN_OR_OUTPUT_DIR...}
shift
mkdir -p "$dest"
for src in "$@"; do
    while IFS= read -r manifest; do
        run=$(dirname "$manifest")
        if ! grep -q "status: Finished" "$manifest"; then
            echo "skip $run (not finished)" >&2
            continue
        fi
        name=$(basename "$run")
        mkdir -p "$dest/$name"
        for f in manifest.ron series.csv distributions.csv removals.csv; do
            [ -f "$run/$f" ] && cp "$run/$f" "$dest/$name/$f"
        done
        echo "$run → $dest/$name" >&2
    done < <(find "$src" -maxdepth 2 -name manifest.ron | sort)
done
