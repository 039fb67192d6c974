#!/usr/bin/env bash
# EKM / KM time ratio on the same problems in the same run (Wu & Mendel 2009: about 0.6).
# Usage: bench/type_reduction.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
json=$(mktemp)
trap 'rm -f "$json"' EXIT
"$build/bench/bench_type_reduction" --benchmark_format=json --benchmark_min_time=0.5 > "$json"
python3 - "$json" <<'PY'
import json, sys
runs = {b["name"]: b["real_time"] for b in json.load(open(sys.argv[1]))["benchmarks"]}
print("type reduction, ns per call (EKM / KM):")
for km in sorted(k for k in runs if k.startswith("Km")):
    ekm = "Ekm" + km[2:]
    print(f"  {km[2:]:12s} KM {runs[km]:9.1f}  EKM {runs[ekm]:9.1f}  ratio {runs[ekm] / runs[km]:.2f}")
PY
