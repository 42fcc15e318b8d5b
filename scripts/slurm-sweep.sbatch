#!/bin/bash
# One shard of a raybench sweep, as a task of a Slurm job array.
#
#   sbatch --array=1-N scripts/slurm-sweep.sbatch SWEEP.toml OUTDIR
#
# Task i runs `raybench bench --shard i/N` and writes OUTDIR/shard-i.json.
# The shards are disjoint and together cover the sweep; join them with a job
# that waits for the whole array (scripts/sweep --slurm N does both):
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID --chdir=REPO --wrap \
#       "python3 -m reports merge OUTDIR/shard-*.json --out OUTDIR/results.json"
#
# Run from the repository root (sbatch keeps the submission directory).
#SBATCH --job-name=raybench-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

sweep=${1:?usage: sbatch --array=1-N slurm-sweep.sbatch SWEEP.toml OUTDIR}
out=${2:?usage: sbatch --array=1-N slurm-sweep.sbatch SWEEP.toml OUTDIR}
: "${SLURM_ARRAY_TASK_ID:?run this as a job array: sbatch --array=1-N ...}"
# Arrays are numbered 1..N here, so the largest id is the shard count.
count=${SLURM_ARRAY_TASK_MAX:?}

mkdir -p "$out"
exec build/bin/raybench bench --config "$sweep" --shard "$SLURM_ARRAY_TASK_ID/$count" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$out/shard-$SLURM_ARRAY_TASK_ID.json"
