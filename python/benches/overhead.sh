#!/usr/bin/env bash
# Instructions per call from Python (callgrind; see overhead.py), into a table on standard
# output. Needs valgrind and the package installed in the active Python.
#   bash python/benches/overhead.sh [K_FOR_100_CREATURES [K_FOR_10000_CREATURES]]
set -euo pipefail
cd "$(dirname "$0")"
# Python's string hashes are seeded at random per process, which moves instruction counts.
export PYTHONHASHSEED=0
count() { # creatures case k -> instructions of the whole process
    valgrind --tool=callgrind --callgrind-out-file=/dev/null python overhead.py "$@" 2>&1 \
        | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
echo "| creatures | call | instructions per call |"
echo "|---|---|---|"
for n in 100 10000; do
    if [ "$n" = 100 ]; then k="${1:-200}"; else k="${2:-10}"; fi
    base=$(count "$n" none "$k")
    stepk=$(count "$n" stepk "$k")
    echo "| $n | one step inside step($k) | $(( (stepk - base) / k )) |"
    step1=$(count "$n" step1 "$k")
    echo "| $n | step(1), the Python call's own share (step(1) x $k less step($k)) | $(( (step1 - stepk) / (k - 1) )) |"
    # Against one call of the same kind, which also pays what is paid once (numpy's import).
    for case in positions ids arrays census state_hash; do
        one=$(count "$n" "$case" 1)
        c=$(count "$n" "$case" "$k")
        echo "| $n | $case | $(( (c - one) / (k - 1) )) |"
    done
done
