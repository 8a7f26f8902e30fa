#!/usr/bin/env bash
# Installs the Debian packages lockworm builds and tests with, only those that
# are missing, so `make demo` and `make test` work on a fresh Debian 12 machine.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libsuitesparse-dev
  nlohmann-json3-dev libcli11-dev libpugixml-dev
  libgtest-dev libbenchmark-dev
  verilator iverilog yosys nextpnr-ice40 fpga-icestorm python3
  pybind11-dev python3-dev python3-numpy python3-pytest
  chromium
  clang libclang-rt-14-dev
  libhdf5-dev python3-h5py
  libopenmpi-dev openmpi-bin
)
# The browser report's page is bundled with npm packages (web/), so node and
# npm are needed. A machine that already has npm (nodesource's nodejs bundles
# it) keeps its own; Debian 12 packages them separately.
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "lockworm: installing missing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "lockworm: need root to install packages (run as root, or install them: ${missing[*]})" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
