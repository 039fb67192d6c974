#!/usr/bin/env bash
# Campaign throughput with 1 and 2 local workers, side by side in the same run
# (docs/performance.md "Campaigns"): experiments/campaigns/lqg_robust.toml cut to RUNS runs,
# in process, no plots. Prints one JSON line: runs per second for each, and their ratio.
# Usage: bench/campaign.sh [BUILD_DIR] [RUNS]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
runs=${2:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/rotorlab-bench-campaign-XXXXXX)
trap 'rm -rf "$work"' EXIT
sed -e "s|^scenario = .*|scenario = \"$src/experiments/campaigns/lqg_step.toml\"|" -e "s/^runs = .*/runs = $runs/" \
  "$src/experiments/campaigns/lqg_robust.toml" > "$work/spec.toml"
for workers in 1 2; do
  start=$(date +%s.%N)
  "$build/bin/rotorlab" campaign "$work/spec.toml" --out "$work/w$workers" --workers "$workers" --no-plots -q
  echo "$start $(date +%s.%N)" > "$work/w$workers.elapsed"
done
python3 - "$work" "$runs" << 'PY'
import json, sys
work, runs = sys.argv[1], int(sys.argv[2])
rate = {}
for w in (1, 2):
    a, b = map(float, open(f"{work}/w{w}.elapsed").read().split())
    rate[w] = runs / (b - a)
same = open(f"{work}/w1/summary.json").read() == open(f"{work}/w2/summary.json").read()
print(json.dumps({"runs": runs, "runs_per_s_1_worker": round(rate[1], 2), "runs_per_s_2_workers": round(rate[2], 2),
                  "speedup": round(rate[2] / rate[1], 2), "same_summary": same}))
PY
