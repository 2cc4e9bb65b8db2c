#!/usr/bin/env bash
# A whole replication through GNU parallel, shards as arguments: each phase's N shards run as N
# separate `stickyfeet replicate --phase P --shard I/N` processes (on this machine, or on several
# through parallel's --sshlogin when OUT is a folder they share), one phase after the other; then
# the tournament's final and the report.
# Usage: cluster/parallel/replicate.sh FILE OUT [N] [-- replicate options, e.g. --runs 4]
# N (default: this machine's cores): shards per phase. PARALLEL_OPTS: more options for parallel,
# e.g. PARALLEL_OPTS="--sshlogin 2/host1,2/host2" (each host needs stickyfeet at the same path
# and OUT at the same path). STICKYFEET: the binary (default: stickyfeet on PATH).
# Run it again after an interruption: finished units are kept, the rest is done.
set -euo pipefail
if [ $# -lt 2 ]; then
    sed -n '2,10p' "$0" >&2
    exit 2
fi
file=$(realpath "$1") out=$(realpath -m "$2")
shift 2
shards=$(nproc)
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
    shards=$1
    shift
fi
[ "${1:-}" = "--" ] && shift
bin=$(command -v "${STICKYFEET:-stickyfeet}")
read -r -a popts <<<"${PARALLEL_OPTS:-}"
for phase in runs contests tournament; do
    echo "== phase $phase: $shards shards"
    parallel -q --will-cite --halt now,fail=1 --line-buffer --tag "${popts[@]}" \
        "$bin" replicate "$file" --out "$out" --phase "$phase" --shard "{}/$shards" --jobs 1 "$@" \
        ::: $(seq 1 "$shards")
done
echo "== the final and the report"
"$bin" replicate "$file" --out "$out" "$@"
