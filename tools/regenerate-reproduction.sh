#!/bin/bash
# Regenerates everything docs/paper-reproduction.md shows from the committed light results
# and, for the snapshot studies, the run folders that still hold their snapshots:
#
#   tools/regenerate-reproduction.sh RUNS_ROOT
#
# RUNS_ROOT holds the full run folders (with snapshots), e.g. runs/ of a sweep: a folder
# RUNS_ROOT/*/NAME is read by the examples when results/paper/NAME holds a copy of its
# series.csv (so a sensitivity run of the same name is not mixed in).
# Writes results/paper/report/, results/paper/chain-criteria.csv,
# results/paper/snapshot-conventions.csv and the generated blocks of the page (between its
# tables, chains, zeta, coordination and sensitivity markers).
set -euo pipefail
root=${1:?usage: tools/regenerate-reproduction.sh RUNS_ROOT}
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin unjam --example chain_criteria --example snapshot_conventions
rm -rf results/paper/report
./target/release/unjam report results/paper --out results/paper/report
python3 tools/reproduction-tables.py results/paper/report/report.csv --write docs/paper-reproduction.md
runs=()
for r in results/paper/mu*-seed*; do
    name=$(basename "$r")
    for d in "$root"/*/"$name"; do
        # The committed copy is series.csv or series.csv.gz; zcat -f reads either.
        if [ -f "$d/contacts.pvd" ] && zcat -f "$r"/series.csv* | cmp -s "$d/series.csv" -; then
            runs+=("$d")
        fi
    done
done
./target/release/examples/chain_criteria "${runs[@]}" > results/paper/chain-criteria.csv
./target/release/examples/snapshot_conventions "${runs[@]}" > results/paper/snapshot-conventions.csv
python3 tools/snapshot-tables.py chains results/paper/chain-criteria.csv \
    results/paper/report/report.csv > target/chains.md
python3 tools/snapshot-tables.py conventions results/paper/snapshot-conventions.csv \
    results/paper/report/report.csv > target/conventions.md
# The sensitivity table: the baseline first, then its second seed, then the variants.
sens=results/sensitivity/small
args=()
for v in base base-s2 dt2 lammps damp1 damphalf rest0.5 wall0 current; do
    [ -f "$sens/$v/report.csv" ] && args+=("$v=$sens/$v/report.csv")
done
python3 tools/sensitivity-table.py "${args[@]}" > target/sensitivity.md
python3 - <<'PY'
import re
p = "docs/paper-reproduction.md"
s = open(p).read()
zeta, coordination = open("target/conventions.md").read().strip().split("\n\n")
for tag, table in [("chains", open("target/chains.md").read()), ("zeta", zeta + "\n"),
                   ("coordination", coordination + "\n"),
                   ("sensitivity", open("target/sensitivity.md").read())]:
    s = re.sub(rf"(<!-- {tag}:begin -->\n).*?(<!-- {tag}:end -->)",
               lambda m: m.group(1) + table + m.group(2), s, flags=re.S)
open(p, "w").write(s)
PY
echo "regenerated from ${#runs[@]} run folders with snapshots" >&2
