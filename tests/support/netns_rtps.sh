#!/usr/bin/env bash
# Remote monitors (issue 9): two network namespaces joined by a veth pair, the whole rig (iceoryx
# RouDi outside, rotorlab-sim and rotorlabd inside "rig"), a monitor in "lab" that receives State
# over the veth, and the traffic on the wire captured there and decoded by tshark as RTPS.
# Usage: netns_rtps.sh BUILD_DIR SOURCE_DIR. Needs root (ip netns), iproute2 and tshark.
set -euo pipefail
build=$1
src=$2
bin=$build/bin
tag=$$
ns_rig=rl-rig-$tag
ns_lab=rl-lab-$tag
if_rig=rlr$tag
if_lab=rll$tag
domain=66
work=$(mktemp -d /tmp/rotorlab-netns.XXXXXX)
source "$(dirname "$0")/veth_pair.sh"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for _ in $(seq 50); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  veth_pair_down "$ns_rig" "$ns_lab"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; for f in "$work"/*.err; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }

for tool in ip tshark; do command -v $tool >/dev/null || fail "$tool not installed (scripts/install-deps.sh)"; done
veth_pair_up "$ns_rig" "$ns_lab" "$if_rig" "$if_lab" 10.77.0 || fail "cannot create a network namespace (needs root / CAP_SYS_ADMIN)"
rig=netns-$tag
sed -e "s/name = \"trms\"/name = \"$rig\"/" -e "s/domain = 0/domain = $domain/" -e "s/loopback = true/loopback = false/" \
  "$src/config/trms-sim.toml" > "$work/rig.toml"
grep -q "loopback = false" "$work/rig.toml" || fail "could not switch the deployment off loopback DDS"

in_lab() { ip netns exec "$ns_lab" env CYCLONEDDS_URI="$(veth_cyclone_uri "$if_lab" 10.77.0.1)" "$@"; }

# The capture first, so that discovery is on it too.
ip netns exec "$ns_lab" tshark -q -i "$if_lab" -f udp -w "$work/wire.pcapng" > "$work/tshark.out" 2> "$work/tshark.err" &
pids+=($!)
for _ in $(seq 100); do grep -q "Capturing on" "$work/tshark.err" 2>/dev/null && break; sleep 0.1; done
grep -q "Capturing on" "$work/tshark.err" || fail "tshark did not start capturing"

# Started directly (not through a shell function, which would fork a subshell): `ip netns exec`
# execs the program, so $! is the program itself and the cleanup reaches it.
ip netns exec "$ns_rig" env CYCLONEDDS_URI="$(veth_cyclone_uri "$if_rig" 10.77.0.2)" "$bin/rotorlabd" --config "$work/rig.toml" > "$work/daemon.out" 2> "$work/daemon.err" &
pids+=($!)
ip netns exec "$ns_rig" env CYCLONEDDS_URI="$(veth_cyclone_uri "$if_rig" 10.77.0.2)" "$bin/rotorlab-sim" --config "$work/rig.toml" > "$work/sim.out" 2> "$work/sim.err" &
pids+=($!)

# The monitor knows only the domain and the rig name: everything else comes over the wire.
in_lab "$bin/rotorlab" monitor --domain $domain --rig "$rig" --json --count 100 --timeout 20 > "$work/monitor.out" 2> "$work/monitor.err" \
  || fail "the monitor in the other namespace got no State"
received=$(grep -c '"cycle":' "$work/monitor.out")
[ "$received" -eq 100 ] || fail "expected 100 State samples, got $received"
grep -q "\"rig\":\"$rig\"" "$work/monitor.out" || fail "State of another rig"
sleep 0.5
kill -INT "${pids[0]}"; wait "${pids[0]}" 2>/dev/null || true

# RTPS's heuristic dissector first: by port alone, some of a domain's unicast ports belong to other
# protocols in Wireshark's table (seen: 132 of 175 packets decoded as PROFINET IO). Two passes, so
# that IP fragments know the frame their datagram is reassembled in: Cyclone packs submessages into
# datagrams of up to 14 720 bytes (its MaxMessageSize) and leaves their fragmentation to IP, so a
# discovery burst larger than the veth's 1500-byte MTU arrives as two or more frames (seen: 1 in ~8
# runs). What must decode as RTPS is every UDP datagram; every other frame must be a fragment of one.
shark() { tshark -2 -r "$work/wire.pcapng" -o udp.try_heuristic_first:TRUE -Y "$1" 2>/dev/null | wc -l; }
datagrams=$(shark udp)
rtps_datagrams=$(shark rtps)
fragments=$(shark '!udp && ip.reassembled_in')
stray=$(shark '!udp && !ip.reassembled_in')
# SEDP (the built-in publications writer, 0x3c2) announcing the daemon's State writer, and DATA of
# user writers from the rig's address, which tshark attributes to their topics from that discovery.
announced=$(shark 'ip.src == 10.77.0.1 && rtps.sm.wrEntityId == 0x000003c2 && rtps.param.topicName == "rotorlab_State"')
state_data=$(shark 'ip.src == 10.77.0.1 && rtps.sm.wrEntityId.entityKind == 0x02 && rtps.param.topicName == "rotorlab_State"')
echo "[ figure ] monitor in $ns_lab received $received State samples from rotorlabd in $ns_rig"
echo "[ figure ] captured $datagrams UDP datagrams on $if_lab (and $fragments more IP fragments of them), $rtps_datagrams decoded as RTPS; $announced SEDP announcements of rotorlab_State; $state_data DATA packets of rotorlab_State from the rig"
[ "$datagrams" -gt 0 ] && [ "$rtps_datagrams" -eq "$datagrams" ] || fail "not every UDP datagram on the veth decodes as RTPS"
[ "$stray" -eq 0 ] || fail "$stray frames on the veth are neither UDP nor a fragment of a reassembled UDP datagram"
[ "$announced" -gt 0 ] || fail "no SEDP announcement of rotorlab_State"
[ "$state_data" -ge "$received" ] || fail "fewer rotorlab_State DATA packets on the wire than State samples received"
# The rig stops cleanly when asked: nothing is left running in the namespace.
kill -TERM "${pids[1]}" "${pids[2]}"
wait "${pids[1]}" || fail "rotorlabd exited with $? on SIGTERM"
wait "${pids[2]}" 2>/dev/null || true
echo "PASS"
