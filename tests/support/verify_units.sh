#!/usr/bin/env bash
# ctest: install the build into a scratch prefix (cmake --install --prefix), instantiate the
# template units for one deployment and run `systemd-analyze verify` on them. Fails on a non-zero
# exit and on any diagnostic (verify only warns, exit 0, about an unknown directive or value).
# Usage: verify_units.sh BUILD_DIR
set -euo pipefail
# Without its tool the test skips (exit 77: ctest reports it skipped, and CI fails on it).
for tool in systemd-analyze; do command -v "$tool" > /dev/null || { echo "skipped: $tool is not installed (scripts/install-deps.sh installs it)"; exit 77; }; done
build=$1
stage=$(mktemp -d /tmp/rotorlab-units-XXXXXX)
trap 'rm -rf "$stage"' EXIT
cmake --install "$build" --prefix "$stage/prefix" > "$stage/install.log"
units="$stage/units"
mkdir -p "$units"
cp "$stage/prefix/lib/systemd/system/"*.service "$units/"
for t in rotorlabd rotorlab-sim rotorlab-comedi; do cp "$units/$t@.service" "$units/$t@trms-sim.service"; done
test -f "$stage/prefix/etc/rotorlab/trms-sim.toml"
test -f "$stage/prefix/lib/sysusers.d/rotorlab.conf"
test -x "$stage/prefix/bin/rotorlabd"
ls "$stage/prefix/lib/rotorlab/plugins/"librotorlab_*.so > /dev/null
cd "$units"
set +e
out=$(SYSTEMD_UNIT_PATH="$units:" systemd-analyze verify --man=no iox-roudi.service rotorlabd@trms-sim.service rotorlab-sim@trms-sim.service rotorlab-comedi@trms-sim.service 2>&1)
rc=$?
set -e
echo "systemd-analyze verify: exit $rc"
[ -n "$out" ] && echo "$out"
[ "$rc" -eq 0 ] && [ -z "$out" ]
# The installed daemon checks the installed example deployment with the installed plugins.
"$stage/prefix/bin/rotorlabd" --check-config "$stage/prefix/etc/rotorlab/trms-sim.toml"
