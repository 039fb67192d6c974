#!/usr/bin/env bash
# `rotorlab web` speaks the Foxglove WebSocket protocol (issue 24): a simulated TRMS under
# rotorlabd, `rotorlab web --rate 20` in front of it and `rotorlab monitor --json` beside it, and
# web/tests/foxglove.mjs driving the protocol's reference client (@foxglove/ws-protocol). Checks:
# serverInfo and the channels with their JSON Schemas; State at the station's rate, stamped with the
# rig's time, every message equal to what the monitor printed for the same cycle; publishing refused
# without the token and applied with it; a second rig advertised when it starts and unadvertised
# when it stops. Usage: foxglove.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
bin=$build/bin
work=$(mktemp -d /tmp/rotorlab-foxglove.XXXXXX)
source "$src/tests/support/processes.sh"
[ -d "$src/web/node_modules/@foxglove/ws-protocol" ] || fail "@foxglove/ws-protocol missing: scripts/install-deps.sh runs npm ci in web/"

rig=fox-$$
second=fox2-$$
for name in "$rig" "$second"; do
  sed -e "s/name = \"trms\"/name = \"$name\"/" -e "s/domain = 0/domain = 68/" "$src/config/trms-sim.toml" > "$work/$name.toml"
done
# The second rig off the first's CPU and below its priority: it only has to appear and go.
sed -i -e 's/^cpu = 1 /cpu = -1 /' -e 's/^priority = 80 /priority = 70 /' "$work/$second.toml"
head -c 24 /dev/urandom | base64 | tr -d '/+=' > "$work/token"

start_rig "$work/$rig.toml" "$rig"
"$bin/rotorlab" status -c "$work/$rig.toml" --timeout 20 > /dev/null || fail "the rig did not come up"
"$bin/rotorlab" web --domain 68 --loopback --port 0 --port-file "$work/port" --rate 20 --operator-token-file "$work/token" \
  > "$work/web.out" 2> "$work/web.err" &
pids+=($!)
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
[ -s "$work/port" ] || fail "rotorlab web did not start"
"$bin/rotorlab" monitor -c "$work/$rig.toml" --json --seconds 30 > "$work/monitor.jsonl" 2> "$work/monitor.err" &
monitor=$!
pids+=($monitor)
sleep 1

coproc NODE { node "$src/web/tests/foxglove.mjs" --url "ws://127.0.0.1:$(cat "$work/port")/" --token-file "$work/token" --rig "$rig" \
  --second-rig "$second" --seconds 4 --out "$work/foxglove.json" 2> "$work/node.err"; }
node_pid=$NODE_PID
second_daemon=""
while IFS= read -r line <&"${NODE[0]}"; do
  echo "node: $line"
  case $line in
    ready-for-second-rig)
      start_rig "$work/$second.toml" "$second"
      second_daemon=$daemon_pid
      second_sim=$sim_pid ;;
    second-rig-seen)
      kill -TERM "$second_daemon" "$second_sim" ;;
  esac
done
wait "$node_pid" || fail "the Foxglove client failed: $(cat "$work/node.err")"
wait "$monitor" || true

python3 - "$work/foxglove.json" "$work/monitor.jsonl" "$rig" <<'EOF' || fail "the checks above"
import json, statistics, sys
result = json.load(open(sys.argv[1]))
monitor = {}
for line in open(sys.argv[2]):
    line = line.strip()
    if line:
        monitor[json.loads(line)["cycle"]] = line
rig = sys.argv[3]
problems = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: problems.append(what)

info = result["server_info"]
check("clientPublish" in info["capabilities"] and info["supportedEncodings"] == ["json"], f"serverInfo: {info['name']}, {info['capabilities']}")
topics = {c["topic"]: c for c in result["channels"]}
for kind in ("state", "status", "event"):
    c = topics.get(f"/{rig}/{kind}")
    check(c is not None and c["encoding"] == "json" and c["schemaEncoding"] == "jsonschema" and c["schema"]["type"] == "object",
          f"/{rig}/{kind} advertised, JSON with a JSON Schema ({c['schemaName'] if c else 'missing'})")
states = [(int(s["timestamp_ns"]), s["payload"], json.loads(s["payload"])) for s in result["states"]]
check(len(states) >= 0.75 * 20 * 4, f"{len(states)} State messages in 4 s at --rate 20")
check(all(ts == round(p["t"] * 1e9) for ts, _, p in states), "every State stamped with the rig's time (t since the executive started)")
dt = [b[2]["t"] - a[2]["t"] for a, b in zip(states, states[1:])]
median = statistics.median(dt) if dt else 0
# A State's t is its cycle's wake-up time, so 5 cycles apart is 50 ms give or take the wake-up
# jitter (tens of us): the median may fall just below 50 ms.
check(0.049 <= median <= 0.05 + 0.021, f"the rate: median {median * 1000:.3f} ms of rig time between messages (1/20 s, State every 10 ms)")
matched = [(payload, monitor[p["cycle"]]) for _, payload, p in states if p["cycle"] in monitor]
same = sum(a == b for a, b in matched)
check(len(matched) >= 0.9 * len(states) and same == len(matched),
      f"{same} of {len(matched)} messages found in the monitor's output (of {len(states)}) identical, byte for byte")
check(result["statuses"] >= 1, f"{result['statuses']} Status messages on /{rig}/status")
check(result["events"] >= 1, f"{result['events']} Event messages on /{rig}/event (the operator's reference is one)")
refusals = result["refusals"]
check(len(refusals) >= 2 and all("not authorised" in r for r in refusals[:2]), f"publishing without the token refused: {refusals[:2]}")
op = result["operator"]
check(any(s["level"] == 0 and "applied" in s["message"] for s in op), f"the operator's reference applied: {[s['message'] for s in op]}")
second = result["second_rig"]
check(second.get("advertised") and second.get("unadvertised") and second.get("first_rig_still_advertised"),
      f"a second rig advertised when it started and unadvertised when it stopped: {second}")
sys.exit(1 if problems else 0)
EOF
grep -q "Foxglove session .* (operator)" "$work/web.err" || fail "the web log does not name the operator's Foxglove session"
grep -q "reference from .*:web/127.0.0.1" "$work/$rig-daemon.err" || fail "the daemon's log does not name the web client that set the reference"
echo "foxglove: all checks passed"
