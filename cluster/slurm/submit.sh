#!/usr/bin/env bash
# Submits a whole replication to Slurm as four chained jobs and prints their ids:
#   1. the runs:        a job array of N tasks (--phase runs --shard I/N)
#   2. the contests:    a job array of N tasks, after every run   (--dependency=afterok)
#   3. the tournament:  a job array of N tasks, after every run   (its first-tier groups)
#   4. finish.sbatch:   the final and the report, after 2 and 3
# Usage: cluster/slurm/submit.sh FILE OUT [N] [-- replicate options, e.g. --runs 4 --steps 30000]
# N (default 10): tasks per array; a task with no unit of its shard exits at once. Extra sbatch
# options for every job (a partition, an account): SBATCH_EXTRA="--partition=long --account=lab".
# STICKYFEET: the binary (default: stickyfeet on PATH), as the compute nodes see it. OUT must be
# a folder every node sees (a shared file system). Job logs: OUT/slurm/.
set -euo pipefail
if [ $# -lt 2 ]; then
    sed -n '2,11p' "$0" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
file=$(realpath "$1") out=$(realpath -m "$2")
shift 2
shards=10
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
    shards=$1
    shift
fi
[ "${1:-}" = "--" ] && shift
opts=("$@")
mkdir -p "$out/slurm"
read -r -a extra <<<"${SBATCH_EXTRA:-}"
common=(--parsable --kill-on-invalid-dep=yes --export=ALL "${extra[@]}")
array() { # NAME PHASE [DEPENDENCY]
    local dep=()
    [ -n "${3:-}" ] && dep=(--dependency="afterok:$3")
    sbatch "${common[@]}" "${dep[@]}" --job-name="sf-$1" --array="1-$shards" \
        --output="$out/slurm/%x_%A_%a.out" \
        "$here/phase.sbatch" "$file" "$out" "$2" "$shards" "${opts[@]}"
}
runs=$(array runs runs)
contests=$(array contests contests "$runs")
tournament=$(array tournament tournament "$runs")
finish=$(sbatch "${common[@]}" --dependency="afterok:$contests:$tournament" --job-name=sf-finish \
    --output="$out/slurm/%x_%j.out" "$here/finish.sbatch" "$file" "$out" "${opts[@]}")
echo "runs $runs contests $contests tournament $tournament finish $finish"
