#!/usr/bin/env bash
# Installs every Debian 12 package wetdem needs to build, test, benchmark and plot.
# Run as root (or with sudo). Safe to run again.
#   bash scripts/setup.sh            the native build
#   bash scripts/setup.sh --arm64    also the aarch64 cross build (scripts/check_arm64.sh): the
#                                    cross compiler, qemu-user and the arm64 dependencies
set -euo pipefail
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
packages=(
  build-essential g++ cmake ninja-build git
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev zlib1g-dev libzstd-dev libhwy-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  clang-format
  python3 python3-matplotlib python3-numpy python3-dev python3-pytest pybind11-dev python3-pybind11
)
if [ "${1:-}" = --arm64 ]; then
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    $SUDO dpkg --add-architecture arm64
  fi
  packages+=(g++-aarch64-linux-gnu qemu-user
    libtomlplusplus-dev:arm64 libfmt-dev:arm64 zlib1g-dev:arm64 libzstd-dev:arm64
    libhwy-dev:arm64 libgtest-dev:arm64 libgmock-dev:arm64)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "wetdem: all build dependencies are installed."
