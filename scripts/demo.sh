#!/usr/bin/env bash
# The main job: iox-roudi, the simulated TRMS and rotorlabd holding a setpoint, watched live by
# `rotorlab monitor` in the terminal and by the web ground station (`rotorlab web`, port
# DEMO_WEB_PORT, default 8080). Ctrl-C stops everything cleanly; DEMO_SECONDS=N stops by itself after N s.
# Usage: scripts/demo.sh BUILD_DIR [CONFIG]
set -uo pipefail
build=${1:-build}
config=${2:-config/trms-sim.toml}
bin="$build/bin"
logs=$(mktemp -d /tmp/rotorlab-demo-XXXXXX)
pids=()
started_roudi=""

stop_all() {
  trap - INT TERM EXIT
  echo
  echo "demo: stopping (daemon first, so the rig gets its safe output)"
  for pid in "${pids[@]}"; do
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.02; done
  done
  if [ -n "$started_roudi" ]; then
    kill -TERM "$started_roudi" 2>/dev/null
    for _ in $(seq 150); do kill -0 "$started_roudi" 2>/dev/null || break; sleep 0.02; done
  fi
  if [ -s "$logs/sim.out" ]; then echo "demo: simulator's last word: $(tail -1 "$logs/sim.out")"; fi
  echo "demo: logs in $logs"
}
trap stop_all INT TERM EXIT

if pgrep -x iox-roudi >/dev/null; then
  echo "demo: reusing the running iox-roudi"
else
  # setsid: a Ctrl-C in the terminal reaches only this script and the monitor; stop_all then
  # stops the daemon first (safe output), the simulator, and RouDi last.
  setsid iox-roudi -l warning > "$logs/roudi.log" 2>&1 &
  started_roudi=$!
  for _ in $(seq 200); do [ -e /dev/shm/iceoryx_mgmt ] && break; sleep 0.05; done
fi

setsid "$bin/rotorlab-sim" --config "$config" > "$logs/sim.out" 2> "$logs/sim.err" &
sim=$!
setsid "$bin/rotorlabd" --config "$config" > "$logs/daemon.out" 2> "$logs/daemon.err" &
daemon=$!
pids=("$daemon" "$sim")   # stop order
sleep 0.5
if ! kill -0 "$daemon" 2>/dev/null; then echo "demo: rotorlabd failed to start:"; cat "$logs/daemon.err"; exit 1; fi

# The web ground station next to the terminal monitor, with a fresh operator token.
web_port=${DEMO_WEB_PORT:-8080}
head -c 24 /dev/urandom | base64 | tr -d '/+=' > "$logs/operator-token"
chmod 600 "$logs/operator-token"
setsid "$bin/rotorlab" web --config "$config" --port "$web_port" --operator-token-file "$logs/operator-token" > "$logs/web.out" 2> "$logs/web.err" &
web=$!
pids=("$daemon" "$sim" "$web")
sleep 0.3
if kill -0 "$web" 2>/dev/null; then
  echo "demo: web ground station at http://127.0.0.1:$web_port/ (operator token: $(cat "$logs/operator-token"))"
  sleep 1.5
else
  echo "demo: the web ground station did not start: $(tail -1 "$logs/web.err")"
fi

monitor_args=(monitor --config "$config")
if [ -n "${DEMO_SECONDS:-}" ]; then monitor_args+=(--seconds "$DEMO_SECONDS"); fi
"$bin/rotorlab" "${monitor_args[@]}"
"$bin/rotorlab" status --config "$config" || true
