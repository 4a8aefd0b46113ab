#!/bin/bash
# Installs talus' build dependencies from Debian 12's repositories and builds it (Release).
#   tools/setup.sh            everything: library, talus, tests, benchmarks
#   tools/setup.sh talus      only what `talus` needs (the README's first command)
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
# `talus` alone needs only the compiler, CMake and five libraries: the first command on a fresh
# machine does not wait for the test, benchmark and VTK packages.
pkgs="build-essential cmake libtomlplusplus-dev libcli11-dev libfmt-dev libeigen3-dev nlohmann-json3-dev"
config=(-DTALUS_BUILD_TESTS=OFF -DTALUS_BUILD_BENCH=OFF)
if [ "$*" != "talus" ]; then
  pkgs="$pkgs libgtest-dev libbenchmark-dev python3-vtk9 python3-numpy python3-matplotlib libopenmpi-dev openmpi-bin"
  pkgs="$pkgs pybind11-dev python3-dev python3-pytest python3-pandas"  # the Python module (python/)
  config=(-DTALUS_BUILD_TESTS=ON -DTALUS_BUILD_BENCH=ON)
fi
missing=""
for p in $pkgs; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${config[@]}"
cmake --build build -j"$(nproc)" ${1:+--target "$@"}
