#!/usr/bin/env bash
# Endurance (issue 18, docs/reliability.md): two loops on the real processes, each iteration
# checked, failures counted with their reason, times summarised.
#   1. kill -9 of the simulator under a running daemon, KILLS times (default 100): the daemon
#      latches sensor_stale (its log says so), a new simulator starts, `rotorlab reset` is retried
#      until the daemon accepts it (the latch clears only with fresh samples), then Status must say
#      safety ok and running. RouDi's exit status at the end is reported.
#   2. the whole stack started and stopped STARTS times (default 1000): RouDi, rotorlabd and
#      rotorlab-sim; the daemon's first good cycle; SIGTERM to each, in that order, each exiting 0;
#      no iceoryx segment left in /dev/shm.
# It needs the machine's RouDi for itself: it refuses to run beside another iox-roudi.
# Usage: bench/endurance/endurance.sh BUILD_DIR OUT_DIR [KILLS] [STARTS]
set -uo pipefail
build=$(cd "${1:-build}" && pwd)
out=${2:-$build/endurance}
kills=${3:-100}
starts=${4:-1000}
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
bin=$build/bin
mkdir -p "$out"
pgrep -x iox-roudi > /dev/null && { echo "endurance: an iox-roudi is running; this needs the machine's RouDi for itself" >&2; exit 2; }
rig=endure-$$
domain=${ENDURANCE_DOMAIN:-69}
config=$out/rig.toml
sed -e "s/name = \"trms\"/name = \"$rig\"/" -e "s/domain = 0/domain = $domain/" "$src/config/trms-sim.toml" > "$config"
now() { echo "$EPOCHREALTIME"; }
ms_since() { python3 -c "import sys; print(round((float(sys.argv[2]) - float(sys.argv[1])) * 1000))" "$1" "$(now)"; }
roudi="" daemon="" sim=""
cleanup() { for p in $daemon $sim $roudi; do kill -KILL "$p" 2> /dev/null; done; wait 2> /dev/null; }
trap cleanup EXIT
start_roudi() {  # start_roudi LOG
  iox-roudi -l warning > "$1" 2>&1 &
  roudi=$!
  for _ in $(seq 200); do [ -e /dev/shm/iceoryx_mgmt ] && return 0; sleep 0.01; done
  return 1
}
# wait_log FILE TEXT SECONDS
wait_log() { local n=$(($3 * 100)); for _ in $(seq $n); do grep -q "$2" "$1" 2> /dev/null && return 0; sleep 0.01; done; return 1; }
stop() {  # stop PID: SIGTERM, exit 0 within 5 s
  kill -TERM "$1" 2> /dev/null
  for _ in $(seq 500); do kill -0 "$1" 2> /dev/null || break; sleep 0.01; done
  kill -0 "$1" 2> /dev/null && { kill -KILL "$1"; wait "$1" 2> /dev/null; return 1; }
  wait "$1"
}
# Status says safety ok and running, within 3 s (Status comes every status_period_ms = 500 ms, so
# the one read first may predate the reset).
status_ok() {
  local s
  for _ in $(seq 6); do
    s=$("$bin/rotorlab" status -c "$config" --json --timeout 5 2> /dev/null) &&
      grep -q '"safety":"ok"' <<< "$s" && grep -q '"mode":"running"' <<< "$s" && return 0
    sleep 0.5
  done
  return 1
}

# ---- 1. kill -9 of the simulator ------------------------------------------------------------------
echo "endurance: kill -9 of the simulator x $kills"
start_roudi "$out/kills-roudi.log" || { echo "RouDi did not start"; exit 1; }
"$bin/rotorlabd" --config "$config" > "$out/kills-daemon.out" 2> "$out/kills-daemon.err" &
daemon=$!
"$bin/rotorlab-sim" --config "$config" > "$out/kills-sim.out" 2> "$out/kills-sim.err" &
sim=$!
wait_log "$out/kills-daemon.err" "first good cycle" 20 || { echo "the daemon never got its first good cycle"; exit 1; }
latches() { grep -c "safe output until" "$out/kills-daemon.err" 2> /dev/null || true; }
kill_failures=0
: > "$out/kills.csv"
for i in $(seq "$kills"); do
  t=$(now)
  kill -KILL "$sim"
  wait "$sim" 2> /dev/null
  latched=""
  for _ in $(seq 300); do [ "$(latches)" -ge "$i" ] && { latched=1; break; }; sleep 0.01; done
  "$bin/rotorlab-sim" --config "$config" > "$out/kills-sim.out" 2> "$out/kills-sim.err" &
  sim=$!
  ok=""
  for _ in $(seq 100); do
    if "$bin/rotorlab" reset -c "$config" --timeout 5 > /dev/null 2>&1; then ok=1; break; fi
    sleep 0.1
  done
  why=""
  [ -n "$latched" ] || why="the daemon did not latch sensor_stale within 3 s"
  [ -n "$ok" ] || why="${why:+$why; }reset never accepted"
  [ -z "$why" ] && ! status_ok && why="Status not ok after the reset"
  kill -0 "$daemon" 2> /dev/null || why="the daemon died"
  if [ -n "$why" ]; then
    kill_failures=$((kill_failures + 1))
    echo "  kill $i: FAILED: $why"
    kill -0 "$daemon" 2> /dev/null || break
  fi
  echo "$i,$(ms_since "$t"),${why:-ok}" >> "$out/kills.csv"
done
stop "$daemon" || echo "  the daemon did not exit 0 at the end"
stop "$sim"
stop "$roudi"
roudi_exit=$?
echo "  RouDi exited with $roudi_exit after the kills$([ "$roudi_exit" -ne 0 ] && echo ": $(tail -3 "$out/kills-roudi.log" | tr '\n' ' ')")"
daemon="" sim="" roudi=""

# ---- 2. start and stop of the whole stack ----------------------------------------------------------
echo "endurance: start and stop of RouDi, rotorlabd and rotorlab-sim x $starts"
start_failures=0
: > "$out/starts.csv"
for i in $(seq "$starts"); do
  t=$(now)
  why=""
  start_roudi "$out/roudi.log" || why="RouDi did not start"
  if [ -z "$why" ]; then
    "$bin/rotorlabd" --config "$config" > "$out/daemon.out" 2> "$out/daemon.err" &
    daemon=$!
    "$bin/rotorlab-sim" --config "$config" > "$out/sim.out" 2> "$out/sim.err" &
    sim=$!
    wait_log "$out/daemon.err" "first good cycle" 10 || why="no first good cycle within 10 s"
    ready_ms=$(ms_since "$t")
    stop "$daemon" || why="${why:+$why; }rotorlabd did not exit 0"
    stop "$sim" || why="${why:+$why; }rotorlab-sim did not exit 0"
  fi
  stop "$roudi" || why="${why:+$why; }iox-roudi did not exit 0"
  daemon="" sim="" roudi=""
  left=$(ls /dev/shm | grep -c iceoryx || true)
  [ "$left" -eq 0 ] || { why="${why:+$why; }$left iceoryx segments left in /dev/shm"; rm -f /dev/shm/iceoryx*; }
  if [ -n "$why" ]; then
    start_failures=$((start_failures + 1))
    echo "  start $i: FAILED: $why"
    cp "$out/daemon.err" "$out/failed-$i.daemon.err" 2> /dev/null
  fi
  echo "$i,${ready_ms:-0},$(ms_since "$t"),${why:-ok}" >> "$out/starts.csv"
  [ $((i % 100)) -eq 0 ] && echo "  $i starts, $start_failures failed"
done

python3 - "$out" "$kills" "$kill_failures" "$starts" "$start_failures" << 'EOF'
import csv, json, statistics, sys
out, kills, kill_failures, starts, start_failures = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
def stats(values):
    values = sorted(values)
    if not values: return {}
    return {"median": statistics.median(values), "p99": values[min(len(values) - 1, int(0.99 * len(values)))], "max": values[-1]}
k = [int(r[1]) for r in csv.reader(open(out + "/kills.csv"))]
s = list(csv.reader(open(out + "/starts.csv")))
summary = {"kills": {"runs": len(k), "failures": kill_failures, "kill_to_reset_ok_ms": stats(k)},
           "starts": {"runs": len(s), "failures": start_failures, "start_to_first_good_cycle_ms": stats([int(r[1]) for r in s]),
                      "whole_iteration_ms": stats([int(r[2]) for r in s])}}
json.dump(summary, open(out + "/summary.json", "w"), indent=1)
print(json.dumps(summary))
EOF
[ "$kill_failures" -eq 0 ] && [ "$start_failures" -eq 0 ]
