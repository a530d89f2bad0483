#!/usr/bin/env bash
# Builds wetdem for 64-bit Arm (aarch64) on a Debian 12 x86-64 machine and runs tests under
# qemu-user: the NEON vector kernels against the portable ones, bit for bit (VectorTargets.*),
# without an Arm machine. Installs the cross compiler, qemu-user and the arm64 packages of the
# dependencies (Debian multiarch), as root or with sudo.
#   bash scripts/check_arm64.sh [BUILD_DIR] [GTEST_FILTER]
# BUILD_DIR defaults to build-arm64; GTEST_FILTER to VectorTargets.* (the whole suite, '*', takes
# some ten times its native time under emulation).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-arm64}
filter=${2:-VectorTargets.*}
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $SUDO dpkg --add-architecture arm64
  $SUDO apt-get update -qq
fi
packages=(g++-aarch64-linux-gnu qemu-user
  libtomlplusplus-dev:arm64 libfmt-dev:arm64 zlib1g-dev:arm64 libzstd-dev:arm64 libhwy-dev:arm64
  libgtest-dev:arm64 libgmock-dev:arm64)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
  -DWETDEM_BENCH=OFF -DWETDEM_PYTHON=OFF
cmake --build "$build"
export QEMU_LD_PREFIX=/usr/aarch64-linux-gnu
qemu-aarch64 "$build/bin/wetdem" info cases/wet_case4.toml | grep -E "^(kernels|vector targets)"
qemu-aarch64 "$build/bin/wetdem_tests" --gtest_filter="$filter"
