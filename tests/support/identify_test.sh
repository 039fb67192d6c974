#!/usr/bin/env bash
# System identification end to end (issue 22, docs/identification.md):
#   1. the study against a hidden truth, shortened (experiments/ident_study.py --check: 20 seeds of
#      30 s of PRBS; coverage of the 95 % intervals, estimates within 3 %, the LQG designed on the
#      identified model as good as the truth's, the nominal one worse);
#   2. the identified table included by a deployment is what the plant is built with;
#   3. bad input refused with exit 2 and a message that names it.
# Usage: identify_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-identify.XXXXXX)
trap 'rm -rf "$work"' EXIT
source "$src/tests/support/fail.sh"

python3 "$src/experiments/ident_study.py" --build "$build" --out "$work/study" --seeds 20 --excite-s 30 --check --plot "$work/study.png" \
  > "$work/study.out" || { cat "$work/study.out"; fail "the identification study's criteria"; }
grep -v '^{' "$work/study.out"
[ "$(head -c 4 "$work/study.png" | tail -c 3)" = "PNG" ] || fail "no plot of the estimates"

# The first run's table, included by a deployment: the plant is built with it.
identified=$work/study/identified.toml
grep -q '^\[trms.nominal\]' "$identified" || fail "identify --out wrote no [trms.nominal]"
k_v=$(sed -n 's/^k_v = \([0-9.e+-]*\).*/\1/p' "$identified")
{ echo 'include = ["'"$identified"'"]'; cat "$src/config/trms-sim.toml"; } > "$work/rig.toml"
shown=$("$rotorlab" plant info trms --config "$work/rig.toml" --json | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["parameters"]["k_v"]["value"]))')
python3 -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(0 if abs(a - b) <= 1e-9 * abs(b) else 1)" "$shown" "$k_v" \
  || fail "the included k_v ($k_v) is not the plant's ($shown)"
echo "PASS: the identified k_v = $k_v reaches the plant through include"

# Bad input: exit 2, named.
data=$work/study/seed001/run/data.csv
source "$src/tests/support/expect_refusal.sh"
expect_refusal "an unknown parameter" "has no parameter 'k_q'" "$rotorlab" identify "$data" --config "$src/config/trms-sim.toml" --params k_q -q
expect_refusal "a plant without a model" "has no model for estimation yet" "$rotorlab" identify "$data" --config "$src/config/ce150-lmn.toml" --params I -q
awk 'NR != 500' "$data" > "$work/gap.csv"
expect_refusal "a lost sample" "row 500 is" "$rotorlab" identify "$work/gap.csv" --config "$src/config/trms-sim.toml" --params k_v -q
expect_refusal "a missing file" "cannot read" "$rotorlab" identify "$work/none.csv" --config "$src/config/trms-sim.toml" --params k_v -q
expect_refusal "bad bounds" "scale-bounds" "$rotorlab" identify "$data" --config "$src/config/trms-sim.toml" --params k_v --scale-bounds 2,3 -q
echo "PASS: the study's criteria hold, the table is included, bad input is refused by name"
