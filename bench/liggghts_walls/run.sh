#!/bin/bash
# The oblique impacts of tests/physics/test_liggghts_walls.cpp run in LIGGGHTS 3.8 (Debian's
# `liggghts`): prints per case the sphere's x, vx, vz, omega_y after the contact, to 17 digits.
#   bench/liggghts_walls/run.sh
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
for case in "0.325 1.0 0" "0.325 3.0 0" "0.325 0.5 -80"; do
  set -- $case
  liggghts -var mu "$1" -var vt "$2" -var w0 "$3" -in "$here/in.oblique" -log none -echo none -screen none
  read -r _ x _ vx vz wy < <(tail -1 out.txt)
  echo "mu $1 vt $2 w0 $3: x $x vx $vx vz $vz omega_y $wy"
done
