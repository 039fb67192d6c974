#!/usr/bin/env bash
# Run every scenario of experiments/ (or those named) through `rotorlab experiment` and print one
# line of metrics per axis. Usage: experiments/run_all.sh [BUILD_DIR] [OUT_DIR] [NAME...]
# Defaults: build, build/experiments, every experiments/*.toml. Needs an iox-roudi or starts one.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
out=${2:-$build/experiments}
shift $(( $# > 2 ? 2 : $# )) || true
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in "$here"/*.toml; do names+=("$(basename "$f" .toml)"); done
fi
mkdir -p "$out"
status=0
for name in "${names[@]}"; do
  echo "== $name"
  if ! "$build/bin/rotorlab" experiment "$here/$name.toml" --out "$out/$name" -q; then
    echo "   FAILED (logs in $out/$name)"
    status=1
    continue
  fi
  python3 - "$out/$name/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for axis, v in m["axes"].items():
    print(f"   {axis:6s} rise {v['rise_s']:7.3f} s  settle {v['settling_s']:7.3f} s  overshoot {100*v['overshoot']:6.1f} %  "
          f"sse {v['sse']:.4f}  iae {v['iae']:.3f}  peak_u {v['peak_u']:.3f}")
for name, v in m["inputs"].items():
    print(f"   u_{name:5s} initial {v['initial']:8.3f}  final {v['final']:8.3f}  peak {v['peak']:8.3f}  variation {v['variation']:9.3f}")
print(f"   {m['cycles']} cycles in {m['wall_s']:.1f} s, {m['lost_samples']} lost")
PY
done
exit $status
