#!/usr/bin/env bash
# One side-by-side sitting of unjam against LIGGGHTS on the same settled 30 000-sphere
# packings, for the three laws both codes run in lanes / natively:
#   paper   - unjam's linear law with its rolling spring  vs  LIGGGHTS hooke + epsd2
#   sliding - the linear law without rolling resistance   vs  LIGGGHTS hooke (no rolling)
#   hertz   - Hertz–Mindlin without rolling resistance   vs  LIGGGHTS hertz
# Rounds alternate the codes and the laws, on 2 cores then 1, so that the VM's drift falls
# on both codes alike. Nothing else may run meanwhile.
#
#   tools/liggghts-sitting.sh UNJAM CACHE ROUNDS [STEPS]  > sitting.csv
#
# UNJAM is the unjam binary; CACHE the bench cache (UNJAM_CACHE: the packings are built
# there on first use, and the LIGGGHTS data files are written beside them by the example
# packing_to_lammps, which must be built: cargo build --release --example packing_to_lammps).
# Prints CSV: round,cores,law,code,M particle-steps/s.
set -euo pipefail
unjam=$1
cache=$2
rounds=$3
steps=${4:-2000}
here=$(cd "$(dirname "$0")/.." && pwd)
decks=$here/benches/liggghts
convert=$here/target/release/examples/packing_to_lammps
mpi=(mpirun --allow-run-as-root)

# Build the three packings once (a short run of each variant), then their data files.
UNJAM_CACHE=$cache "$unjam" bench --particles 30000 --steps 10 --threads 2 \
    --variants single,rolling=none,law=hertz >/dev/null 2>&1
for law in paper sliding hertz; do
    case $law in
        paper) bin=$cache/packing-30000-mu0.5.bin ;;
        *) bin=$cache/packing-30000-mu0.5-$law.bin ;;
    esac
    [ -f "$cache/$law.data" ] || "$convert" "$bin" "$cache/$law.data" --liggghts >&2
done

echo "round,cores,law,code,mps"
for round in $(seq 1 "$rounds"); do
    for cores in 2 1; do
        for law in paper sliding hertz; do
            case $law in
                paper) deck=hooke; variant=single ;;
                sliding) deck=hooke-sliding; variant=rolling=none ;;
                hertz) deck=hertz; variant=law=hertz ;;
            esac
            # LIGGGHTS: "Loop time of T on P procs for N steps with A atoms".
            log=$(mktemp)
            (cd "$(dirname "$log")" && "${mpi[@]}" -np "$cores" liggghts -in "$decks/$deck.liggghts" \
                -var data "$cache/$law.data" -var nsteps "$steps" -var nrep 1 -log none >"$log" 2>&1)
            grep "Loop time" "$log" | tail -1 |
                awk -v r="$round" -v c="$cores" -v l="$law" \
                    '{printf "%s,%s,%s,liggghts,%.3f\n", r, c, l, $12 * $9 / $4 / 1e6}'
            rm -f "$log"
            UNJAM_CACHE=$cache "$unjam" bench --particles 30000 --steps "$steps" --threads "$cores" \
                --repeat 1 --variants "$variant" 2>&1 |
                grep "M particle-steps/s" | grep -v "^unjam bench" | head -1 |
                sed -E 's/.* ([0-9.]+) M particle-steps\/s.*/\1/' |
                awk -v r="$round" -v c="$cores" -v l="$law" '{printf "%s,%s,%s,unjam,%s\n", r, c, l, $1}'
        done
    done
done
