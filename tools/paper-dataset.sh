#!/bin/bash
# The paper's data set from the finished final sweep, in one command:
#
#   tools/paper-dataset.sh [STAGE]          # STAGE: results/final-sweep unless given
#   PARTIAL=1 tools/paper-dataset.sh        # also when points are still missing
#
# STAGE/paper holds the points with the paper's preparation and STAGE/frictionless those
# with the frictionless pour, each already collected with its snapshot studies, as
# tools/final-sweep.sh commits them. This moves them into results/paper/mu*-seed* (replacing
# the runs there) and results/paper-frictionless/, reports both, regenerates the page's
# tables and snapshot studies (tools/regenerate-reproduction.sh) and writes the table that
# sets the two preparations side by side (tools/compare-reports.py) between the page's
# `preparation` markers, and the frictionless runs' φ profile (tools/extraction-tables.py)
# between its `profile-frictionless` markers. The renders a seed-1 run keeps become the page's
# docs/figures/paper-mu<μ>-{start,tc,end}.png. The stage is left empty; commit the result as one
# change.
set -euo pipefail
stage=${1:-results/final-sweep}
cd "$(dirname "$0")/.."
[ -d "$stage/paper" ] || { echo "tools/paper-dataset.sh: no folder $stage/paper" >&2; exit 1; }
paper=$(find "$stage/paper" -mindepth 2 -maxdepth 2 -name manifest.ron | wc -l)
frictionless=0
[ -d "$stage/frictionless" ] &&
    frictionless=$(find "$stage/frictionless" -mindepth 2 -maxdepth 2 -name manifest.ron | wc -l)
echo "$stage: $paper of 24 points with the paper's preparation, $frictionless of 9 frictionless" >&2
if [ "$paper" -lt 24 ] && [ "${PARTIAL:-0}" != 1 ]; then
    echo "tools/paper-dataset.sh: the sweep is not finished (PARTIAL=1 makes the data set anyway)" >&2
    exit 1
fi
cargo build --release --quiet --bin unjam
rm -rf results/paper/mu*-seed*
mv "$stage"/paper/mu*-seed* results/paper/
if [ "$frictionless" -gt 0 ]; then
    rm -rf results/paper-frictionless
    mkdir -p results/paper-frictionless
    mv "$stage"/frictionless/mu*-seed* results/paper-frictionless/
    ./target/release/unjam report results/paper-frictionless --out results/paper-frictionless/report
    tools/join-run-tables.sh results/paper-frictionless removal-origin phi-profile coordination-gap
fi
# The page's renders: the cut-open columns some runs keep (render-start, -tc, -end).
for r in results/paper/mu*-seed1; do
    for when in start tc end; do
        [ -f "$r/render-$when.png" ] || continue
        mu=$(basename "$r" | sed 's/-seed1$//')
        cp "$r/render-$when.png" "docs/figures/paper-$mu-$when.png"
    done
done
rm -f "$stage/README.md"
rmdir "$stage"/paper "$stage"/frictionless "$stage" 2>/dev/null || true
tools/regenerate-reproduction.sh
if [ -f results/paper-frictionless/report/report.csv ]; then
    mkdir -p target
    python3 tools/compare-reports.py \
        "paper's preparation=results/paper/report/report.csv" \
        "frictionless pour=results/paper-frictionless/report/report.csv" > target/preparation.md
    rm -f target/profile-frictionless.md
    if [ -f results/paper-frictionless/phi-profile.csv ]; then
        python3 tools/extraction-tables.py profile results/paper-frictionless/phi-profile.csv \
            results/paper-frictionless/report/report.csv > target/profile-frictionless.md
    fi
    python3 - <<'PY'
import os
import re
p = "docs/paper-reproduction.md"
s = open(p).read()
for tag, path in [("preparation", "target/preparation.md"),
                  ("profile-frictionless", "target/profile-frictionless.md")]:
    if not os.path.exists(path):
        continue
    table = open(path).read()
    if f"<!-- {tag}:begin -->" not in s:
        # Without the page's markers the table is printed for placing by hand.
        print(table)
    else:
        s = re.sub(rf"(<!-- {tag}:begin -->\n).*?(<!-- {tag}:end -->)",
                   lambda m: m.group(1) + table + m.group(2), s, flags=re.S)
open(p, "w").write(s)
PY
fi
