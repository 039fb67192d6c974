#!/usr/bin/env bash
# Wake-up latency of rotorlabd's RT loop against cyclictest, back to back on the same machine, at
# the same SCHED_FIFO priority, CPU, interval and load (issue 4, docs/performance.md):
#   1. cyclictest -p PRIO -a CPU -i PERIOD        (the reference)
#   2. rotorlabd, telemetry on  (State over DDS every 10th cycle)
#   3. rotorlabd, telemetry off (telemetry.publish_state = false)
# with rotorlab-sim running in real time throughout (it is the load a deployment has), plus
# `stress-ng --cpu N` when --load N is given. rotorlabd's percentiles come from its own
# histograms (Status, after a `rotorlab timing reset` that drops the start-up), cyclictest's from
# its 1 µs histogram. Prints a table and one JSON line of ratios.
# Usage: bench/latency.sh [--build DIR] [--seconds S] [--load N] [--cpu C] [--priority P]
set -euo pipefail
build=build seconds=30 load=0 cpu=1 prio=80
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --load) load=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    --priority) prio=$2; shift 2 ;;
    *) echo "usage: $0 [--build DIR] [--seconds S] [--load N] [--cpu C] [--priority P]" >&2; exit 2 ;;
  esac
done
build=$(cd "$build" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/rotorlab-bench-latency-XXXXXX)
rig="bench-latency-$$"
domain=48
pids=()
source "$src/bench/stack.sh"
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  roudi_stop
  rm -rf "$work"
}
trap cleanup EXIT
for tool in cyclictest python3; do command -v $tool >/dev/null || { echo "latency.sh: $tool not found (scripts/install-deps.sh installs it)" >&2; exit 1; }; done
roudi_start "$work/roudi.log"
config() {  # $1 = file, $2 = publish_state
  sed -e "s/^name = \"trms\" .*/name = \"$rig\"/" -e "s/^domain = 0/domain = $domain/" \
      -e "s/^priority = 80 .*/priority = $prio/" -e "s/^cpu = 1 .*/cpu = $cpu/" \
      -e "s/^status_period_ms = 500.0/status_period_ms = 200.0\npublish_state = $2/" "$src/config/trms-sim.toml" >"$1"
}
config "$work/on.toml" true
config "$work/off.toml" false
interval_us=1000  # the config's executive.rate_hz = 1000

"$build/bin/rotorlab-sim" --config "$work/on.toml" >/dev/null 2>"$work/sim.err" &
pids+=($!)
if [ "$load" -gt 0 ]; then
  command -v stress-ng >/dev/null || { echo "latency.sh: --load needs stress-ng" >&2; exit 1; }
  stress-ng --cpu "$load" --quiet >/dev/null 2>&1 &
  pids+=($!)
fi
sleep 1

loops=$((seconds * 1000000 / interval_us))
load_text="rotorlab-sim"
[ "$load" -gt 0 ] && load_text="$load_text + stress-ng --cpu $load"
echo "cyclictest: $seconds s at ${interval_us} us, SCHED_FIFO $prio, cpu $cpu, load: $load_text" >&2
cyclictest -m -p "$prio" -a "$cpu" -i "$interval_us" -l "$loops" -h 20000 -q -t 1 >"$work/cyclictest.txt" 2>&1

run_daemon() { daemon_timing_run "$build" "$1" "$seconds" "$2" "$work/daemon.err"; }  # $1 = config, $2 = output json
echo "rotorlabd, telemetry on: $seconds s" >&2
run_daemon "$work/on.toml" "$work/on.json"
echo "rotorlabd, telemetry off: $seconds s" >&2
run_daemon "$work/off.toml" "$work/off.json"

python3 - "$work/cyclictest.txt" "$work/on.json" "$work/off.json" "$load" "$src/bench" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[5])
from cyclictest_hist import percentiles
ct = percentiles(sys.argv[1])
on = json.load(open(sys.argv[2]))["timing"]
off = json.load(open(sys.argv[3]))["timing"]
won, woff = on["wake_latency_us"], off["wake_latency_us"]
keys = ["p50", "p99", "p999", "max"]
ratio = lambda a, b: round(a / b, 3) if b > 0 else None
print(f"{'wake-up latency [us]':24} {'p50':>8} {'p99':>8} {'p99.9':>8} {'max':>8}")
for name, d in (("cyclictest", ct), ("rotorlabd telemetry on", won), ("rotorlabd telemetry off", woff)):
    print(f"{name:24} " + " ".join(f"{d[k]:8.1f}" for k in keys))
result = {
    "load": {"sim": True, "stress_ng_cpu": int(sys.argv[4])},
    "cyclictest_us": ct, "rotorlabd_us": won, "rotorlabd_telemetry_off_us": woff,
    "rotorlabd_over_cyclictest": {k: ratio(won[k], ct[k]) for k in keys},
    "telemetry_on_over_off": {k: ratio(won[k], woff[k]) for k in keys},
    "rotorlabd_overruns": on["overruns"],
}
print(json.dumps(result))
PY
