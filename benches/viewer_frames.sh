#!/usr/bin/env bash
# Frame times of the live viewer (docs/benchmarks.md, "The live viewer"): the lone-ancestor world
# (100 creatures) and benches/crowd_10000.ron (10,000 ladders), one step per frame, in a window
# under Xvfb. Each line: creatures, steps per frame, mean frame time and the world's drawing time
# (ms) over the last 60 frames before the frame was saved, from the .json the viewer writes.
# Usage: benches/viewer_frames.sh [STEPS]   (needs Xvfb and a build with --features viewer)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-300}
cargo build --release --locked --features viewer --quiet
out=$(mktemp -d)
Xvfb :57 -screen 0 1600x1000x24 -nolisten tcp >/dev/null 2>&1 &
xvfb=$!
trap 'kill $xvfb; rm -rf "$out"' EXIT
sleep 1
for scenario in scenarios/lone_ancestor.ron benches/crowd_10000.ron; do
    for per_frame in 1 10; do
        DISPLAY=:57 target/release/stickyfeet view "$scenario" --steps-per-frame "$per_frame" \
            --until "$steps" --screenshot "$out/frame.png" --out "$out" 2>/dev/null
        python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"{r['creatures']:>6} creatures  {r['steps_per_frame']:>3} steps/frame  frame {r['frame_ms']:7.1f} ms  drawing {r['draw_ms']:6.1f} ms\")" "$out/frame.json"
        rm -f "$out/frame.png" "$out/frame.json"
    done
done
