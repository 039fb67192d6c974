#!/usr/bin/env bash
# The thesis' identification of its rotors on a simulated thrust stand (issue 22 item 3,
# docs/identification.md "The thesis' identification"):
#   1. experiments/thrust_stand.py --check: b and d by the thesis' least squares and by
#      `rotorlab identify` against Table 6.1, 20 stand runs under hidden truths (coverage, errors),
#      and the quadrotor's climb on the identified rotors as good as on Table 6.1's, on the
#      stand's first guesses worse;
#   2. the identified table, included by the flight deployment, is the plant's and the PID's;
#   3. what the stand cannot estimate is refused by name.
# Usage: thrust_stand_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-stand.XXXXXX)
trap 'rm -rf "$work"' EXIT
source "$src/tests/support/fail.sh"

python3 "$src/experiments/thrust_stand.py" --build "$build" --out "$work/stand" --seeds 20 --check --plot "$work/stand.png" \
  > "$work/stand.out" || { cat "$work/stand.out"; fail "the thrust stand study's criteria"; }
grep -v '^{' "$work/stand.out"
[ "$(head -c 4 "$work/stand.png" | tail -c 3)" = "PNG" ] || fail "no plot of the plateaus and the fits"

# The identified rotors, included by the flight deployment: the plant and the PID are built with them.
rotors=$work/stand/rotors.toml
grep -q '^\[quadrotor.nominal\]' "$rotors" || fail "identify --out wrote no [quadrotor.nominal]"
b=$(sed -n 's/^b = \([0-9.e+-]*\).*/\1/p' "$rotors")
[ -n "$b" ] || fail "no b in $rotors"
{ echo 'include = ["'"$rotors"'"]'; cat "$src/config/quad-pid.toml"; } > "$work/quad.toml"
plant_b=$("$rotorlab" plant info quadrotor --config "$work/quad.toml" --json | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["parameters"]["b"]["value"]))')
pid_b=$("$rotorlab" design "$work/quad.toml" --controller pid --json | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["vehicle"]["b"]))')
same() { python3 -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(0 if abs(a - b) <= 1e-9 * abs(b) else 1)" "$1" "$2"; }
same "$plant_b" "$b" || fail "the included b ($b) is not the plant's ($plant_b)"
same "$pid_b" "$b" || fail "the included b ($b) is not the PID's mixing ($pid_b)"
echo "PASS: the identified b = $b reaches the flight plant and the PID's mixing through include"

# What the stand cannot estimate: exit 2, named.
data=$work/stand/stand/run/data.csv
source "$src/tests/support/expect_refusal.sh"
expect_refusal "a parameter the stand's equations do not use" "'Ix' is a parameter of quadrotor, but the equations of the quadrotor thrust stand" "$rotorlab" identify \
  "$data" --config "$src/config/quad-stand.toml" --params b,Ix -q
expect_refusal "a stand's recording for the flight model" "no column u_w1 .*is it a recording of this deployment's plant" "$rotorlab" identify "$data" \
  --config "$src/config/quad-pid.toml" --params b -q
echo "PASS: the thesis' identification holds against Table 6.1 and hidden truths; the identified rotors fly; refusals by name"
