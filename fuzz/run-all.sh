#!/usr/bin/env bash
# Runs every fuzz target for N executions each (default 200000), one after the other on one core,
# with libFuzzer's 5 s limit an input and 2 GB of memory. Usage, from anywhere:
#   fuzz/run-all.sh [N]
# Needs cargo-fuzz (`cargo install cargo-fuzz --locked`) and a C++ compiler; builds on stable Rust
# (sanitizer none). New inputs go to fuzz/corpus-run/<target>/ (not committed), seeded from the
# committed fuzz/corpus/<target>/; a crash or hang is saved in fuzz/artifacts/<target>/ and stops
# the script. Each target's log: fuzz/logs/<target>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-200000}
export RAYON_NUM_THREADS=1
cargo fuzz build -s none
mkdir -p fuzz/logs
for t in scenario creature original checkpoint replication; do
    mkdir -p "fuzz/corpus-run/$t"
    echo "== $t: $N executions"
    cargo fuzz run -s none "$t" "fuzz/corpus-run/$t" "fuzz/corpus/$t" -- \
        -runs="$N" -timeout=5 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
        >"fuzz/logs/$t.log" 2>&1 || { tail -40 "fuzz/logs/$t.log"; exit 1; }
    grep -E '^Done|stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "fuzz/logs/$t.log"
done
