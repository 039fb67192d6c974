#!/usr/bin/env bash
# The in-process engine against the full stack (docs/performance.md "Engines"): the same scenario
# (default fig3_2_lqg: the TRMS LQG, 80 s of rig time) run by `rotorlab experiment` on each engine,
# alternately, REPEATS times in the same run; each run's wall time is metrics.json's wall_s (the
# run itself: not the start-up, the results or the plots). Prints one JSON line: the medians in
# multiples of real time and their ratio, inproc over stack, and the whole command's median time
# (start-up, run, data.csv and metrics.json; no plots) on each.
# Usage: bench/engines.sh [BUILD_DIR] [REPEATS] [SCENARIO]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
repeats=${2:-5}
src=$(cd "$(dirname "$0")/.." && pwd)
scenario=${3:-$src/experiments/fig3_2_lqg.toml}
work=$(mktemp -d /tmp/rotorlab-bench-engines-XXXXXX)
trap 'rm -rf "$work"' EXIT
for i in $(seq "$repeats"); do
  for engine in stack inproc; do
    start=$(date +%s.%N)
    "$build/bin/rotorlab" experiment "$scenario" --out "$work/$engine-$i" --engine "$engine" --no-plots -q
    echo "$start $(date +%s.%N)" > "$work/$engine-$i/elapsed"
  done
done
python3 - "$work" "$repeats" "$scenario" << 'PY'
import json, os, statistics, sys
work, repeats, scenario = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def speeds(engine):
    out = []
    for i in range(1, repeats + 1):
        m = json.load(open(os.path.join(work, f"{engine}-{i}", "metrics.json")))
        out.append(m["duration_s"] / m["wall_s"])
    return out
def whole(engine):  # the command from start to exit: set-up, run, data.csv, metrics.json
    out = []
    for i in range(1, repeats + 1):
        a, b = map(float, open(os.path.join(work, f"{engine}-{i}", "elapsed")).read().split())
        out.append(b - a)
    return statistics.median(out)
stack, inproc = speeds("stack"), speeds("inproc")
s, p = statistics.median(stack), statistics.median(inproc)
ws, wp = whole("stack"), whole("inproc")
print(json.dumps({"scenario": os.path.basename(scenario), "repeats": repeats,
                  "stack_x_real_time": round(s, 1), "inproc_x_real_time": round(p, 1),
                  "inproc_over_stack": round(p / s, 1),
                  "command_s_stack": round(ws, 2), "command_s_inproc": round(wp, 2), "command_ratio": round(ws / wp, 1),
                  "stack_runs": [round(x, 1) for x in stack], "inproc_runs": [round(x, 1) for x in inproc]}))
PY
