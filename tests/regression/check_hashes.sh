#!/bin/bash
# Golden state hashes: every example (short runs) and every benchmark case (settle and
# avalanche, short) on 1 and 2 threads, against tests/regression/state_hashes.txt. A change
# that must not move results (a refactoring, a faster form) keeps every line; a change that
# moves them on purpose regenerates the file and says why in its commit.
#
#   tests/regression/check_hashes.sh BUILD_DIR                compare (exit 1 on any difference)
#   tests/regression/check_hashes.sh BUILD_DIR --regenerate   write state_hashes.txt anew
#
# The hashes are the engine's bits: the same on any x86-64 CPU with or without AVX-512
# (ARCHITECTURE.md, "Determinism"); the release box's clumps come from the seeded RNG.
set -uo pipefail
build=$(cd "${1:?usage: check_hashes.sh BUILD_DIR [--regenerate]}" && pwd)
mode=${2:-compare}
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
golden="$here/state_hashes.txt"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
hash_of() { sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }
{
  for ex in "$src"/examples/0[1-7]*/*.toml; do
    name=${ex#"$src/examples/"}
    sets=(--quiet --set output.vtk=false)
    if grep -q '^mode *= *"flume"' "$ex" || grep -q 'extends' "$ex"; then
      sets+=(--set run.settle_max_s=0.01 --set run.max_time_s=0.01)
    else
      sets+=(--set time.end_time_s=0.02)
    fi
    for t in 1 2; do
      "$build/talus" run "$ex" --out "$tmp/o" --threads "$t" "${sets[@]}" >/dev/null 2>&1
      echo "$name threads=$t $(hash_of "$tmp/o" 2>/dev/null || echo none)"
      rm -rf "$tmp/o"
    done
  done
  if [ -x "$build/bench/talus_bench" ]; then
    "$build/bench/talus_bench" --size all --threads 1,2 --settle 0.02 --run 0.02 | tail -n +2 |
      awk -F, '{print "bench " $1 " threads=" $2 " " $3 " " $NF}'
  fi
} > "$tmp/now.txt"
if [ "$mode" = "--regenerate" ]; then
  cp "$tmp/now.txt" "$golden"
  echo "wrote $golden ($(wc -l < "$golden") cases)"
  exit 0
fi
if ! [ -x "$build/bench/talus_bench" ]; then  # a build without benchmarks: the examples only
  grep -v '^bench ' "$golden" > "$tmp/golden.txt"
else
  cp "$golden" "$tmp/golden.txt"
fi
if ! diff -u "$tmp/golden.txt" "$tmp/now.txt"; then
  echo "FAIL: state hashes moved (above: - golden, + this build). A change meant to keep results must keep"
  echo "every hash; one that moves them on purpose runs this script with --regenerate and says why."
  exit 1
fi
echo "PASS: $(wc -l < "$tmp/now.txt") state hashes as golden"
