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
  rt-tests stress-ng util-linux
  octave octave-control
  gnuplot-nox
  iproute2 tshark
)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
