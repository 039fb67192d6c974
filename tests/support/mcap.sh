#!/usr/bin/env bash
# MCAP recordings read by the format's own reader (issue 24): @mcap/core's indexed reader, every
# chunk's, the summary's and the data section's CRC checked (web/tests/mcap_read.mjs).
#   1. an experiment's run.mcap (zstd): one State message per row of its data.csv, equal to it
#      (t, cycle, y, r, u, controller and the true outputs), statistics and chunk indexes that
#      agree; `rotorlab identify` and `rotorlab plot` read it as they read data.csv;
#   2. a live rig recorded by `rotorlab record --format mcap --compression lz4` beside
#      `rotorlab record` to CSV: the same State values for the same cycles, Status and Event
#      messages, and the command audit (a Command sent through the web station during the record,
#      and its reply).
# Usage: mcap.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
bin=$build/bin
work=$(mktemp -d /tmp/rotorlab-mcap.XXXXXX)
source "$src/tests/support/processes.sh"
[ -d "$src/web/node_modules/@mcap/core" ] || fail "@mcap/core missing: scripts/install-deps.sh runs npm ci in web/"

# 1. An experiment's run.mcap.
"$bin/rotorlab" experiment "$src/experiments/ident_trms_prbs.toml" --out "$work/exp" --engine inproc --no-plots -q 2> "$work/exp.err" || fail "the experiment"
node "$src/web/tests/mcap_read.mjs" "$work/exp/run.mcap" > "$work/exp.json" 2> "$work/read-exp.err" || fail "@mcap/core refused run.mcap: $(cat "$work/read-exp.err")"
python3 - "$work/exp.json" "$work/exp/data.csv" <<'EOF' || fail "run.mcap against data.csv"
import csv, json, sys
f = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
problems = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: problems.append(what)
st = f["statistics"]
states = [m for m in f["messages"] if m["topic"] == "/trms/state"]
truth = [m for m in f["messages"] if m["topic"] == "/trms/true_output"]
check(f["data_section_crc_checked"], "the data section's CRC present and checked")
check(st["message_count"] == len(f["messages"]) and st["chunk_count"] == len(f["chunks"]) > 1,
      f"statistics: {st['message_count']} messages in {st['chunk_count']} chunks, as read")
check(all(c["compression"] == "zstd" and c["compressed"] < c["uncompressed"] for c in f["chunks"]), "every chunk zstd-compressed")
ch = {c["topic"]: c for c in f["channels"]}
check(ch["/trms/state"]["schema_name"] == "rotorlab.State" and ch["/trms/state"]["schema_encoding"] == "jsonschema"
      and json.loads(ch["/trms/state"]["schema"])["type"] == "object", "State channel with its JSON Schema")
check(ch["/trms/state"]["metadata"] == {"outputs": "az,el", "inputs": "main,tail"}, f"labels {ch['/trms/state']['metadata']}")
check(len(states) == len(rows) == len(truth), f"{len(states)} State messages, {len(truth)} true outputs, {len(rows)} rows of data.csv")
bad = 0
for m, t, row in zip(states, truth, rows):
    s, y = json.loads(m["data"]), json.loads(t["data"])["y"]
    same = (float(row["t_s"]) == s["t"] and int(row["cycle"]) == s["cycle"] and row["controller"] == s["controller"]
            and [float(row[k]) for k in ("y_az", "y_el")] == s["y"] and [float(row[k]) for k in ("r_az", "r_el")] == s["r"]
            and [float(row[k]) for k in ("u_main", "u_tail")] == s["u"] and [float(row[k]) for k in ("y_true_az", "y_true_el")] == y
            and int(m["log_time"]) == round(s["t"] * 1e9))
    bad += not same
check(bad == 0, f"every message equal to its row, exactly ({bad} differ), stamped with the simulated time")
sys.exit(1 if problems else 0)
EOF
"$bin/rotorlab" identify "$work/exp/data.csv" --config "$src/config/trms-sim.toml" --params k_v --json -q > "$work/id-csv.json" 2> "$work/id-csv.err" || fail "identify data.csv"
"$bin/rotorlab" identify "$work/exp/run.mcap" --config "$src/config/trms-sim.toml" --params k_v --json -q > "$work/id-mcap.json" 2> "$work/id-mcap.err" || fail "identify run.mcap"
python3 - "$work/id-csv.json" "$work/id-mcap.json" <<'EOF' || fail "identify of run.mcap is not that of data.csv"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
va, vb = a["parameters"]["k_v"]["value"], b["parameters"]["k_v"]["value"]
# The same rows: equal up to the last bits (Eigen's sums depend on where the vectors sit in memory).
ok = abs(va - vb) <= 1e-9 * abs(va) and all(abs(a["fit_percent"][k] - b["fit_percent"][k]) <= 1e-9 * abs(a["fit_percent"][k]) for k in a["fit_percent"])
print(("ok   " if ok else "FAIL ") + f"identify: k_v {va!r} from data.csv, {vb!r} from run.mcap")
sys.exit(0 if ok else 1)
EOF
"$bin/rotorlab" plot "$work/exp/run.mcap" --out "$work/plot" 2> "$work/plot.err" || fail "plot run.mcap"
[ "$(head -c 4 "$work/plot/outputs.png" | tail -c 3)" = "PNG" ] || fail "no outputs.png from run.mcap"
grep -q "y_true_az" "$work/plot/run.csv" || fail "the plotted table has no true outputs"
echo "ok   rotorlab plot run.mcap: outputs.png, inputs.png"

# 2. A live rig.
rig=mcap-$$
sed -e "s/name = \"trms\"/name = \"$rig\"/" -e "s/domain = 0/domain = 71/" -e "s/^state_decimation = 10 /state_decimation = 5 /" "$src/config/trms-sim.toml" > "$work/rig.toml"
start_rig "$work/rig.toml" rig
"$bin/rotorlab" status -c "$work/rig.toml" --timeout 20 > /dev/null || fail "the rig did not come up"
# The command comes from a client that runs before the recorders start (the web station), so that
# its writer knows their readers when it writes (docs/monitoring.md: a client that writes at once,
# as the CLI does, may not reach a recorder it has not discovered yet; its reply always does).
head -c 24 /dev/urandom | base64 | tr -d '/+=' > "$work/token"
"$bin/rotorlab" web -c "$work/rig.toml" --port 0 --port-file "$work/port" --operator-token-file "$work/token" > "$work/web.out" 2> "$work/web.err" &
pids+=($!)
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
[ -s "$work/port" ] || fail "rotorlab web did not start"
sleep 1
"$bin/rotorlab" record -c "$work/rig.toml" --format mcap --compression lz4 --out "$work/live.mcap" --seconds 5 2> "$work/record-mcap.err" &
rec_mcap=$!
"$bin/rotorlab" record -c "$work/rig.toml" --out "$work/live.csv" --seconds 5 2> "$work/record-csv.err" &
rec_csv=$!
sleep 2
node "$src/web/tests/ws_command.mjs" --url "ws://127.0.0.1:$(cat "$work/port")/ws" --token-file "$work/token" \
  --command '{"verb":"reference","values":[0.25,0.15]}' > "$work/set.out" 2> "$work/set.err" || fail "the reference through the station: $(cat "$work/set.err")"
wait $rec_mcap || fail "record --format mcap: $(cat "$work/record-mcap.err")"
wait $rec_csv || fail "record to CSV: $(cat "$work/record-csv.err")"
cat "$work/record-mcap.err"
node "$src/web/tests/mcap_read.mjs" "$work/live.mcap" > "$work/live.json" 2> "$work/read-live.err" || fail "@mcap/core refused live.mcap: $(cat "$work/read-live.err")"
python3 - "$work/live.json" "$work/live.csv" "$rig" <<'EOF' || fail "live.mcap against the CSV recorded beside it"
import csv, json, sys
f = json.load(open(sys.argv[1]))
rows = {int(r["cycle"]): r for r in csv.DictReader(open(sys.argv[2]))}
rig = sys.argv[3]
problems = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: problems.append(what)
by = lambda kind: [json.loads(m["data"]) for m in f["messages"] if m["topic"] == f"/{rig}/{kind}"]
states = by("state")
check(all(c["compression"] == "lz4" for c in f["chunks"]) and f["data_section_crc_checked"], f"{len(f['chunks'])} lz4 chunks, CRCs checked")
ch = {c["topic"]: c for c in f["channels"]}
check(ch[f"/{rig}/state"]["metadata"] == {"outputs": "az[rad],el[rad]", "inputs": "main[drive units],tail[drive units]"}, "labels with units from the deployment")
common = [s for s in states if s["cycle"] in rows]
same = sum(float(rows[s["cycle"]]["t[s]"]) == s["t"] and [float(rows[s["cycle"]][k]) for k in ("y_az[rad]", "y_el[rad]")] == s["y"]
           and [float(rows[s["cycle"]][k]) for k in ("r_az[rad]", "r_el[rad]")] == s["r"]
           and [float(rows[s["cycle"]][k]) for k in ("u_main[drive units]", "u_tail[drive units]")] == s["u"]
           and rows[s["cycle"]]["controller"] == s["controller"] for s in common)
check(len(states) >= 500 and len(common) >= 0.95 * min(len(states), len(rows)) and same == len(common),
      f"{len(states)} State messages, {len(rows)} CSV rows; {same} of the {len(common)} cycles in both equal")
check(len(by("status")) >= 5, f"{len(by('status'))} Status messages")
commands = [c for c in by("command") if c["verb"] == "reference"]
check(len(commands) == 1 and commands[0]["values"] == [0.25, 0.15] and ":web/127.0.0.1" in commands[0]["client"] and commands[0]["topic"] == "rotorlab_Command",
      f"the command audit: {commands}")
replies = [r for r in by("command_reply") if commands and r["id"] == commands[0]["id"] and r["client"] == commands[0]["client"]]
check(len(replies) == 1 and replies[0]["result"] == 0 and replies[0]["effective_cycle"] > 0, f"its reply: {replies}")
check(any(e["kind"] == "reference" for e in by("event")), f"the reference Event among {len(by('event'))}")
sys.exit(1 if problems else 0)
EOF
echo "mcap: all checks passed"
