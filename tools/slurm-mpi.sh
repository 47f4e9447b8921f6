#!/bin/bash
# One system over several nodes: one scenario run split over MPI ranks (see docs/scaling.md
# for what is split and what each rank holds).
#
#   sbatch tools/slurm-mpi.sh                                  # the paper's run at μ_p = 0.5
#   sbatch tools/slurm-mpi.sh scenarios/paper.rhai --set mu=0.3 --seed 2
#   sbatch --nodes=4 tools/slurm-mpi.sh my-silo.rhai
#
# The first argument is the script, the rest go to unjam. The run folder is runs/mpi-<job
# name>-<job id> unless OUT is set; it must be on a file system every node sees (rank 0
# writes it; on a resume every rank reads it). A job that is killed (time limit,
# preemption, a lost node) continues from its last checkpoint when it is submitted again
# with the same OUT, on any number of ranks: RESUME=1 OUT=runs/... sbatch tools/slurm-mpi.sh
#
# Needs unjam built with the feature, against the cluster's MPI:
#   cargo build --release --features mpi
# Each rank holds the whole system (a replicated-data split), so the memory per rank is a
# one-process run's; --cpus-per-task threads per rank share the rank's part of the contact
# stage.
#SBATCH --job-name=unjam-mpi
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --output=runs/slurm-mpi-%j.log
set -euo pipefail

unjam=${UNJAM:-target/release/unjam}
[ -x "$unjam" ] || cargo build --release --features mpi
threads=${SLURM_CPUS_PER_TASK:-2}
launch=(srun --mpi=pmix)
command -v srun >/dev/null || launch=(mpirun -np "${SLURM_NTASKS:-2}")
# MPI_LAUNCH overrides the launcher (e.g. "mpirun -np 8" where srun has no PMIx).
[ -n "${MPI_LAUNCH:-}" ] && read -r -a launch <<<"$MPI_LAUNCH"

if [ "${RESUME:-0}" = 1 ]; then
    exec "${launch[@]}" "$unjam" --resume "${OUT:?RESUME=1 needs the OUT of the killed job}" \
        --threads "$threads" --quiet
fi
script=${1:-scenarios/paper.rhai}
[ $# -gt 0 ] && shift
[ $# -eq 0 ] && [ "$script" = scenarios/paper.rhai ] && set -- --set mu=0.5
out=${OUT:-runs/mpi-${SLURM_JOB_NAME:-unjam}-${SLURM_JOB_ID:-local}}
exec "${launch[@]}" "$unjam" "$script" --out "$out" --threads "$threads" --quiet "$@"
