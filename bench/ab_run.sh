#!/bin/bash
# Before/after on the README's main job: two `talus` binaries run the paper's base case in
# alternation (ABBA: the order reversed every round, as bench/ab.sh does for talus_bench), each
# ending MAX_TIME_S after the release, and prints each run's stepping wall time (run.log),
# whole-process time and state hash (the same for both when a change keeps the bits).
#
#   bench/ab_run.sh OLD/talus NEW/talus [MAX_TIME_S (0.3)] [ROUNDS (2)]
set -uo pipefail
a=${1:?usage: bench/ab_run.sh OLD/talus NEW/talus [MAX_TIME_S] [ROUNDS]}
b=${2:?usage: bench/ab_run.sh OLD/talus NEW/talus [MAX_TIME_S] [ROUNDS]}
max_time=${3:-0.3}
rounds=${4:-2}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  if ((r % 2)); then order=("$a" "$b"); else order=("$b" "$a"); fi
  for bin in "${order[@]}"; do
    rm -rf "$tmp/o"
    /usr/bin/time -f "%e" -o "$tmp/t" "$bin" run -o "$tmp/o" -q --set run.max_time_s="$max_time" >/dev/null 2>&1
    wall=$(grep -o "in [0-9.]* s wall" "$tmp/o/run.log" | tail -1)
    hash=$(sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$tmp/o/summary.json")
    echo "$bin round $r: stepping $wall, whole $(cat "$tmp/t") s, hash $hash"
  done
done
