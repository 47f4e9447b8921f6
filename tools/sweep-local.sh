#!/bin/bash
# The paper's sweep on one machine as independent single-thread processes, one per core at a
# time: the fastest way through scenarios/paper.rhai on a small machine. On the 2-core VM of
# benches/README.md two single-thread runs side by side give more steps per second in total
# than one two-thread run (the contact stage does not scale perfectly to two threads), and
# every run's files are the same bits either way.
#
#   tools/sweep-local.sh                          # 8 μ_p, seed 1, $(nproc) at a time
#   JOBS=2 SEEDS="1 2 3" tools/sweep-local.sh     # 24 runs, 2 at a time
#   tools/sweep-local.sh --set extract_time=2.0   # extra arguments go to every unjam
#
# Each (μ_p, seed) gets its own output folder runs/paper-local/mu<μ>-seed<s>/ (log: run.log
# beside it). A point whose folder exists is resumed from its last checkpoint, so rerunning
# the script after a kill carries on where it stopped; finished points return at once.
# Afterwards: unjam report runs/paper-local (finds every run folder two levels down).
set -euo pipefail

MUS=${MUS:-"0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9"}
SEEDS=${SEEDS:-"1"}
JOBS=${JOBS:-$(nproc)}
ROOT=${ROOT:-runs/paper-local}
# UNJAM names a binary to use as it is; otherwise this checkout's is built (or brought up to
# date) first.
if [ -n "${UNJAM:-}" ]; then
    unjam=$UNJAM
else
    unjam=target/release/unjam
    cargo build --release --quiet
fi
mkdir -p "$ROOT"

run_point() {
    local mu=$1 seed=$2
    shift 2
    local out="$ROOT/mu${mu}-seed${seed}"
    local start=$SECONDS status=0
    if [ -f "$out/session.ron" ]; then
        "$unjam" --resume "$out" --threads 1 --quiet >"$out.log" 2>&1 || status=$?
    else
        "$unjam" scenarios/paper.rhai --set "mu=${mu}" --seed "$seed" --out "$out" \
            --threads 1 --quiet "$@" >"$out.log" 2>&1 || status=$?
    fi
    echo "mu=${mu} seed=${seed}: exit ${status} after $((SECONDS - start)) s (log: $out.log)"
    return "$status"
}
export -f run_point
export unjam ROOT

start=$SECONDS
status=0
for seed in $SEEDS; do
    for mu in $MUS; do
        printf '%s %s\n' "$mu" "$seed"
    done
done | xargs -P "$JOBS" -I{} bash -c 'run_point {} "$@"' run_point "$@" || status=$?
echo "sweep: $((SECONDS - start)) s wall time, ${JOBS} at a time; report: $unjam report $ROOT"
exit "$status"
