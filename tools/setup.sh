#!/bin/bash
# Installs talus' build dependencies from Debian 12's repositories and builds it (Release).
#   tools/setup.sh            everything: library, talus, tests, benchmarks
#   tools/setup.sh talus      only what `talus` needs (the README's first command)
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
pkgs="build-essential cmake libtomlplusplus-dev libcli11-dev libfmt-dev libeigen3-dev libgtest-dev libbenchmark-dev python3-vtk9 python3-numpy"
missing=""
for p in $pkgs; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" ${1:+--target "$@"}
