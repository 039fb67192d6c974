#!/usr/bin/env bash
# Lockstep speed of the full stack (rotorlab-sim + rotorlabd over iceoryx, trms_pid, noisy
# encoders, the simulator's CSV log off) in multiples of real time, against the iceoryx ping-pong
# reference measured in the same run: one lockstep period = one round trip plus the work of the
# plant, the controller and both loops. Prints one JSON line (docs/performance.md).
# Usage: bench/lockstep.sh [BUILD_DIR] [SECONDS_OF_RIG_TIME]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
seconds=${2:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/rotorlab-bench-lockstep-XXXXXX)
rig="bench-lockstep-$$"
source "$src/bench/stack.sh"
cleanup() {
  # Only the benchmark's own processes are waited for: a bare `wait` would also wait for the RouDi
  # this script started, which runs until it is killed below.
  for p in "${pong:-}" "${daemon:-}"; do
    [ -n "$p" ] && { kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; } || true
  done
  roudi_stop
  rm -rf "$work"
}
trap cleanup EXIT
roudi_start "$work/roudi.log"
sed -e "s/^name = \"trms-lockstep\"/name = \"$rig\"/" -e "s/^domain = 0/domain = 43/" "$src/config/trms-lockstep.toml" >"$work/rig.toml"

# Reference: the bare iceoryx round trip at the simulator's priority.
"$build/bench/rotorlab-bench-pingpong" --role pong --rig "$rig-pp" --priority 79 >/dev/null 2>&1 &
pong=$!
sleep 0.3
ref=$("$build/bench/rotorlab-bench-pingpong" --role ping --rig "$rig-pp" --priority 80 --count 20000)
kill "$pong"; wait "$pong" 2>/dev/null || true; pong=""

# The stack.
"$build/bin/rotorlabd" --config "$work/rig.toml" >"$work/daemon.out" 2>"$work/daemon.err" &
daemon=$!
t0=$(date +%s.%N)
"$build/bin/rotorlab-sim" --config "$work/rig.toml" --duration "$seconds" >"$work/sim.out" 2>"$work/sim.err"
t1=$(date +%s.%N)
kill -TERM "$daemon"; wait "$daemon" 2>/dev/null || true; daemon=""

python3 - "$ref" "$t0" "$t1" "$seconds" <<'PY'
import json, sys
ref = json.loads(sys.argv[1]); t0, t1, seconds = float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
wall = t1 - t0
periods = seconds * 1000.0
step_us = wall / periods * 1e6
print(json.dumps({"rig_time_s": seconds, "wall_s": round(wall, 3), "x_realtime": round(seconds / wall, 2),
                  "period_us": round(step_us, 2), "pingpong_rtt_us_mean": round(ref["rtt_us"]["mean"], 2),
                  "period_over_pingpong": round(step_us / ref["rtt_us"]["mean"], 3)}))
PY
