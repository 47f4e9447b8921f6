#!/bin/bash
# The paper's data set from a finished sweep, in one command:
#
#   tools/paper-dataset.sh RUNS
#
# RUNS/paper holds the sweep with the paper's preparation and RUNS/frictionless (optional)
# the one with the frictionless pour, as tools/sweep-local.sh writes them:
#
#   ROOT=RUNS/paper SEEDS="1 2 3" tools/sweep-local.sh
#   ROOT=RUNS/frictionless MUS="0.2 0.5 0.9" SEEDS="1 2 3" tools/sweep-local.sh --set prep_friction=0
#
# Replaces results/paper/mu*-seed* with the finished runs of RUNS/paper and
# results/paper-frictionless/ with those of RUNS/frictionless (light outputs, the long tables
# gzipped), then regenerates results/paper/report, the page's tables and snapshot studies
# (tools/regenerate-reproduction.sh RUNS/paper) and the table that sets the two preparations
# side by side (tools/compare-reports.py; into the page between its `preparation` markers
# where it has them, else printed).
set -euo pipefail
runs=${1:?usage: tools/paper-dataset.sh RUNS}
cd "$(dirname "$0")/.."
[ -d "$runs/paper" ] || { echo "tools/paper-dataset.sh: no folder $runs/paper" >&2; exit 1; }
cargo build --release --quiet --bin unjam
rm -rf results/paper/mu*-seed*
tools/collect-results.sh results/paper "$runs/paper"
if [ -d "$runs/frictionless" ]; then
    rm -rf results/paper-frictionless
    tools/collect-results.sh results/paper-frictionless "$runs/frictionless"
    ./target/release/unjam report results/paper-frictionless --out results/paper-frictionless/report
fi
tools/regenerate-reproduction.sh "$runs/paper"
if [ -f results/paper-frictionless/report/report.csv ]; then
    mkdir -p target
    python3 tools/compare-reports.py \
        "paper's preparation=results/paper/report/report.csv" \
        "frictionless pour=results/paper-frictionless/report/report.csv" > target/preparation.md
    python3 - <<'PY'
import re
p = "docs/paper-reproduction.md"
s = open(p).read()
table = open("target/preparation.md").read()
if "<!-- preparation:begin -->" in s:
    s = re.sub(r"(<!-- preparation:begin -->\n).*?(<!-- preparation:end -->)",
               lambda m: m.group(1) + table + m.group(2), s, flags=re.S)
    open(p, "w").write(s)
else:
    print(table)
PY
fi
