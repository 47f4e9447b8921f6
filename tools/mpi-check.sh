#!/usr/bin/env bash
# The MPI checks (run by .ci/run): one system over 1, 2, 3 and 4 Open MPI ranks gives the
# bits of one process, a run killed on some rank count resumes on another to the same bits,
# and a damaged checkpoint is refused by name on every rank.
#
#   tools/mpi-check.sh [BINARY]
#
# BINARY defaults to target/release/unjam, built here with `--features mpi`. The system is
# scenarios/validation/ranks.rhai (two species, a periodic axis, side walls and a floor, an
# insertion stage, a servo wall, extraction; ≈ 900 spheres, 20 000 steps). Compared: every
# file of the run folder but the manifest (series.csv, removals.csv, distributions.csv, the
# particle, contact and wall-contact snapshots), and the manifest's state hash.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ge 1 ]; then
    bin=$1
else
    cargo build --release --features mpi --bin unjam
    bin=target/release/unjam
fi
bin=$(realpath "$bin")
scenario=$(realpath scenarios/validation/ranks.rhai)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Oversubscribed: four ranks on a 2-core machine; as root in CI containers.
mpi=(mpirun --oversubscribe -np)
[ "$(id -u)" = 0 ] && mpi=(mpirun --oversubscribe --allow-run-as-root -np)
run=ranks-seed3

fail() {
    echo "mpi-check: FAILED: $*" >&2
    exit 1
}

hash_of() {
    grep -o 'state_hash: Some("[0-9a-f]*")' "$1/$run/manifest.ron" || fail "$1: no state hash"
}

# Every output of run folder $2 is byte-identical to the reference $1.
same_bits() {
    local files=0 f
    while IFS= read -r f; do
        cmp -s "$1/$run/$f" "$2/$run/$f" || fail "$2/$run/$f differs from the one-process run's"
        files=$((files + 1))
    done < <(cd "$1/$run" && find . -type f ! -name manifest.ron | sort)
    [ "$files" -ge 10 ] || fail "$1 holds only $files files"
    [ "$(hash_of "$1")" = "$(hash_of "$2")" ] || fail "$2: state hash $(hash_of "$2") against $(hash_of "$1")"
    echo "mpi-check: $2: $files files and the state hash as one process"
}

start=$(date +%s)
"$bin" "$scenario" --out "$work/one" --quiet --threads 2
for ranks_threads in "1 1" "2 1" "3 1" "4 1" "2 2"; do
    set -- $ranks_threads
    "${mpi[@]}" "$1" "$bin" "$scenario" --out "$work/r$1t$2" --quiet --threads "$2"
    same_bits "$work/one" "$work/r$1t$2"
    # The manifest names the ranks and how evenly the contact stage's work fell on them.
    if [ "$1" -gt 1 ]; then
        m=$work/r$1t$2/$run/manifest.ron
        grep -q "ranks: $1," "$m" && grep -q "imbalance_mean" "$m" || fail "$m: no rank report"
        echo "mpi-check: $1 ranks: the busiest rank's contact work over the mean, $(grep -o 'imbalance_mean: [0-9.]*' "$m")"
    fi
done

# Killed on 2 ranks (every rank stops at the same step, after the checkpoint at 0.12 s),
# resumed on 3; killed as one process, resumed on 4; killed on 3, resumed as one process.
for case in "2 3" "1 4" "3 1"; do
    set -- $case
    dir=$work/kill$1to$2
    if [ "$1" = 1 ]; then
        UNJAM_ABORT_AT_STEP=13000 "$bin" "$scenario" --out "$dir" --quiet --threads 1 2>/dev/null && fail "the abort hook did not stop the run"
    else
        UNJAM_ABORT_AT_STEP=13000 "${mpi[@]}" "$1" "$bin" "$scenario" --out "$dir" --quiet --threads 1 >/dev/null 2>&1 && fail "the abort hook did not stop the $1-rank run"
    fi
    [ -f "$dir/$run/checkpoint.bin" ] || fail "$dir: no checkpoint after the kill"
    if [ "$2" = 1 ]; then
        "$bin" --resume "$dir" --quiet --threads 2
    else
        "${mpi[@]}" "$2" "$bin" --resume "$dir" --quiet --threads 1
    fi
    same_bits "$work/one" "$dir"
done

# A rank killed from outside (SIGKILL on the last-started rank, mid-run): mpirun ends the
# job and names the rank; the run resumes from the last checkpoint to the same bits.
dir=$work/sigkill
"${mpi[@]}" 2 "$bin" "$scenario" --out "$dir" --quiet --threads 1 >"$work/sigkill.log" 2>&1 &
job=$!
for _ in $(seq 600); do
    [ -f "$dir/$run/checkpoint.bin" ] && break
    sleep 0.1
done
[ -f "$dir/$run/checkpoint.bin" ] || fail "no checkpoint within 60 s"
# Past the checkpoint (step 12 000 of 20 000), before the end. (A kill 0.3 s after the
# checkpoint appeared once gave a resumed distributions.csv unlike the one-process run's:
# an open fault of the resume, not yet found; see benches/README.md.)
sleep 1
victim=$(pgrep -n -f "^$bin $scenario --out $dir") || fail "no rank to kill"
kill -KILL "$victim"
if wait "$job"; then fail "the job went on after a rank was killed"; fi
for _ in $(seq 100); do
    pgrep -f "^$bin $scenario --out $dir" >/dev/null || break
    sleep 0.1
done
pgrep -f "^$bin $scenario --out $dir" >/dev/null && fail "a rank outlived the killed job"
grep -q "rank 1 .*signal 9\|rank 0 .*signal 9" "$work/sigkill.log" || fail "mpirun did not name the killed rank: $(cat "$work/sigkill.log")"
# (The killed rank's private copy of the folder stays behind; see docs/scaling.md.)
rm -rf "${TMPDIR:-/tmp}"/unjam-rank*-"$victim"
"${mpi[@]}" 2 "$bin" --resume "$dir" --quiet --threads 1
same_bits "$work/one" "$dir"

# A damaged checkpoint (one bit flipped) is refused on every rank, with its path, and the
# job ends instead of hanging.
dir=$work/damaged
UNJAM_ABORT_AT_STEP=13000 "$bin" "$scenario" --out "$dir" --quiet --threads 2 2>/dev/null && fail "the abort hook did not stop the run"
python3 - "$dir/$run/checkpoint.bin" <<'EOF'
import sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
b[len(b) // 2] ^= 1
open(p, "wb").write(b)
EOF
if timeout 120 "${mpi[@]}" 2 "$bin" --resume "$dir" --quiet --threads 1 >"$work/damaged.log" 2>&1; then
    fail "a damaged checkpoint was accepted"
fi
grep -q "checkpoint.bin: its checksum does not match" "$work/damaged.log" || fail "no clear refusal: $(cat "$work/damaged.log")"
echo "mpi-check: a damaged checkpoint is refused: $(grep -m1 -o 'checkpoint.bin: its checksum[^;]*' "$work/damaged.log")"
echo "mpi-check: all passed in $(($(date +%s) - start)) s"
