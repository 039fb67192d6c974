#!/usr/bin/env bash
# Soak run (issue 10): the simulated TRMS under rotorlabd at 1 kHz for SOAK_MINUTES (default 30),
# with a terminal monitor, an event follower, the web ground station with a WebSocket client, a
# recorder restarted every minute, and commands all along (setpoint every 2 s, a swap every 30 s,
# a live parameter change every 60 s). Every 10 s it samples the daemon's RSS, open file
# descriptors and threads, and the Status counters. Writes DIR/samples.csv, DIR/summary.json,
# DIR/soak.png and prints the summary. Usage: bench/soak/soak.sh BUILD_DIR OUT_DIR
set -uo pipefail
build=${1:-build}
out=${2:-$build/soak}
minutes=${SOAK_MINUTES:-30}
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
bin=$build/bin
mkdir -p "$out"
rig=soak-$$
domain=${SOAK_DOMAIN:-68}
config=$out/rig.toml
sed -e "s/name = \"trms\"/name = \"$rig\"/" -e "s/domain = 0/domain = $domain/" "$src/config/trms-sim.toml" > "$config"
pids=()
started_roudi=""
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  [ -n "$started_roudi" ] && kill -TERM "$started_roudi" 2>/dev/null
}
trap cleanup EXIT
if ! pgrep -x iox-roudi >/dev/null; then
  iox-roudi -l warning > "$out/roudi.log" 2>&1 &
  started_roudi=$!
  for _ in $(seq 200); do [ -e /dev/shm/iceoryx_mgmt ] && break; sleep 0.05; done
fi

"$bin/rotorlabd" --config "$config" > "$out/daemon.out" 2> "$out/daemon.err" &
daemon=$!
"$bin/rotorlab-sim" --config "$config" > "$out/sim.out" 2> "$out/sim.err" &
sim=$!
pids+=($daemon $sim)
sleep 1
"$bin/rotorlab" monitor -c "$config" --json --timeout 60 > /dev/null 2> "$out/monitor.err" &
pids+=($!)
"$bin/rotorlab" events -c "$config" --json > "$out/events.jsonl" 2> "$out/events.err" &
pids+=($!)
head -c 24 /dev/urandom | base64 | tr -d '/+=' > "$out/token"
"$bin/rotorlab" web -c "$config" --port 0 --port-file "$out/web.port" --operator-token-file "$out/token" > /dev/null 2> "$out/web.err" &
pids+=($!)
for _ in $(seq 50); do [ -s "$out/web.port" ] && break; sleep 0.1; done
# A browser stand-in: Node's WebSocket client counting the messages it gets.
if node --experimental-websocket -e 'process.exit(typeof WebSocket === "function" ? 0 : 1)' 2>/dev/null; then
  node --experimental-websocket -e '
    const ws = new WebSocket(`ws://127.0.0.1:${process.argv[1]}/ws`);
    let n = 0; ws.onmessage = () => { n++; };
    setInterval(() => require("fs").writeFileSync(process.argv[2], String(n)), 5000);' "$(cat "$out/web.port")" "$out/ws.count" 2>/dev/null &
  pids+=($!)
fi

# Commands all along, from a loop of real CLI invocations.
(
  k=0
  controllers=(pid pid_c)
  while true; do
    sleep 2
    k=$((k + 1))
    az=$(awk -v k=$k 'BEGIN { printf "%.2f", 0.2 + 0.1 * (k % 3) }')
    el=$(awk -v k=$k 'BEGIN { printf "%.2f", 0.2 + 0.1 * ((k / 3) % 2) }')
    "$bin/rotorlab" set reference "$az,$el" -c "$config" > /dev/null 2>> "$out/commands.err" && echo ok reference >> "$out/commands.log" || echo refused reference >> "$out/commands.log"
    if [ $((k % 15)) -eq 0 ]; then
      c=${controllers[$(((k / 15) % 2))]}
      "$bin/rotorlab" swap "$c" -c "$config" > /dev/null 2>> "$out/commands.err" && echo ok swap >> "$out/commands.log" || echo refused swap >> "$out/commands.log"
    fi
    if [ $((k % 30)) -eq 0 ]; then
      "$bin/rotorlab" params pid --set "ki_el=0.$(( (k / 30) % 2 + 4 ))" -c "$config" > /dev/null 2>> "$out/commands.err" && echo ok params >> "$out/commands.log" || echo refused params >> "$out/commands.log"
    fi
  done
) &
pids+=($!)
# A recorder, restarted every minute (subscribe, record, unsubscribe: discovery churn).
(
  while true; do "$bin/rotorlab" record -c "$config" --out "$out/record.csv" --seconds 55 2>> "$out/record.err" > /dev/null; sleep 5; done
) &
pids+=($!)

echo "t_s,rss_kib,fds,threads,cycle,overruns,missed,stale_cycles,telemetry_dropped,swaps,rollbacks,safety" > "$out/samples.csv"
field() { sed -n "s/.*\"$1\":\([0-9.]*\).*/\1/p" <<< "$2"; }
end=$(( $(date +%s) + minutes * 60 ))
t0=$(date +%s)
echo "soak: $minutes min, rig $rig on domain $domain, daemon pid $daemon; samples every 10 s in $out/samples.csv"
while [ "$(date +%s)" -lt "$end" ]; do
  kill -0 $daemon 2>/dev/null || { echo "soak: the daemon died" >&2; break; }
  st=$("$bin/rotorlab" status -c "$config" --json 2>/dev/null)
  rss=$(awk '/VmRSS/ {print $2}' /proc/$daemon/status)
  threads=$(awk '/Threads/ {print $2}' /proc/$daemon/status)
  fds=$(ls /proc/$daemon/fd | wc -l)
  safety=$(sed -n 's/.*"safety":"\([a-z_]*\)".*/\1/p' <<< "$st")
  echo "$(( $(date +%s) - t0 )),$rss,$fds,$threads,$(field cycle "$st"),$(field overruns "$st"),$(field missed "$st"),$(field stale_cycles "$st"),$(field telemetry_dropped "$st"),$(field swaps "$st"),$(field rollbacks "$st"),$safety" >> "$out/samples.csv"
  sleep 10
done
alive=$(kill -0 $daemon 2>/dev/null && echo true || echo false)
python3 "$here/summarize.py" "$out" "$alive" "$minutes"
