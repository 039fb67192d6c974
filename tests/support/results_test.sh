#!/usr/bin/env bash
# Results that stay true (issue 21, docs/results.md "How the figures are kept"): the CI subset of
# `make results`, and the proof that the comparison can fail.
#   1. every scenario has an expectation, every figure a value, a tolerance and a reason (audit),
#      a scenario's fitted number is what its fit gives (experiments/ta_tail_kc.py), and every
#      marked number of docs/results.md is its expectation's (results.py doc --check);
#   2. the short scenarios rerun on the whole stack, two at a time, and every figure is within its
#      tolerance;
#   3. one figure of a copy of an expectation moved by twice its tolerance: the check exits 1 and
#      names that figure and no other.
# Usage: results_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
results=$src/experiments/results.py
work=$(mktemp -d /tmp/rotorlab-results.XXXXXX)
trap 'rm -rf "$work"' EXIT
source "$src/tests/support/fail.sh"

python3 "$results" audit || fail "the expectations are incomplete"
python3 "$results" doc --check || fail "docs/results.md says what the expectations do not (experiments/results.py doc rewrites it)"
# A scenario's number that comes from a fit: the fit reruns and must give it.
python3 "$src/experiments/ta_tail_kc.py" --build "$build" --check "$src/experiments/fig3_1_lqg_ta_kc.toml" || fail "fig3_1_lqg_ta_kc's k_c is not ta_tail_kc.py's fit"

subset=fig3_1_lqg,fig3_1_lqg_ta,fig3_1_lqg_literal,fig5_3_t1,fig5_3_it2,fig6_5_quad,fig6_7_quad,calm_trms_pid,calm_trms_pid_pre18,calm_quad_pid,fig4_7_lmn,design_ce150_lmn
# Two at a time: two lockstep stacks on one DDS domain, each daemon holding its State until its own
# recorder has matched (a run that loses a cycle fails).
python3 "$results" check --build "$build" --out "$work/runs" --only "$subset" --jobs 2 > "$work/check.out" || { cat "$work/check.out"; fail "figures out of tolerance"; }
cat "$work/check.out"
grep -q "0 figures out of tolerance" "$work/check.out" || fail "no summary line"

# The comparison can fail: the same runs against an expectation with one figure moved.
mkdir "$work/expected"
python3 - "$src/experiments/expected/fig3_1_lqg.json" "$work/expected/fig3_1_lqg.json" << 'PY'
import json, sys
e = json.load(open(sys.argv[1]))
f = e["figures"]["axes.el.settling_s"]
f["value"] += 2 * f["tolerance"] + 1e-6
json.dump(e, open(sys.argv[2], "w"))
PY
if python3 "$results" check --build "$build" --out "$work/runs-moved" --only fig3_1_lqg --expected "$work/expected" > "$work/moved.out"; then
  cat "$work/moved.out"; fail "a figure moved by twice its tolerance passed"
fi
grep -q "1 figures out of tolerance" "$work/moved.out" || { cat "$work/moved.out"; fail "expected exactly one figure out of tolerance"; }
grep -q "fig3_1_lqg axes.el.settling_s" "$work/moved.out" || { cat "$work/moved.out"; fail "the moved figure is not named"; }
echo "PASS: the CI subset within tolerance; a moved figure is caught and named"
