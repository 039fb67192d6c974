#!/usr/bin/env bash
# `rotorlab replay` (issue 23, docs/experiments.md "Replay"): an experiment's data.csv (the TRMS LQG
# of Fig. 3.1, in process) replayed through
#   1. the controller that ran it: every command comes back exactly (the same loop, measurements,
#      references and times: the largest difference is 0);
#   2. another controller of the deployment: the commands differ, and replay.csv and replay.png
#      have both series;
#   3. bad input refused with exit 2, named: an unknown controller, a recording at another rate
#      (every other row), a missing file.
# Usage: replay_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$(cd "$2" && pwd)
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-replay.XXXXXX)
trap 'rm -rf "$work"' EXIT
source "$src/tests/support/fail.sh"
source "$src/tests/support/expect_refusal.sh"

"$rotorlab" experiment "$src/experiments/fig3_1_lqg.toml" --out "$work/run" --engine inproc --no-plots -q || fail "the experiment"
config=$src/config/trms-lqg.toml
"$rotorlab" replay "$work/run/data.csv" -c "$config" --controller lqg --out "$work/same" --json > "$work/same.json" || fail "replay through lqg"
"$rotorlab" replay "$work/run/data.csv" -c "$config" --controller pid --out "$work/other" --json > "$work/other.json" || fail "replay through pid"
python3 - "$work" << 'PY' || fail "the replays"
import csv, json, sys
w = sys.argv[1]
same, other = json.load(open(f"{w}/same.json")), json.load(open(f"{w}/other.json"))
assert same["rows"] == 30001 and other["rows"] == 30001, (same["rows"], other["rows"])
for name, d in same["inputs"].items():
    assert d["max_abs_diff"] == 0.0 and d["rms_diff"] == 0.0, (name, d)
assert all(d["max_abs_diff"] > 0.05 for d in other["inputs"].values()), other["inputs"]
rows = list(csv.DictReader(open(f"{w}/other/replay.csv")))
assert len(rows) == 30001 and {"u_main", "u_replay_main", "u_tail", "u_replay_tail", "r_el", "y_el"} <= set(rows[0]), list(rows[0])
worst = max(abs(float(r["u_replay_main"]) - float(r["u_main"])) for r in rows)
assert abs(worst - other["inputs"]["main"]["max_abs_diff"]) < 1e-12, (worst, other["inputs"]["main"])
print(f"lqg's own commands back exactly; pid's differ by up to {other['inputs']['main']['max_abs_diff']:.3f} (main), {other['inputs']['tail']['max_abs_diff']:.3f} (tail)")
PY
[ "$(head -c 4 "$work/other/replay.png" | tail -c 3)" = PNG ] || fail "no replay.png"

expect_refusal "an unknown controller" "has no controller 'nonesuch'" "$rotorlab" replay "$work/run/data.csv" -c "$config" --controller nonesuch --out "$work/bad"
awk 'NR == 1 || NR % 2 == 0' "$work/run/data.csv" > "$work/half.csv"
expect_refusal "a recording at another rate" "a replay is a cycle per row" "$rotorlab" replay "$work/half.csv" -c "$config" --controller lqg --out "$work/bad"
expect_refusal "a missing file" "cannot read" "$rotorlab" replay "$work/none.csv" -c "$config" --controller lqg --out "$work/bad"
echo "PASS: replay"
