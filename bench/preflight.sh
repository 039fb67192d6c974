#!/usr/bin/env bash
# The offline preflight's speed (docs/sdk.md, docs/performance.md): `rotorlab controller check` of
# every shipped controller on its deployment (S seconds of closed loop, then the linear
# certificate), against the reference from the same run: `rotorlab experiment` of the same
# controller, deployment, reference and duration on the whole stack in lockstep. One JSON line per
# controller, then the median ratio. Usage: bench/preflight.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
seconds=${2:-20}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/rotorlab-bench-preflight-XXXXXX)
trap 'rm -rf "$work"' EXIT
now() { date +%s.%N; }
ratios=()
for spec in "trms_pid trms-sim pid" "pid_c trms-sim pid_c" "lqg trms-sim lqg" "flc_t1 trms-t1 flc_t1" "flc_it2 trms-it2 flc_it2" \
            "lmn_hinf ce150-lmn lmn_hinf" "quad_pid quad-pid pid"; do
  set -- $spec
  plugin=$1 deployment=$src/config/$2.toml controller=$3
  t0=$(now)
  "$build/bin/rotorlab" controller check "$build/lib/rotorlab/plugins/librotorlab_$plugin.so" --config "$deployment" --controller "$controller" \
      --seconds "$seconds" --json > "$work/$plugin.json" || true
  t1=$(now)
  reference=$(python3 -c "import json; print(json.load(open('$work/$plugin.json'))['step']['reference'])")
  cat > "$work/$plugin.toml" << TOML
[experiment]
title = "bench: $plugin"
config = "$deployment"
controller = "$controller"
duration_s = $seconds

[[reference]]
t = 0.0
value = $reference
TOML
  t2=$(now)
  "$build/bin/rotorlab" experiment "$work/$plugin.toml" --out "$work/$plugin.exp" -q --no-plots > /dev/null
  t3=$(now)
  ratio=$(python3 -c "print(round(($t3 - $t2) / ($t1 - $t0), 2))")
  ratios+=("$ratio")
  python3 -c "
import json
r = json.load(open('$work/$plugin.json'))
print(json.dumps({'plugin': '$plugin', 'deployment': '$2', 'controller': '$controller', 'seconds': $seconds, 'passed': r['passed'],
                  'check_wall_s': round($t1 - $t0, 3), 'experiment_wall_s': round($t3 - $t2, 3), 'experiment_over_check': $ratio,
                  'check_x_realtime': round($seconds / ($t1 - $t0), 1)}))"
done
python3 -c "import statistics, json; r = [$(IFS=,; echo "${ratios[*]}")]; print(json.dumps({'median_experiment_over_check': statistics.median(r), 'min': min(r), 'max': max(r)}))"
