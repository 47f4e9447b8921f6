#!/bin/bash
# Regenerates everything docs/paper-reproduction.md shows from the committed light results:
#
#   tools/regenerate-reproduction.sh [RUNS_ROOT]
#
# The snapshot studies (chains and the ζ and Z conventions) come from each run's own
# results/paper/NAME/chain-criteria.csv and snapshot-conventions.csv where it has them
# (tools/final-sweep.sh writes them while the snapshots exist); for a run without them, from a
# run folder RUNS_ROOT/*/NAME that still holds its snapshots and whose series.csv is the
# committed copy's (so a sensitivity run of the same name is not mixed in).
# The runs' extraction studies (removal-origin.csv, phi-profile.csv) and near-contact counts
# (coordination-gap.csv), where they kept them, are joined into one table each and summarised
# by tools/extraction-tables.py and tools/snapshot-tables.py gap.
# Writes results/paper/report/, results/paper/chain-criteria.csv,
# results/paper/snapshot-conventions.csv, results/paper/removal-origin.csv,
# results/paper/phi-profile.csv, results/paper/coordination-gap.csv and the generated blocks
# of the page (between its tables, relaxation, chains, zeta, coordination, gap, sensitivity,
# nk, origin and profile markers).
set -euo pipefail
root=${1:-}
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin unjam --example chain_criteria --example snapshot_conventions
rm -rf results/paper/report
./target/release/unjam report results/paper --out results/paper/report
python3 tools/reproduction-tables.py results/paper/report/report.csv --write docs/paper-reproduction.md
# Per run: its own study tables, else its snapshots.
runs=()
own=()
for r in results/paper/mu*-seed*; do
    name=$(basename "$r")
    if [ -f "$r/chain-criteria.csv" ] && [ -f "$r/snapshot-conventions.csv" ]; then
        own+=("$r")
        continue
    fi
    [ -n "$root" ] || continue
    for d in "$root"/*/"$name"; do
        # The committed copy is series.csv or series.csv.gz; zcat -f reads either.
        if [ -f "$d/contacts.pvd" ] && zcat -f "$r"/series.csv* | cmp -s "$d/series.csv" -; then
            runs+=("$d")
        fi
    done
done
if [ ${#runs[@]} -eq 0 ] && [ ${#own[@]} -eq 0 ]; then
    echo "no run has its snapshot studies or snapshots: the committed study tables are kept" >&2
fi
for study in chain_criteria:chain-criteria snapshot_conventions:snapshot-conventions; do
    [ ${#runs[@]} -gt 0 ] || [ ${#own[@]} -gt 0 ] || break
    example=${study%%:*} table=results/paper/${study#*:}.csv
    {
        if [ ${#runs[@]} -gt 0 ]; then
            ./target/release/examples/$example "${runs[@]}"
        else
            head -n 1 "${own[0]:?no run has its snapshot studies}/$(basename "$table")"
        fi
        for r in "${own[@]}"; do tail -n +2 "$r/$(basename "$table")"; done
    } > "$table.tmp"
    # One header, then the rows in the runs' order.
    { head -n 1 "$table.tmp"; tail -n +2 "$table.tmp" | LC_ALL=C sort -t, -k1,1 -s; } > "$table"
    rm "$table.tmp"
done
# The extraction studies (where the removed spheres came from, φ by slab) and the near-contact
# counts, from the runs that kept them.
tools/join-run-tables.sh results/paper removal-origin phi-profile coordination-gap
rm -f target/origin.md target/profile.md
if [ -f results/paper/removal-origin.csv ]; then
    python3 tools/extraction-tables.py origin results/paper/removal-origin.csv > target/origin.md
    python3 tools/extraction-tables.py profile results/paper/phi-profile.csv \
        results/paper/report/report.csv > target/profile.md
fi
rm -f target/gap.md
if [ -f results/paper/coordination-gap.csv ]; then
    python3 tools/snapshot-tables.py gap results/paper/coordination-gap.csv \
        results/paper/report/report.csv > target/gap.md
fi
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
python3 tools/nk-sampling.py results/paper/report/report.csv results/paper/mu*/series.csv* \
    > target/nk.md
python3 - <<'PY'
import os
import re
p = "docs/paper-reproduction.md"
s = open(p).read()
zeta, coordination = open("target/conventions.md").read().strip().split("\n\n")
for tag, table in [("chains", open("target/chains.md").read()), ("zeta", zeta + "\n"),
                   ("coordination", coordination + "\n"),
                   ("sensitivity", open("target/sensitivity.md").read()),
                   ("nk", open("target/nk.md").read())] + [
                      (tag, open(f"target/{tag}.md").read()) for tag in ("origin", "profile", "gap")
                      if os.path.exists(f"target/{tag}.md")]:
    s = re.sub(rf"(<!-- {tag}:begin -->\n).*?(<!-- {tag}:end -->)",
               lambda m: m.group(1) + table + m.group(2), s, flags=re.S)
open(p, "w").write(s)
PY
echo "snapshot studies: ${#own[@]} runs' own tables, ${#runs[@]} run folders with snapshots" >&2
