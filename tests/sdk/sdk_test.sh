#!/usr/bin/env bash
# ctest `sdk` (issue 19, docs/sdk.md): the controller SDK as a lab user meets it, from a staged
# install (`cmake --install --component dev`), never the build tree:
#   1. every installed header compiles alone against the stage and Eigen (the C header as C too),
#      and pkg-config reports the project's version;
#   2. `rotorlab controller new` for each language and plant builds against the stage unchanged,
#      its own unit test passes, and `rotorlab controller check` passes it on the plant's
#      deployment (--json, the fields scripts rely on);
#   3. deliberately bad plugins written against the installed C header alone are each refused
#      with the right failure kind, and the same source without a defect passes;
#   4. the same bad plugins swapped into a running rig are each refused by the daemon's preflight
#      with that kind, and the scaffold passes it and drives the rig, which never faulted.
# Usage: sdk_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
for tool in cmake cc c++ pkg-config python3; do command -v "$tool" > /dev/null || { echo "skipped: $tool is not installed"; exit 77; }; done
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d /tmp/rotorlab-sdk-XXXXXX)
trap 'rm -rf "$work"' EXIT
stage=$work/stage
rotorlab=$build/bin/rotorlab
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$stage" --component dev > "$work/install.log"
version=$(sed -n 's/^project(rotorlab VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")

# 1. Self-contained headers: each alone, with only the stage and Eigen on the include path.
count=0
while IFS= read -r header; do
  rel=${header#"$stage/include/"}
  printf '#include <%s>\nint main() { return 0; }\n' "$rel" > "$work/one.cpp"
  c++ -std=c++20 -fsyntax-only -Wall -Wextra -Werror -I "$stage/include" -isystem /usr/include/eigen3 "$work/one.cpp" 2> "$work/one.err" || { cat "$work/one.err"; fail "$rel does not compile alone"; }
  count=$((count + 1))
done < <(find "$stage/include" -type f \( -name '*.hpp' -o -name '*.h' \) | sort)
printf '#include <rotorlab/plugin_api.h>\nint main(void) { return 0; }\n' > "$work/one.c"
cc -std=c11 -fsyntax-only -Wall -Wextra -Werror $(PKG_CONFIG_PATH=$stage/lib/pkgconfig pkg-config --cflags rotorlab-plugin) "$work/one.c" || fail "plugin_api.h is not C"
pc_version=$(PKG_CONFIG_PATH=$stage/lib/pkgconfig pkg-config --modversion rotorlab-plugin)
[ "$pc_version" = "$version" ] || fail "rotorlab-plugin.pc says $pc_version, the project is $version"
# No installed header may name a header the SDK does not install.
if grep -rhoE '#include [<"]rotorlab/[^>"]+' "$stage/include" | sed -E 's/#include [<"]//' | sort -u | while read -r inc; do [ -f "$stage/include/$inc" ] || echo "$inc"; done | grep .; then
  fail "installed headers include headers the SDK does not install"
fi
echo "headers: $count installed, each compiles alone; rotorlab-plugin.pc $pc_version"

# The check's verdict from its --json: passed, and the failure kinds.
verdict() {
  python3 - "$1" << 'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for key in ("passed", "failures", "update_time_us", "closed_loop", "step", "rt_path", "plugin"):
    assert key in r, f"--json has no {key}"
for key in ("p50", "p99", "max"):
    assert key in r["update_time_us"], f"update_time_us has no {key}"
assert "spectral_radius" in r["closed_loop"] and "margins" in r["closed_loop"]
print(("passed" if r["passed"] else "failed") + " " + ",".join(sorted({f["kind"] for f in r["failures"]})))
PY
}

# 2. The scaffold, every language and plant, against the stage alone.
for spec in "cpp trms trms-sim" "c trms trms-sim" "cpp ce150 ce150-lmn" "c ce150 ce150-lmn" "cpp quadrotor quad-pid" "c quadrotor quad-pid"; do
  set -- $spec
  name=my_${2}_$1
  "$rotorlab" controller new "$name" --dir "$work/projects" --lang "$1" --plant "$2" > /dev/null
  project=$work/projects/$name
  for f in CMakeLists.txt README.md deployment-snippet.toml; do [ -f "$project/$f" ] || fail "$name: no $f"; done
  cmake -S "$project" -B "$project/build" -DCMAKE_PREFIX_PATH="$stage" > "$work/$name.cmake.log" 2>&1 || { tail -30 "$work/$name.cmake.log"; fail "$name: cmake"; }
  cmake --build "$project/build" > "$work/$name.build.log" 2>&1 || { tail -30 "$work/$name.build.log"; fail "$name: build"; }
  ctest --test-dir "$project/build" --output-on-failure > "$work/$name.test.log" 2>&1 || { cat "$work/$name.test.log"; fail "$name: its unit test"; }
  lib=$project/build/librotorlab_$name.so
  [ -f "$lib" ] || fail "$name: no $lib"
  if ! "$rotorlab" controller check "$lib" --config "$src/config/$3.toml" --csv "$work/$name.csv" --json > "$work/$name.json"; then
    cat "$work/$name.json"
    fail "$name: controller check refused the scaffold"
  fi
  echo "scaffold $name: built against the stage, its test passed, controller check: $(verdict "$work/$name.json")"
done
# The check's --csv is what `rotorlab plot` draws.
"$rotorlab" plot "$work/my_trms_cpp.csv" --out "$work/plot" > /dev/null || fail "rotorlab plot of the check's CSV"
for png in outputs.png inputs.png; do [ -s "$work/plot/$png" ] || fail "no $png from the check's CSV"; done
head -1 "$work/my_trms_cpp.csv" | grep -qx 't_s,y_az,y_el,r_az,r_el,u_main,u_tail' || fail "the check's CSV header: $(head -1 "$work/my_trms_cpp.csv")"
echo "the check's CSV: $(($(wc -l < "$work/my_trms_cpp.csv") - 1)) rows, plotted by rotorlab plot"
# Hot-swapped into a running rig: the whole stack in lockstep (`rotorlab experiment`), `pid` first,
# the scaffold from 8 s, found on the deployment's [plugins] dirs (the shipped plugins stay where
# they are).
mkdir -p "$work/userplugins"
cp "$work/projects/my_trms_cpp/build/librotorlab_my_trms_cpp.so" "$work/userplugins/"
{ cat "$src/config/trms-sim.toml"; printf '\n[plugins]\ndirs = ["%s"]\n\n' "$work/userplugins"; cat "$work/projects/my_trms_cpp/deployment-snippet.toml"; } > "$work/rig.toml"
cat > "$work/swap.toml" << TOML
[experiment]
title = "the scaffold hot-swapped in"
config = "$work/rig.toml"
controller = "pid"
duration_s = 20.0
seed = 3

[[reference]]
t = 0.0
value = [0.2, 0.3]

[[swap]]
t = 8.0
controller = "my_trms_cpp"
TOML
"$rotorlab" experiment "$work/swap.toml" --out "$work/swap" -q --no-plots > "$work/swap.log" 2>&1 || { cat "$work/swap.log"; fail "the experiment with the swap"; }
python3 - "$work/swap" << 'PY' || fail "the swap to the scaffold"
import csv, json, sys
m = json.load(open(sys.argv[1] + "/metrics.json"))
changes = m["controllers"]
swaps = [c for c in changes if c["controller"] == "my_trms_cpp"]
assert swaps, f"no swap to my_trms_cpp in {changes}"
assert changes[-1]["controller"] == "my_trms_cpp" and len(swaps) == 1, f"not kept (a rollback?): {changes}"
rows = list(csv.DictReader(open(sys.argv[1] + "/data.csv")))
assert rows[-1]["controller"] == "my_trms_cpp", rows[-1]["controller"]
after = [r for r in rows if float(r["t_s"]) >= 8.0]
az = max(abs(float(r["y_true_az"]) - 0.2) for r in after[-1000:])
el = max(abs(float(r["y_true_el"]) - 0.3) for r in after[-1000:])
assert az < 0.02 and el < 0.02, f"not holding the reference in the last second: |e_az| {az:.4f}, |e_el| {el:.4f}"
print(f"hot swap: pid -> my_trms_cpp at {swaps[0].get('t_s')} s, the last second within {max(az, el):.4f} rad of the reference")
PY

# The scaffold refuses to overwrite, and a bad name.
if "$rotorlab" controller new my_trms_cpp --dir "$work/projects" > /dev/null 2>&1; then fail "controller new overwrote a project"; fi
if "$rotorlab" controller new Bad-Name --dir "$work/projects" > /dev/null 2>&1; then fail "controller new took the name Bad-Name"; fi

# 3. Bad plugins, against the installed C header alone.
cflags=$(PKG_CONFIG_PATH=$stage/lib/pkgconfig pkg-config --cflags rotorlab-plugin)
for case in GOOD: ALLOC:allocation LOCK:lock SLEEP:time NAN_OUT:non_finite SEGV:crash HANG:hang POSITIVE:unstable ABI:abi; do
  defect=${case%%:*}
  want=${case#*:}
  lib=$work/bad/librotorlab_bad_$defect.so
  mkdir -p "$work/bad"
  # shellcheck disable=SC2086
  cc -std=c11 -O2 -fPIC -shared -Wall -Wextra -Werror -DDEFECT="$defect" $cflags -o "$lib" "$src/tests/sdk/bad_plugin.c" -lm -lpthread
  set +e
  # 2 s: every defect shows within it (the late ones start at 1 s), and SLEEP sleeps 2 ms per update.
  "$rotorlab" controller check "$lib" --config "$src/config/trms-sim.toml" --seconds 2 --json > "$work/bad_$defect.json"
  rc=$?
  set -e
  got=$(verdict "$work/bad_$defect.json")
  if [ -z "$want" ]; then
    [ "$rc" = 0 ] && [ "$got" = "passed " ] || fail "the defect-free plugin was refused: $got (exit $rc)"
  else
    [ "$rc" = 1 ] || fail "$defect: exit $rc, expected 1"
    grep -qw -- "$want" <<< "${got#failed }" || fail "$defect: refused with '$got', expected kind $want"
  fi
  echo "bad plugin $defect: exit $rc, $got"
done
# The shipped quadrotor PID, by the deployment's controllers: the shipped gains pass, the thesis'
# (whose yaw loop limit-cycles with the 30 ms motor lag: laws/quad_pid/tests) are found unstable.
quad_plugin=$build/lib/rotorlab/plugins/librotorlab_quad_pid.so
"$rotorlab" controller check "$quad_plugin" --config "$src/config/quad-pid.toml" --controller pid --json > "$work/quad_pid.json" || fail "quad_pid as pid refused: $(verdict "$work/quad_pid.json")"
set +e
"$rotorlab" controller check "$quad_plugin" --config "$src/config/quad-pid.toml" --controller pid_thesis --json > "$work/quad_thesis.json"
rc=$?
set -e
got=$(verdict "$work/quad_thesis.json")
[ "$rc" = 1 ] && grep -qw unstable <<< "${got#failed }" || fail "the thesis' quadrotor gains: exit $rc, $got (expected unstable)"
echo "quad_pid: the shipped gains pass; the thesis' gains: $got"

# 4. The daemon's preflight ([swap] preflight, on by default): a running rig (rotorlabd and
# rotorlab-sim, timer mode) with the bad plugins and the scaffold in its [plugins] dirs. Each bad
# one is refused by a swap with its failure kind in the reply, before the daemon loads it; the
# scaffold passes and drives the rig; the rig never faulted (an envelope or rate breach latches
# one) and the daemon never rolled back.
user=$work/user-plugins
mkdir -p "$user"
rig=it-sdk-$$
config=$work/rig.toml
sed -e "s/^name = \"trms\"/name = \"$rig\"/" -e 's/^domain = 0/domain = 57/' "$src/config/trms-sim.toml" > "$config"
printf '\n[plugins]\ndirs = ["%s"]\n[swap]\npreflight_s = 2\n' "$user" >> "$config"
cp "$work/projects/my_trms_cpp/build/librotorlab_my_trms_cpp.so" "$user/"
printf '[controllers.my_trms_cpp]\nplugin = "my_trms_cpp"\n' >> "$config"
daemon_cases="ALLOC:allocation LOCK:lock SLEEP:time NAN_OUT:non_finite SEGV:crash HANG:hang POSITIVE:unstable ABI:abi"
for case in $daemon_cases; do
  defect=${case%%:*}
  lower=$(tr '[:upper:]' '[:lower:]' <<< "$defect")
  cp "$work/bad/librotorlab_bad_$defect.so" "$user/librotorlab_bad_$lower.so"
  printf '[controllers.bad_%s]\nplugin = "bad_%s"\n' "$lower" "$lower" >> "$config"
done
"$build/bin/rotorlabd" --config "$config" > "$work/daemon.out" 2> "$work/daemon.err" &
daemon_pid=$!
"$build/bin/rotorlab-sim" --config "$config" > "$work/sim.out" 2> "$work/sim.err" &
sim_pid=$!
trap 'kill $sim_pid $daemon_pid 2> /dev/null; wait $sim_pid $daemon_pid 2> /dev/null; rm -rf "$work"' EXIT
field() { python3 -c "import json, sys; d = json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$@"; }
for _ in $(seq 150); do
  "$rotorlab" status -c "$config" --json --timeout 2 > "$work/status.json" 2> /dev/null && [ "$(field "$work/status.json" 'd["safety"]')" = ok ] && break
  sleep 0.2
done
[ "$(field "$work/status.json" 'd["safety"]')" = ok ] || { cat "$work/daemon.err"; fail "the rig did not become ready"; }
for case in $daemon_cases; do
  defect=${case%%:*}
  want=${case#*:}
  lower=$(tr '[:upper:]' '[:lower:]' <<< "$defect")
  set +e
  "$rotorlab" swap "bad_$lower" -c "$config" --json > "$work/swap_$lower.json"
  rc=$?
  set -e
  [ "$rc" = 4 ] || { cat "$work/swap_$lower.json"; fail "daemon: the swap to bad_$lower answered exit $rc, expected 4 (refused)"; }
  message=$(field "$work/swap_$lower.json" 'd["message"]')
  grep -q "refused by its preflight" <<< "$message" || fail "daemon: bad_$lower refused, but not by its preflight: $message"
  grep -q "$want: " <<< "$message" || fail "daemon: bad_$lower refused without the kind $want: $message"
  ms=$(field "$work/swap_$lower.json" 'd["data"]["preflight"]["ms"]')
  echo "daemon preflight bad_$lower: refused in $(printf '%.0f' "$ms") ms, ${message#*: }"
done
"$rotorlab" swap my_trms_cpp -c "$config" --json > "$work/swap_good.json" || { cat "$work/swap_good.json"; fail "daemon: the scaffold was refused"; }
[ "$(field "$work/swap_good.json" 'd["data"]["preflight"]["passed"]')" = True ] || fail "daemon: the scaffold's reply has no passed preflight: $(cat "$work/swap_good.json")"
[ "$(field "$work/swap_good.json" 'd["data"]["preflight"]["from"]')" = rig ] || fail "daemon: the preflight did not start from the rig's state"
sleep 2
"$rotorlab" status -c "$config" --json > "$work/status.json"
summary=$(field "$work/status.json" '(d["controller"], d["safety"], d["faults"], d["rollbacks"], d["swaps"])')
[ "$summary" = "('my_trms_cpp', 'ok', 0, 0, 1)" ] || { cat "$work/daemon.err"; fail "daemon: after the swaps (controller, safety, faults, rollbacks, swaps) = $summary"; }
kill -0 "$daemon_pid" || fail "the daemon died"
echo "daemon preflight: the scaffold passed in $(printf '%.0f' "$(field "$work/swap_good.json" 'd["data"]["preflight"]["ms"]')") ms and drives the rig; no fault, no rollback: $summary"
echo "PASSED"
