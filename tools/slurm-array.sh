#!/bin/bash
# One (μ_p, seed) point of scenarios/paper.rhai per Slurm array task: 8 friction values ×
# 3 seeds = 24 tasks, each an independent run folder under runs/paper-array/.
#
#   sbatch tools/slurm-array.sh                   # submit all 24
#   sbatch --array=0-7 tools/slurm-array.sh       # seed 1 only
#   sbatch tools/slurm-array.sh --set extract_time=2.0   # extra arguments go to unjam
#
# A task that is killed (time limit, preemption) continues from its last checkpoint when it
# is submitted again with the same index: the script resumes an existing run folder.
# Afterwards: unjam report runs/paper-array (finds every run folder two levels down).
#SBATCH --job-name=unjam-paper
#SBATCH --array=0-23
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --output=runs/slurm-%A_%a.log
set -euo pipefail

MUS=(0.2 0.3 0.4 0.5 0.6 0.7 0.8 0.9)
SEEDS=(1 2 3)
i=${SLURM_ARRAY_TASK_ID:?run this under sbatch, or set SLURM_ARRAY_TASK_ID}
mu=${MUS[$((i % ${#MUS[@]}))]}
seed=${SEEDS[$((i / ${#MUS[@]}))]}
out="runs/paper-array/mu${mu}-seed${seed}"
unjam=${UNJAM:-target/release/unjam}
[ -x "$unjam" ] || cargo build --release

if [ -f "$out/session.ron" ]; then
    exec "$unjam" --resume "$out" --threads "${SLURM_CPUS_PER_TASK:-2}" --quiet
else
    exec "$unjam" scenarios/paper.rhai --set "mu=${mu}" --seed "$seed" --out "$out" \
        --threads "${SLURM_CPUS_PER_TASK:-2}" --quiet "$@"
fi
