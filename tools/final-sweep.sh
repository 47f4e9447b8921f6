#!/bin/bash
# The paper's full data set, run point by point and committed as each point finishes, so that
# a sweep longer than one sitting survives on a machine that keeps only what git holds:
#
#   tools/final-sweep.sh              # runs every point results/final-sweep/ still lacks
#   JOBS=1 tools/final-sweep.sh       # one at a time
#   COMMIT=0 tools/final-sweep.sh     # collect, but leave the committing to you
#   ONLY='^paper 0.5 ' tools/final-sweep.sh               # the points the pattern matches
#   EXTRA='--set particles=2000' STAGE=/tmp/s RUNS=/tmp/r COMMIT=0 tools/final-sweep.sh
#
# The points, in this order: the paper's preparation (the calibrated pour friction) at
# μ_p = 0.2, 0.3, …, 0.9 for seed 1, then seeds 2 and 3; then the frictionless pour
# (`--set prep_friction=0`) at μ_p = 0.2, 0.5 and 0.9 for seeds 1–3. Each runs as one
# single-thread process, $JOBS side by side (see tools/sweep-local.sh for why), in
# runs/final/<preparation>/mu<μ>-seed<s>/, and resumes from its last checkpoint there when the
# folder exists. When a point finishes, its light outputs (tools/collect-results.sh) and its
# snapshot studies (chain-criteria.csv, snapshot-conventions.csv, removal-origin.csv,
# phi-profile.csv and coordination-gap.csv, from the snapshots, which are not kept) go to
# results/final-sweep/<preparation>/mu<μ>-seed<s>/, and that folder alone is
# committed. A point whose folder is there is skipped; the run folder (snapshots, checkpoints)
# stays under runs/ for as long as this machine keeps it. When all 33 are there,
# `tools/paper-dataset.sh results/final-sweep` makes the data set, the report and the page.
#
# The binary is built from this checkout and copied to runs/final/unjam-<commit>; a point is
# resumed only by the binary that started it (the series header check refuses any other), so
# the copy the first start used is kept for its resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-2}
COMMIT=${COMMIT:-1}
ONLY=${ONLY:-.}
EXTRA=${EXTRA:-}
STAGE=${STAGE:-results/final-sweep}
RUNS=${RUNS:-runs/final}
cargo build --release --quiet --bin unjam --example chain_criteria --example snapshot_conventions \
    --example removal_origin --example phi_profile --example coordination_gap
mkdir -p "$RUNS" "$STAGE"
commit=$(git rev-parse --short=7 HEAD)
unjam="$RUNS/unjam-$commit"
[ -x "$unjam" ] || cp target/release/unjam "$unjam"
for e in chain_criteria snapshot_conventions removal_origin phi_profile coordination_gap; do
    cp target/release/examples/$e "$RUNS/$e"
done

points() {
    for seed in 1 2 3; do
        for mu in 0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9; do echo "paper $mu $seed"; done
    done
    for seed in 1 2 3; do
        for mu in 0.2 0.5 0.9; do echo "frictionless $mu $seed"; done
    done
}

run_point() {
    local prep=$1 mu=$2 seed=$3
    local name="mu${mu}-seed${seed}"
    local out="$RUNS/$prep/$name" dest="$STAGE/$prep/$name"
    [ -f "$dest/manifest.ron" ] && return 0
    mkdir -p "$RUNS/$prep"
    local extra=()
    [ "$prep" = frictionless ] && extra=(--set prep_friction=0)
    local bin=$unjam start=$SECONDS status=0
    if [ -f "$out/session.ron" ]; then
        # The binary that started the point.
        [ -f "$out.binary" ] && bin=$(cat "$out.binary")
        "$bin" --resume "$out" --threads 1 --quiet >>"$out.log" 2>&1 || status=$?
    else
        echo "$unjam" >"$out.binary"
        "$bin" scenarios/paper.rhai --set "mu=${mu}" --seed "$seed" --out "$out" \
            --threads 1 --quiet "${extra[@]}" $EXTRA >"$out.log" 2>&1 || status=$?
    fi
    echo "$(date -u +%FT%TZ) $prep $name: exit $status after $((SECONDS - start)) s"
    [ "$status" = 0 ] || return "$status"
    local run="$out/$name" tmp="$STAGE/.$prep-$name.tmp"
    rm -rf "$tmp"
    tools/collect-results.sh "$tmp" "$run" 2>/dev/null &&
        [ -f "$tmp/$name/manifest.ron" ] &&
        "$RUNS/chain_criteria" "$run" >"$tmp/$name/chain-criteria.csv" &&
        "$RUNS/snapshot_conventions" "$run" >"$tmp/$name/snapshot-conventions.csv" &&
        "$RUNS/removal_origin" "$run" >"$tmp/$name/removal-origin.csv" &&
        "$RUNS/phi_profile" --slab 5.75 "$run" >"$tmp/$name/phi-profile.csv" &&
        "$RUNS/coordination_gap" "$run" >"$tmp/$name/coordination-gap.csv" ||
        { echo "$prep $name: could not collect $run" >&2; return 1; }
    mkdir -p "$STAGE/$prep"
    mv "$tmp/$name" "$dest"
    rm -rf "$tmp"
    if [ "$COMMIT" = 1 ]; then
        # Only this folder: whatever else is staged or changed in the checkout stays as it is.
        # Another git command holding the index lock is waited for.
        local tries=0
        until git add -- "$dest" && git commit --quiet -m "final sweep: $prep $name" -- "$dest"; do
            tries=$((tries + 1))
            [ "$tries" -lt 60 ] || { echo "could not commit $dest" >&2; return 1; }
            sleep 5
        done
    fi
}
export -f run_point
export unjam RUNS STAGE COMMIT EXTRA

start=$SECONDS
status=0
points | grep -E -- "$ONLY" | xargs -P "$JOBS" -L 1 bash -c 'run_point "$@"' run_point || status=$?
echo "final sweep: $((SECONDS - start)) s; $(find "$STAGE" -name manifest.ron | wc -l) of 33 points"
exit "$status"
