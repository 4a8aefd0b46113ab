#!/bin/sh
# The eight paper cases in examples/07_paper_cases: each is valid, describes its own θ, H and
# M0, and means the same run as the base case with those three keys set on the command line.
set -eu
talus="$1"
dir="$(dirname "$0")/../../examples/07_paper_cases"
n=0
for f in "$dir"/theta*_H*_M*.toml; do
  name=$(basename "$f" .toml)
  th=$(echo "$name" | sed 's/theta\([0-9]*\)_.*/\1/')
  H=$(echo "$name" | sed 's/.*_H\([0-9]*\)_.*/\1/')
  M=$(echo "$name" | sed 's/.*_M\([0-9]*\)/\1/')
  Hm=$(awk "BEGIN { print $H / 1000 }")
  a=$("$talus" check "$f")
  b=$("$talus" check "$dir/../06_paper_base/scenario.toml" --set flume.slope_angle_deg="$th" \
        --set flume.box_foot_height_m="$Hm" --set "insert[0].mass_kg=$M")
  # The same particles and the same run, whichever way it is written.
  pa=$(echo "$a" | grep -E '^  (particles|walls|run) ')
  pb=$(echo "$b" | grep -E '^  (particles|walls|run) ')
  if [ "$pa" != "$pb" ]; then
    echo "FAIL: $name differs from the base case with --set:"; echo "$pa"; echo "$pb"; exit 1
  fi
  echo "$a" | grep -q "kg" || { echo "FAIL: $name: no mass in talus check"; exit 1; }
  mass=$(echo "$a" | sed -n 's/.* \([0-9.]*\) kg$/\1/p' | head -1)
  awk "BEGIN { exit !($mass > $M - 0.2 && $mass < $M + 0.2) }" || { echo "FAIL: $name: $mass kg, not $M"; exit 1; }
  n=$((n + 1))
done
[ "$n" -eq 8 ] || { echo "FAIL: $n cases, expected 8"; exit 1; }
echo "ok: 8 paper cases"
