# Sourced by the test scripts that start a rig's processes by hand: `pids+=($!)` after each
# background start, and they are stopped when the script exits (SIGTERM, then SIGKILL after
# 0.3 s). start_rig CONFIG TAG starts rotorlabd and rotorlab-sim on CONFIG (logs
# $work/TAG-daemon.{out,err}, $work/TAG-sim.{out,err}; pids in $daemon_pid, $sim_pid). fail MESSAGE
# prints it and the last lines of every $work/*.err log, and exits 1.
# Needs $work (the script's scratch directory) and $bin (the build's bin/) set before it is sourced.
pids=()
stop_processes() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.3
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
}
trap stop_processes EXIT
start_rig() {
  "$bin/rotorlabd" --config "$1" > "$work/$2-daemon.out" 2> "$work/$2-daemon.err" &
  daemon_pid=$!
  pids+=($daemon_pid)
  "$bin/rotorlab-sim" --config "$1" > "$work/$2-sim.out" 2> "$work/$2-sim.err" &
  sim_pid=$!
  pids+=($sim_pid)
}
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.err; do
    [ -s "$f" ] && { echo "--- $f" >&2; tail -20 "$f" >&2; }
  done
  exit 1
}
