#!/usr/bin/env bash
# Experiments side by side without a RouDi of their own (Stack::EnsureRoudi): the first one starts
# iox-roudi, the second finds it running and uses it. iceoryx's RouDi sends SIGTERM to every
# process registered with it when it stops, so before rotorlab shared it the first experiment's end
# took the second one's daemon down ("rotorlabd died before the end"). Now the first one waits for
# the second before it stops its RouDi: both runs complete with every cycle, the first exits after
# the second, and no RouDi is left behind. Needs no RouDi running (ctest runs it after roudi_stop).
# Usage: shared_roudi.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-shared-roudi.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
if pgrep -x iox-roudi > /dev/null; then fail "an iox-roudi runs already (pid $(pgrep -x iox-roudi | head -1)): this test needs none"; fi

scenario() {  # NAME DURATION_S
  sed -e "s|^config = .*|config = \"$src/config/quad-stand.toml\"|" -e "s|^duration_s = .*|duration_s = $2|" \
    "$src/experiments/ident_quad_stand.toml" > "$work/$1.toml"
}
scenario short 300.0   # about 5 s of wall time in lockstep
scenario long 900.0    # about 15 s: still running when the first one ends

"$rotorlab" experiment "$work/short.toml" --out "$work/short" -q --no-plots > "$work/short.log" 2>&1 &
short_pid=$!
# The second one starts once the first one's daemon runs on its RouDi, so that it registers there
# before the first one ends.
for _ in $(seq 300); do grep -q "cycle 1:" "$work/short/daemon.log" 2> /dev/null && break; sleep 0.05; done
grep -q "cycle 1:" "$work/short/daemon.log" || { cat "$work/short.log"; fail "the first experiment's daemon did not start"; }
pgrep -x iox-roudi > /dev/null || fail "the first experiment started no iox-roudi"
"$rotorlab" experiment "$work/long.toml" --out "$work/long" -q --no-plots > "$work/long.log" 2>&1 &
long_pid=$!
set +e
wait $long_pid
long_rc=$?
long_end=$(date +%s.%N)
wait $short_pid
short_rc=$?
short_end=$(date +%s.%N)
set -e
[ $short_rc -eq 0 ] || { cat "$work/short.log"; fail "the first experiment: exit $short_rc"; }
[ $long_rc -eq 0 ] || { cat "$work/long.log"; fail "the second experiment, on the first one's RouDi: exit $long_rc"; }
for run in short:300 long:900; do
  name=${run%%:*}
  rows=$(($(wc -l < "$work/$name/data.csv") - 1))
  lost=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["lost_samples"])' "$work/$name/metrics.json")
  [ "$rows" -eq $((${run##*:} * 200 + 1)) ] && [ "$lost" -eq 0 ] || fail "$name: $rows cycles recorded, $lost lost"
done
python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) >= float(sys.argv[2]) else 1)" "$short_end" "$long_end" \
  || fail "the first experiment ended before the second, which used its RouDi"
sleep 0.2
if pgrep -x iox-roudi > /dev/null; then fail "an iox-roudi was left running"; fi
echo "PASS: two experiments shared one RouDi; both complete, the one that started it stopped it last"
