#!/bin/bash
# DNV-ST-0111 Level 3 of the bundled shuttle tanker as a Slurm job array: each array task is
# one shard of the (case, direction) tracks, all writing into one folder on a shared file
# system. Submit from the repository root (with holdfast built):
#   sbatch deploy/slurm/capability-level3.sbatch
# and merge when every task is done (or chain it: sbatch --dependency=afterok:<jobid> ...):
#   target/release/holdfast report capability-level3
# A task that dies is simply submitted again: finished runs are skipped.
#SBATCH --job-name=holdfast-level3
#SBATCH --array=1-60
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=slurm-level3-%A_%a.out

set -euo pipefail
mkdir -p capability-level3
target/release/holdfast capability --level 3 --out capability-level3 \
    --seeds 3 --verdicts-only \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --threads "${SLURM_CPUS_PER_TASK}"
