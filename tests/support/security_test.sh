#!/usr/bin/env bash
# DDS Security on a running rig (issue 10): a lab CA and identities from scripts/lab-ca.sh; the
# daemon authenticated as `daemon`; then who may do what, through the real CLI:
#   any authenticated participant reads telemetry; an operator sets references and parameters;
#   a supervisor swaps controllers and resets; everyone may stop;
#   an unauthenticated participant, an identity from a rogue CA and a monitor-role identity
#   cannot command the rig, and a monitor without identity receives nothing;
#   on the wire (tshark on lo) the traffic carries protected submessages and no State value in
#   clear, while the same capture of a rig without DDS Security shows that value (the control).
# Usage: security_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$1
src=$2
bin=$build/bin
work=$(mktemp -d /tmp/rotorlab-security.XXXXXX)
domain=82
failures=0
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; sleep 0.3; for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT
check() {  # expected-rc description command...
  local want=$1 what=$2
  shift 2
  "$@" > "$work/last.out" 2> "$work/last.err"
  local rc=$?
  if [ "$rc" -eq "$want" ]; then echo "ok   $what (exit $rc)"; else echo "FAIL $what: exit $rc, expected $want"; cat "$work/last.out" "$work/last.err"; failures=$((failures + 1)); fi
}

# capture_start PORT_LO PORT_HI / capture_stop: UDP on lo for one DDS domain's ports, with tshark.
capture_start() {
  tshark -q -i lo -f "udp portrange $1-$2" -w "$work/wire$3.pcapng" > "$work/tshark$3.out" 2> "$work/tshark$3.err" &
  tshark_pid=$!
  for _ in $(seq 100); do grep -q "Capturing on" "$work/tshark$3.err" 2>/dev/null && break; sleep 0.1; done
  grep -q "Capturing on" "$work/tshark$3.err" || { echo "FAIL: tshark did not start capturing"; cat "$work/tshark$3.err"; exit 1; }
}
capture_stop() { sleep 0.3; kill -INT "$tshark_pid"; wait "$tshark_pid" 2>/dev/null; }
# in_clear FILE VALUE: does the capture hold VALUE's 8 bytes (a double, either byte order)?
in_clear() { python3 -c '
import struct, sys
data = open(sys.argv[1], "rb").read()
v = float(sys.argv[2])
sys.exit(0 if struct.pack("<d", v) in data or struct.pack(">d", v) in data else 1)' "$1" "$2"; }
# DDS domain d's ports (RTPS default mapping: 7400 + 250 d, and the unicast offsets above it).
ports() { echo $((7400 + 250 * $1)) $((7400 + 250 * $1 + 249)); }
marker=0.2718281828459045   # a reference value to look for on the wire

lab=$work/lab
rogue=$work/rogue
"$src/scripts/lab-ca.sh" init "$lab" $domain-$domain > /dev/null
for id in "trms-daemon daemon" "sup supervisor" "op operator" "mon monitor"; do "$src/scripts/lab-ca.sh" identity "$lab" $id > /dev/null; done
"$src/scripts/lab-ca.sh" init "$rogue" $domain-$domain > /dev/null
"$src/scripts/lab-ca.sh" identity "$rogue" intruder supervisor > /dev/null

rig=sec-$$
config=$work/rig.toml
sed -e "s/name = \"trms\"/name = \"$rig\"/" -e "s/domain = 0/domain = $domain\nidentity = \"${lab//\//\\/}\/trms-daemon\"/" "$src/config/trms-sim.toml" > "$config"
grep -q "^identity = " "$config" || { echo "FAIL: could not give the deployment its identity"; exit 1; }
start_rig() {  # config tag: rotorlabd and rotorlab-sim on it; the daemon's pid in $daemon
  "$bin/rotorlabd" --config "$1" > "$work/daemon$2.out" 2> "$work/daemon$2.err" &
  daemon=$!
  pids+=($daemon)
  "$bin/rotorlab-sim" --config "$1" > "$work/sim$2.out" 2> "$work/sim$2.err" &
  pids+=($!)
  sleep 1
  kill -0 $daemon 2>/dev/null || { echo "FAIL: rotorlabd did not start on $1"; cat "$work/daemon$2.err"; exit 1; }
}
start_rig "$config" ""
R() { "$bin/rotorlab" "$@" -c "$config" --timeout 6; }

echo "-- authenticated participants read telemetry"
check 0 "a monitor reads Status" R status --identity "$lab/mon"
check 0 "an operator reads State" R monitor --count 5 --json --identity "$lab/op"
echo "-- an operator sets references and parameters, not more"
check 0 "operator: set reference" R set reference 0.25,0.3 --identity "$lab/op"
check 0 "operator: params --set" R params pid --set kp_el=1.1 --identity "$lab/op"
check 4 "operator: swap is refused" R swap pid_b --identity "$lab/op"
grep -q "may not publish rotorlab_Command_supervisor" "$work/last.err" || { echo "FAIL: the refusal does not say why"; cat "$work/last.err"; failures=$((failures + 1)); }
echo "-- a supervisor swaps controllers and resets"
check 0 "supervisor: swap" R swap pid_b --identity "$lab/sup"
check 0 "supervisor: reset" R reset --identity "$lab/sup"
check 0 "supervisor: set reference" R set reference 0.2,0.3 --identity "$lab/sup"
echo "-- a monitor-role identity cannot command"
check 4 "monitor: set reference" R set reference 0.3,0.3 --identity "$lab/mon"
check 4 "monitor: swap" R swap pid --identity "$lab/mon"
check 4 "monitor: params --set" R params pid --set kp_el=1.3 --identity "$lab/mon"
echo "-- an unauthenticated participant gets nothing"
check 2 "no identity: status" R status
grep -q "uses DDS Security" "$work/last.err" || { echo "FAIL: no hint at DDS Security"; cat "$work/last.err"; failures=$((failures + 1)); }
check 2 "no identity: swap" R swap pid
check 2 "no identity: stop" R stop
echo "-- an identity from a rogue CA gets nothing"
check 2 "rogue CA: status" R status --identity "$rogue/intruder"
check 2 "rogue CA: swap" R swap pid --identity "$rogue/intruder"
# Nothing the refused ones sent changed the rig: pid_b (the supervisor's swap) and (0.2, 0.3).
R status --json --identity "$lab/mon" > "$work/status.json" 2>/dev/null
grep -q '"controller":"pid_b"' "$work/status.json" || { echo "FAIL: controller changed by a refused identity"; cat "$work/status.json"; failures=$((failures + 1)); }
R monitor --count 1 --json --identity "$lab/mon" > "$work/state.json" 2>/dev/null
grep -q '"r":\[0.20000000000000001,0.29999999999999999\]' "$work/state.json" || { echo "FAIL: reference changed by a refused identity"; cat "$work/state.json"; failures=$((failures + 1)); }
echo "-- encryption on the wire: protected submessages, no State value in clear"
capture_start $(ports $domain) ""
check 0 "operator: set reference to the marker $marker" R set reference $marker,0.3 --identity "$lab/op"
check 0 "a monitor reads State with the marker" R monitor --count 20 --json --identity "$lab/mon"
grep -q "\"r\":\[${marker:0:12}" "$work/last.out" || { echo "FAIL: the monitor did not see the marker"; head -2 "$work/last.out"; failures=$((failures + 1)); }
capture_stop
# RTPS's heuristic dissector first: by port alone, some of a domain's unicast ports belong to other
# protocols in Wireshark's table (seen: 132 of 175 packets decoded as PROFINET IO).
rtps=$(tshark -r "$work/wire.pcapng" -o udp.try_heuristic_first:TRUE -Y rtps 2>/dev/null | wc -l)
protected=$(tshark -r "$work/wire.pcapng" -o udp.try_heuristic_first:TRUE -Y 'rtps.sm.id == 0x31 || rtps.sm.id == 0x33' 2>/dev/null | wc -l)
# DATA submessages outside any protection, by writer: only builtin writers (entity kind 0xc2/0xc3:
# participant discovery, the authentication handshake, plain liveliness), never a user writer.
plain_writers=$(tshark -r "$work/wire.pcapng" -o udp.try_heuristic_first:TRUE -Y 'rtps.sm.id == 0x15 && !(rtps.sm.id == 0x31 || rtps.sm.id == 0x33)' -T fields -e rtps.sm.wrEntityId 2>/dev/null |
  tr ',' '\n' | sed '/^$/d' | sort | uniq -c | awk '{printf "%s %s ", $2, $1}')
echo "   captured $rtps RTPS packets: $protected with SEC_PREFIX/SRTPS_PREFIX submessages; unprotected DATA by writer: $plain_writers"
[ "$protected" -gt 0 ] || { echo "FAIL: no protected submessage on the wire"; failures=$((failures + 1)); }
for w in $plain_writers; do
  case "$w" in 0x*) case "$w" in *c2 | *c3) ;; *) echo "FAIL: unprotected DATA from user writer $w"; failures=$((failures + 1)) ;; esac ;; esac
done
if in_clear "$work/wire.pcapng" $marker; then echo "FAIL: the marker's bytes are on the wire in clear"; failures=$((failures + 1)); else echo "ok   the marker's bytes are not on the wire"; fi
R set reference 0.2,0.3 --identity "$lab/op" > /dev/null 2>&1
check 2 "no identity: a monitor receives no State" R monitor --count 1 --json
[ ! -s "$work/last.out" ] || { echo "FAIL: a monitor without identity printed State"; failures=$((failures + 1)); }
echo "-- who changed what at which cycle (the daemon's event log)"
grep -E "(reference|params|swap|reset)( [a-z0-9_-]+)? from " "$work/daemon.err" | sed 's/^/   /' | head -6
echo "-- everyone may stop"
check 0 "monitor: stop" R stop --identity "$lab/mon"
for _ in $(seq 50); do kill -0 $daemon 2>/dev/null || break; sleep 0.1; done
wait $daemon
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: the daemon exited with $rc after stop"; failures=$((failures + 1)); }
echo "-- the fallback without certificates: telemetry read-only over DDS, commands on a local socket"
rig2=secfb-$$
config2=$work/fallback.toml
sed -e "s/name = \"trms\"/name = \"$rig2\"/" -e "s/domain = 0/domain = $((domain + 1))/" "$src/config/trms-sim.toml" > "$config2"
printf '\n[commands]\ndds = false\nlocal_socket = "%s"\n\n[log]\naudit = "%s"\n' "$work/cmd.sock" "$work/audit.jsonl" >> "$config2"
start_rig "$config2" 2
daemon2=$daemon
R2() { "$bin/rotorlab" "$@" -c "$config2" --timeout 4; }
check 0 "fallback: Status over DDS" R2 status
# The positive control of the wire check: without DDS Security the marker is in clear.
capture_start $(ports $((domain + 1))) 2
check 0 "fallback: set reference to the marker on the socket" R2 set reference $marker,0.3 --socket "$work/cmd.sock"
check 0 "fallback: a monitor reads State" R2 monitor --count 20 --json
capture_stop
if in_clear "$work/wire2.pcapng" $marker; then echo "ok   without DDS Security the marker's bytes are on the wire (the check sees them)"; else echo "FAIL: the positive control: the marker is not in the plain capture"; failures=$((failures + 1)); fi
check 2 "fallback: no command over DDS" R2 swap pid_b
check 0 "fallback: swap on the local socket" R2 swap pid_b --socket "$work/cmd.sock"
check 4 "fallback: a path as a controller name on the socket is refused" R2 swap ../../tmp/evil --socket "$work/cmd.sock"
check 0 "fallback: stop on the socket" R2 stop --socket "$work/cmd.sock"
wait $daemon2 || { echo "FAIL: the fallback daemon exited with $?"; failures=$((failures + 1)); }
echo "-- the audit trail ($work/audit.jsonl)"
sed 's/^/   /' "$work/audit.jsonl"
grep -q '"who":"local:uid=[0-9]*([a-z_0-9-]*):pid=[0-9]*","verb":"swap","target":"pid_b".*"applied":true' "$work/audit.jsonl" || { echo "FAIL: the swap is not audited with who sent it"; failures=$((failures + 1)); }
grep -q '"verb":"swap","target":"../../tmp/evil".*"applied":false' "$work/audit.jsonl" || { echo "FAIL: the refused swap is not audited"; failures=$((failures + 1)); }
[ $failures -eq 0 ] && echo PASS || { echo "$failures check(s) failed; daemon log:"; tail -20 "$work/daemon.err"; }
exit $failures
