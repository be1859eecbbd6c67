#!/usr/bin/env bash
# Run a sharded Monte Carlo on this machine, one process per shard, JOBS at a time (xargs -P),
# then merge the parts: the same bytes as the unsharded run. The cluster scripts beside this one
# run the same shards, one per task.
#
#   deploy/montecarlo-local.sh OUT SHARDS JOBS -- MONTECARLO-ARGUMENTS...
#   deploy/montecarlo-local.sh all.jsonl 8 2 -- studies/uncertain-mass-delay.toml --samples 1000
#
# NAIVE_CONTROL names the binary (default: naive-control on the PATH).
set -euo pipefail
if [[ $# -lt 4 || $4 != "--" ]]; then
    echo "usage: $0 OUT SHARDS JOBS -- MONTECARLO-ARGUMENTS..." >&2
    exit 2
fi
out=$1 shards=$2 jobs=$3
shift 4
bin=${NAIVE_CONTROL:-naive-control}
parts=$(mktemp -d)
trap 'rm -rf "$parts"' EXIT
export bin parts shards
seq 0 $((shards - 1)) | xargs -P "$jobs" -I{} bash -c \
    '"$bin" montecarlo "$@" --shard {}/"$shards" > "$parts/part-{}.jsonl"' _ "$@"
"$bin" merge "$out" "$parts"/part-*.jsonl
