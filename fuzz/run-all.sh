#!/usr/bin/env bash
# Runs every fuzz target (or those named) for N executions each (default 200000), one after the
# other on one core, with libFuzzer's 5 s limit an input and 2 GB of memory. Usage, from anywhere:
#   fuzz/run-all.sh [N [TARGET...]]
# Needs cargo-fuzz (`cargo install cargo-fuzz --locked`) and a C++ compiler; builds on stable Rust
# (sanitizer none). New inputs go to fuzz/corpus-run/<target>/ (not committed), seeded from the
# committed fuzz/corpus/<target>/; a crash or hang is saved in fuzz/artifacts/<target>/ and stops
# the script. Each target's log: fuzz/logs/<target>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-200000}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(scenario creature original checkpoint replication)
export RAYON_NUM_THREADS=1
cargo fuzz build -s none
mkdir -p fuzz/logs
for t in "${TARGETS[@]}"; do
    mkdir -p "fuzz/corpus-run/$t"
    echo "== $t: $N executions"
    cargo fuzz run -s none "$t" "fuzz/corpus-run/$t" "fuzz/corpus/$t" -- \
        -runs="$N" -timeout=5 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
        >"fuzz/logs/$t.log" 2>&1 || {
        grep -E -A12 'panicked|ERROR: libFuzzer' "fuzz/logs/$t.log" | grep -v '^\s*[0-9]*: .*<' | head -30
        grep -E 'Test unit written|stat::' "fuzz/logs/$t.log"
        exit 1
    }
    grep -E '^Done|stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "fuzz/logs/$t.log"
done
