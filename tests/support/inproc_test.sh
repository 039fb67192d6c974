#!/usr/bin/env bash
# The in-process engine (issue 23, docs/experiments.md "Engines"): for a scenario of every shipped
# controller plugin, `rotorlab experiment --engine inproc` writes a data.csv (and a simulator log,
# sim.csv) byte-identical to the full stack's; a shipped plugin that no scenario here runs fails
# the test, so that a new plugin cannot go unproven.
# Usage: inproc_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-inproc.XXXXXX)
trap 'rm -rf "$work"' EXIT
source "$src/tests/support/fail.sh"

# One scenario per plugin, with a schedule (fig3_1_lqg swaps nothing but steps the reference),
# excitation (ident_trms_prbs), sensor noise and a sonar held at 15 Hz (calm_quad_pid).
scenarios="calm_flc_it2 calm_flc_t1 fig3_1_lqg calm_pid_c calm_quad_pid calm_trms_pid fig2_11_trms_open_loop calm_lmn_hinf ident_trms_prbs"
for name in $scenarios; do
  mkdir -p "$work/$name"
  for engine in stack inproc; do
    start=$(date +%s.%N)
    "$rotorlab" experiment "$src/experiments/$name.toml" --out "$work/$name/$engine" --engine "$engine" --no-plots -q \
      > "$work/$name/$engine.out" 2>&1 || { cat "$work/$name/$engine.out"; fail "$name on the $engine engine"; }
    echo "$name $engine $(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$start" "$(date +%s.%N)") s"
  done
  cmp "$work/$name/stack/data.csv" "$work/$name/inproc/data.csv" || fail "$name: data.csv differs between the engines"
  cmp "$work/$name/stack/sim.csv" "$work/$name/inproc/sim.csv" || fail "$name: the simulator's log differs between the engines"
  [ "$(wc -l < "$work/$name/inproc/data.csv")" -gt 1000 ] || fail "$name: too short a data.csv to prove anything"
done

# Every shipped plugin ran: the controllers of the derived deployments against build/lib/rotorlab/plugins.
python3 - "$work" "$build/lib/rotorlab/plugins" $scenarios << 'PY' || fail "a shipped controller plugin is not covered"
import os, sys, tomllib
work, plugin_dir, names = sys.argv[1], sys.argv[2], sys.argv[3:]
shipped = {f[len("librotorlab_"):-3] for f in os.listdir(plugin_dir) if f.startswith("librotorlab_") and f.endswith(".so")}
ran = set()
for name in names:
    with open(os.path.join(work, name, "inproc", "deployment.toml"), "rb") as f:
        d = tomllib.load(f)
    ran.add(d["controllers"][d["rig"]["controller"]]["plugin"])
missing = sorted(shipped - ran)
print(f"plugins run on both engines: {', '.join(sorted(ran))}")
if missing:
    print("not run: " + ", ".join(missing))
    sys.exit(1)
PY
echo "PASS: data.csv and sim.csv byte-identical on both engines for $(wc -w <<< "$scenarios") scenarios"
