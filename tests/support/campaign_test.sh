#!/usr/bin/env bash
# Campaigns (issue 23, docs/campaigns.md), small: `rotorlab campaign` on the TRMS LQG's step
#   1. 12 drawn runs, 2 workers: runs.csv has a row per run, summary.json the documented shape, and
#      its percentiles are runs.csv's (recomputed here);
#   2. the same spec with 1 worker, and again: runs.csv and summary.json byte-identical (a run is a
#      function of (seed, index), not of the scheduling), and one run redone alone from its
#      scenario.toml gives its data.csv again;
#   3. the stack engine on 3 runs: the same rows as in process;
#   4. a grid whose slower-motor points do not settle in time and whose noisy points trip a fault:
#      those, and only those, counted failed, each with its reason;
#   5. bad specs refused with exit 2, named.
# Usage: campaign_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$(cd "$2" && pwd)
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-campaign.XXXXXX)
trap 'rm -rf "$work"' EXIT
source "$src/tests/support/fail.sh"
source "$src/tests/support/expect_refusal.sh"

spec() {  # spec FILE RUNS [EXTRA]: the repository's lqg_robust campaign with RUNS runs
  sed -e "s|^scenario = .*|scenario = \"$src/experiments/campaigns/lqg_step.toml\"|" -e "s/^runs = .*/runs = $2/" \
    "$src/experiments/campaigns/lqg_robust.toml" > "$1"
  [ -z "${3:-}" ] || printf '%s\n' "$3" >> "$1"
}

spec "$work/drawn.toml" 12
"$rotorlab" campaign "$work/drawn.toml" --out "$work/a" --workers 2 2> "$work/a.err" || { cat "$work/a.err"; fail "the campaign"; }
grep -q "12/12 runs" "$work/a.err" || { cat "$work/a.err"; fail "no progress to 12/12"; }
[ "$(head -c 4 "$work/a/boxplots.png" | tail -c 3)" = PNG ] || fail "no box plots"
[ "$(head -c 4 "$work/a/vary_plant.T_mr.png" | tail -c 3)" = PNG ] || fail "no plot against a varied factor"
python3 - "$work/a" << 'PY' || fail "summary.json is not runs.csv's"
import csv, json, math, statistics, sys
d = sys.argv[1]
s = json.load(open(f"{d}/summary.json"))
rows = list(csv.DictReader(open(f"{d}/runs.csv")))
assert s["runs"] == 12 and len(rows) == 12, (s["runs"], len(rows))
assert [int(r["index"]) for r in rows] == list(range(12))
assert s["failed"] == sum(int(r["failed"]) for r in rows)
def q(v, p):
    v = sorted(v); h = p * (len(v) - 1); lo = math.floor(h); hi = min(lo + 1, len(v) - 1)
    return v[lo] + (h - lo) * (v[hi] - v[lo])
for axis in ("az", "el"):
    for metric in ("iae", "overshoot", "settling_s", "rise_s", "sse", "ise", "effort", "peak_u"):
        v = [float(r[f"{axis}.{metric}"]) for r in rows]
        got = s["metrics"][axis][metric]
        assert set(got) == {"p5", "p50", "p95", "mean", "sd"}, got
        want = {"p5": q(v, 0.05), "p50": q(v, 0.5), "p95": q(v, 0.95), "mean": statistics.fmean(v), "sd": statistics.stdev(v)}
        for k in want:
            assert math.isclose(got[k], want[k], rel_tol=1e-9, abs_tol=1e-12), (axis, metric, k, got[k], want[k])
# The draws differ between runs and stay in their ranges.
kv = [float(r["plant.k_v"]) for r in rows]
assert len(set(kv)) == 12 and all(0.8 <= x < 1.2 for x in kv), kv
print(f"12 runs: {s['failed']} failed; az IAE p50 {s['metrics']['az']['iae']['p50']:.4f}, el overshoot p95 {s['metrics']['el']['overshoot']['p95']:.4f}")
PY

"$rotorlab" campaign "$work/drawn.toml" --out "$work/b" --workers 1 --no-plots -q || fail "the campaign with 1 worker"
cmp "$work/a/runs.csv" "$work/b/runs.csv" || fail "runs.csv differs between 2 workers and 1"
cmp "$work/a/summary.json" "$work/b/summary.json" || fail "summary.json differs between 2 workers and 1"
"$rotorlab" experiment "$work/a/runs/00007/scenario.toml" --out "$work/again" --engine inproc --no-plots -q || fail "run 7 alone"
cmp "$work/a/runs/00007/data.csv" "$work/again/data.csv" || fail "run 7 redone from its scenario.toml differs"
echo "PASS: the same runs.csv and summary.json with 1 and 2 workers; run 7 redone alone is the same"

spec "$work/three.toml" 3
"$rotorlab" campaign "$work/three.toml" --out "$work/inproc3" --no-plots -q || fail "3 runs in process"
"$rotorlab" campaign "$work/three.toml" --out "$work/stack3" --engine stack --no-plots -q || fail "3 runs on the stack"
cmp "$work/inproc3/runs.csv" "$work/stack3/runs.csv" || fail "the stack engine's runs differ from the in-process ones"
echo "PASS: 3 runs on the stack engine, the same rows as in process"

cat > "$work/grid.toml" << EOF
scenario = "$src/experiments/campaigns/lqg_step.toml"
runs = 2
seed = 3
[grid."plant.T_mr"]
values = [1.0, 1.6]
[grid."noise.sigma"]
values = [1.0, 300.0]
EOF
"$rotorlab" campaign "$work/grid.toml" --out "$work/grid" --no-plots -q || fail "the grid campaign"
python3 - "$work/grid" << 'PY' || fail "the failures are not the slower-motor and noisy points"
import csv, json, sys
rows = list(csv.DictReader(open(f"{sys.argv[1]}/runs.csv")))
got = [(float(r["noise.sigma"]), float(r["plant.T_mr"]), int(r["failed"]), r["reason"]) for r in rows]
# Grid entries in name order, the last (plant.T_mr) varying fastest; 2 runs per point.
assert [g[:3] for g in got] == [(1.0, 1.0, 0), (1.0, 1.0, 0), (1.0, 1.6, 1), (1.0, 1.6, 1), (300.0, 1.0, 1), (300.0, 1.0, 1), (300.0, 1.6, 1), (300.0, 1.6, 1)], got
assert all("did not settle" in g[3] for g in got[2:4]), got
assert all(g[3].startswith("a fault latched") for g in got[4:]), got
assert json.load(open(f"{sys.argv[1]}/summary.json"))["failed"] == 6
print("grid: the nominal rig settles in both runs; T_mr x1.6:", got[2][3], "; noise x300:", got[4][3])
PY

printf 'scenario = "%s"\nruns = 2\nseed = 1\n[vary.k_v]\nuniform = [0.8, 1.2]\n' "$src/experiments/campaigns/lqg_step.toml" > "$work/bad1.toml"
expect_refusal "a name without its kind" "expected plant.NAME, noise.sigma or controller.NAME" "$rotorlab" campaign "$work/bad1.toml" --out "$work/bad1" -q
printf 'scenario = "%s"\nruns = 2\nseed = 1\n[vary."plant.nonesuch"]\nuniform = [0.8, 1.2]\n' "$src/experiments/campaigns/lqg_step.toml" > "$work/bad2.toml"
expect_refusal "a parameter the plant does not have" "nonesuch" "$rotorlab" campaign "$work/bad2.toml" --out "$work/bad2" -q
expect_refusal "a missing spec" "cannot open" "$rotorlab" campaign "$work/none.toml" --out "$work/bad3" -q
echo "PASS: campaigns"
