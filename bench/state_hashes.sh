#!/bin/bash
# State hashes of every example (short runs) and of the benchmark's cases, on 1, 2 and 3
# threads, one line each: what a change that must not move results is checked with (run it
# with the old and the new build and diff the outputs).
#
#   bench/state_hashes.sh BUILD_DIR > hashes.txt        (the base case itself: full run, see README)
#   bench/state_hashes.sh BUILD_DIR key=value ...        every run with these --set's as well
#                                                        (physics.tangential=liggghts: the old bits)
set -euo pipefail
build=${1:?usage: bench/state_hashes.sh BUILD_DIR [key=value ...]}
shift
extra=(); for kv in "$@"; do extra+=(--set "$kv"); done
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
hash_of() { sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }
short=(--quiet --set output.vtk=false ${extra[@]+"${extra[@]}"})
for ex in "$src"/examples/0[1-7]*/*.toml; do
  name=${ex#"$src/examples/"}
  sets=("${short[@]}")
  if grep -q '^mode *= *"flume"' "$ex" || grep -q 'extends' "$ex"; then
    sets+=(--set run.settle_max_s=0.02 --set run.max_time_s=0.03)
  else
    sets+=(--set time.end_time_s=0.05)
  fi
  for t in 1 2 3; do
    "$build/talus" run "$ex" --out "$tmp/o" --threads "$t" "${sets[@]}" >/dev/null 2>&1 || true
    echo "$name threads=$t $(hash_of "$tmp/o" 2>/dev/null || echo none)"
    rm -rf "$tmp/o"
  done
done
# The benchmark's cases (settle + avalanche, short): scene, threads, phase, hash.
"$build/bench/talus_bench" ${extra[@]+"${extra[@]}"} --size all --threads 1,2,3 --settle 0.2 --run 0.2 | tail -n +2 |
  awk -F, '{print "bench " $1 " threads=" $2 " " $3 " " $NF}'
