#!/usr/bin/env bash
# ctest: build the Debian package with CPack and check it: the files in their FHS places, the
# dependencies, the maintainer scripts and conffiles, units with /usr paths; then the packaged
# rotorlabd, run from the extracted tree, checks the packaged example deployment with the packaged
# (stripped) plugins. Installing it and starting the units needs a Debian 12 booted with systemd,
# which the CI machine is not (docs/service.md). Usage: package_deb.sh BUILD_DIR
set -euo pipefail
# Without its tool the test skips (exit 77: ctest reports it skipped, and CI fails on it).
for tool in dpkg-deb cpack; do command -v "$tool" > /dev/null || { echo "skipped: $tool is not installed (scripts/install-deps.sh installs it)"; exit 77; }; done
build=$1
out=$(mktemp -d /tmp/rotorlab-deb-XXXXXX)
trap 'rm -rf "$out"' EXIT
(cd "$build" && cpack -G DEB -B "$out" > "$out/cpack.log") || { cat "$out/cpack.log"; exit 1; }
deb=$(ls "$out"/rotorlab_*.deb)
echo "package: $(basename "$deb"), $(du -h "$deb" | cut -f1)"
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/rotorlabd ./usr/bin/rotorlab-sim ./usr/bin/rotorlab ./usr/lib/rotorlab/plugins/librotorlab_lmn_hinf.so \
         ./usr/lib/systemd/system/rotorlabd@.service ./usr/lib/systemd/system/iox-roudi.service ./usr/lib/sysusers.d/rotorlab.conf \
         ./etc/rotorlab/trms-sim.toml ./usr/share/doc/rotorlab/service.md; do
  grep -qx "$f" <<< "$contents" || { echo "missing $f"; exit 1; }
done
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
for d in iceoryx systemd libslicot0 libddsc0debian libtomlplusplus3; do grep -q "$d" <<< "$depends" || { echo "no dependency on $d"; exit 1; }; done
dpkg-deb -e "$deb" "$out/control"
for f in postinst prerm postrm conffiles; do test -f "$out/control/$f" || { echo "no $f"; exit 1; }; done
grep -qx /etc/rotorlab/trms-sim.toml "$out/control/conffiles"
dpkg-deb -x "$deb" "$out/root"
grep -q '^ExecStart=/usr/bin/rotorlabd --config /etc/rotorlab/%i.toml$' "$out/root/usr/lib/systemd/system/rotorlabd@.service"
"$out/root/usr/bin/rotorlabd" --check-config "$out/root/etc/rotorlab/ce150-lmn.toml"

# The controller SDK is its own package, rotorlab-dev (issue 19); the runtime package has none of it.
dev=$(ls "$out"/rotorlab-dev_*.deb)
echo "package: $(basename "$dev"), $(du -h "$dev" | cut -f1)"
dev_contents=$(dpkg-deb -c "$dev" | awk '{print $6}')
for f in ./usr/include/rotorlab/plugin_api.h ./usr/include/rotorlab/plugin.hpp ./usr/include/rotorlab/control/riccati.hpp \
         ./usr/lib/librotorlab_control.a ./usr/lib/cmake/rotorlab/rotorlabConfig.cmake ./usr/lib/cmake/rotorlab/rotorlabController.cmake \
         ./usr/lib/pkgconfig/rotorlab-plugin.pc; do
  grep -qx "$f" <<< "$dev_contents" || { echo "rotorlab-dev: missing $f"; exit 1; }
done
dev_depends=$(dpkg-deb -f "$dev" Depends)
echo "rotorlab-dev Depends: $dev_depends"
version=$(dpkg-deb -f "$deb" Version)
for d in "rotorlab (= $version)" libeigen3-dev libslicot-dev; do grep -qF "$d" <<< "$dev_depends" || { echo "rotorlab-dev: no dependency on $d"; exit 1; }; done
if grep -q '^\./usr/include/' <<< "$contents"; then echo "the runtime package carries SDK headers"; exit 1; fi
grep -qx ./usr/bin/rotorlab-preflight <<< "$contents" || { echo "missing ./usr/bin/rotorlab-preflight"; exit 1; }
