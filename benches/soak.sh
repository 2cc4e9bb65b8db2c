#!/usr/bin/env bash
# Memory soak: runs the lone-ancestor world for many steps and prints, every INTERVAL seconds,
# the step it has reached and the process's resident memory; at the end, the sizes of its
# checkpoints and tables. A long run's memory should follow the living world, not its history:
# flat once the world is busy. Linux only (reads /proc). It reports; it asserts nothing.
#
#   benches/soak.sh [STEPS] [SEED] [OUT] [INTERVAL]
#   benches/soak.sh 20000000 7 runs/soak 30
#
# STICKYFEET=path/to/stickyfeet runs that binary (another version's, say) instead of building.
set -euo pipefail
cd "$(dirname "$0")/.."

steps=${1:-20000000}
seed=${2:-7}
out=${3:-runs/soak}
interval=${4:-30}
every=$(( steps / 4 ))

bin=${STICKYFEET:-}
if [ -z "$bin" ]; then
    cargo build --release --locked --quiet
    bin=target/release/stickyfeet
fi
"$bin" run scenarios/lone_ancestor.ron --steps "$steps" --seed "$seed" --threads 1 \
    --checkpoint-every "$every" --census-every 10000 --out "$out" --force --quiet &
pid=$!
trap 'kill $pid 2>/dev/null || true' INT TERM

start=$(date +%s)
printf '%8s %12s %10s %10s\n' seconds step rss_mb peak_mb
while kill -0 "$pid" 2>/dev/null; do
    sleep "$interval"
    status=/proc/$pid/status
    [ -r "$status" ] || break
    rss=$(awk '/^VmRSS/ {print $2}' "$status")
    hwm=$(awk '/^VmHWM/ {print $2}' "$status")
    census=$out/census.csv.partial
    [ -f "$out/.run.partial/census.csv.partial" ] && census=$out/.run.partial/census.csv.partial
    step=$(tail -n 1 "$census" 2>/dev/null | cut -d, -f1)
    awk -v t=$(( $(date +%s) - start )) -v s="${step:-?}" -v r="${rss:-0}" -v h="${hwm:-0}" \
        'BEGIN { printf "%8d %12s %10.1f %10.1f\n", t, s, r / 1024, h / 1024 }'
done
wait "$pid"
echo "== files"
ls -l "$out" "$out/checkpoints"
