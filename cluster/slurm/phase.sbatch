#!/usr/bin/env bash
# One task of a job array: shard $SLURM_ARRAY_TASK_ID of N of one phase of a replication.
#   sbatch --array=1-N cluster/slurm/phase.sbatch FILE OUT PHASE N [replicate options...]
# PHASE is runs, contests or tournament (its first-tier groups). submit.sh chains the phases.
# Every unit (a run, a contest, an encounter) is kept once finished, so a task that is requeued
# after preemption, or resubmitted after a failure, skips what it finished and completes its share.
#
# Resources: one world steps on one core in about 12 MB; a contest or an encounter holds 100 or
# so creatures; 512 MB leaves room for reading a 2,000,000-step run's checkpoints. A paper-sized
# run (2,000,000 steps) takes tens of minutes to a few hours as its world fills up: set --time for
# the runs per task (runs / N of them) on your machines; a task that runs out of time is requeued
# by hand (see docs/cluster.md) and resumes.
#SBATCH --job-name=stickyfeet
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=1-N $0 FILE OUT PHASE N [replicate options...]" >&2
    exit 2
fi
file=$1 out=$2 phase=$3 shards=$4
shift 4
task=${SLURM_ARRAY_TASK_ID:?"run me as a job array: sbatch --array=1-$shards"}
echo "$(date -u +%FT%TZ) $(hostname) job ${SLURM_JOB_ID:-?} restart ${SLURM_RESTART_COUNT:-0}: phase $phase shard $task/$shards"
"${STICKYFEET:-stickyfeet}" replicate "$file" --out "$out" --phase "$phase" --shard "$task/$shards" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" "$@"
echo "$(date -u +%FT%TZ) phase $phase shard $task/$shards finished"
