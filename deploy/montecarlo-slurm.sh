#!/usr/bin/env bash
# A 10⁶-sample Monte Carlo as a Slurm job array: one shard per array task, each one process.
#
#   sbatch --array=0-99 deploy/montecarlo-slurm.sh studies/uncertain-mass-delay.toml
#   # when every task has finished (or: sbatch --dependency=afterok:JOBID …):
#   naive-control merge all.jsonl parts/part-*.jsonl
#
#SBATCH --job-name=naive-control-mc
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=logs/mc-%A-%a.log
set -euo pipefail
study=${1:?give the study file}
samples=${SAMPLES:-1000000}
shards=${SLURM_ARRAY_TASK_COUNT:?run this as an array job: sbatch --array=0-N}
index=${SLURM_ARRAY_TASK_ID:?run this as an array job}
mkdir -p parts
# The part appears whole or not at all: written beside, renamed when complete.
naive-control montecarlo "$study" --samples "$samples" --shard "$index/$shards" \
    > "parts/.part-$index.jsonl.tmp"
mv "parts/.part-$index.jsonl.tmp" "parts/part-$index.jsonl"
