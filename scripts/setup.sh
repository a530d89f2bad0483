#!/usr/bin/env bash
# Installs every Debian 12 package wetdem needs to build, test, benchmark and plot.
# Run as root (or with sudo). Safe to run again.
set -euo pipefail
packages=(
  build-essential g++ cmake ninja-build git
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev zlib1g-dev libzstd-dev libhwy-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format
  python3 python3-matplotlib python3-numpy python3-dev python3-pytest pybind11-dev python3-pybind11
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "wetdem: all build dependencies are installed."
