#!/usr/bin/env bash
# Install every build and run dependency of rotorlab from Debian 12 packages.
# Used by `make demo` and `make test` (and so by .ci/run). Idempotent; uses sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config gfortran git dpkg-dev
  libeigen3-dev libspdlog-dev libfmt-dev libtomlplusplus-dev libcli11-dev
  iceoryx libiceoryx-posh-dev libiceoryx-hoofs-dev
  cyclonedds-dev cyclonedds-tools
  libslicot-dev liblapack-dev libblas-dev
  libsystemd-dev libcomedi-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  procps python3 systemd
  rt-tests stress-ng util-linux strace
  octave octave-control
  gnuplot-nox
  iproute2 tshark openssl
  debootstrap systemd-container lintian
  libssl-dev nlohmann-json3-dev libboost-dev
  libzstd-dev liblz4-dev
  libceres-dev
  slurm-wlm munge
  clang libclang-rt-14-dev clang-19
  chromium
)

# `--bench` (make bench): also the peers the benchmarks compare with (bench/peers.sh): LinuxCNC's
# HAL in user space, 120 packages that the tests do not need.
if [ "${1:-}" = "--bench" ]; then packages+=(linuxcnc-uspace); fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm run the ground station's browser test (playwright-core driving Debian's
# chromium). A machine that already has a Node.js with npm (e.g. from NodeSource) keeps it:
# Debian's npm package would conflict with it.
if ! command -v npm >/dev/null; then missing+=(nodejs npm); fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#packages[@]} packages present"
fi

# The web tests' npm packages (playwright-core; the Foxglove and MCAP reference clients), exactly as
# locked (web/package-lock.json), never a browser download; again whenever the lockfile changed.
here=$(cd "$(dirname "$0")/.." && pwd)
if [ -f "$here/web/package-lock.json" ] && ! cmp -s "$here/web/package-lock.json" "$here/web/node_modules/.rotorlab-lock"; then
  echo "install-deps: npm ci in web/"
  (cd "$here/web" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
  cp "$here/web/package-lock.json" "$here/web/node_modules/.rotorlab-lock"
fi
