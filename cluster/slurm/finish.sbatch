#!/usr/bin/env bash
# The last job of a replication on Slurm: the tournament's final (its groups were played by the
# tournament array) and the report. Any unit still missing is done here too, so it also finishes a
# replication whose arrays were cut short.
#   sbatch cluster/slurm/finish.sbatch FILE OUT [replicate options...]
#SBATCH --job-name=stickyfeet-finish
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch $0 FILE OUT [replicate options...]" >&2
    exit 2
fi
file=$1 out=$2
shift 2
echo "$(date -u +%FT%TZ) $(hostname) job ${SLURM_JOB_ID:-?} restart ${SLURM_RESTART_COUNT:-0}: final and report"
"${STICKYFEET:-stickyfeet}" replicate "$file" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}" "$@"
"${STICKYFEET:-stickyfeet}" replicate "$file" --out "$out" --status "$@"
