#!/bin/bash
# Before/after timing on a noisy machine: runs two or more talus_bench binaries in turn, ROUNDS
# times (default 3), and prints each phase's wall time per round, then the median per binary.
# These VMs drift by ±20 % over minutes, so only binaries run in alternation, minutes apart at
# most, are compared; the state hash shows whether the binaries compute the same thing.
#
#   bench/ab.sh OLD/talus_bench NEW/talus_bench -- --size clumps --threads 2 --settle 0.3 --run 0.3
set -euo pipefail
bins=()
while [[ $# -gt 0 && $1 != -- ]]; do bins+=("$1"); shift; done
[[ $# -gt 0 ]] && shift
if [[ ${#bins[@]} -lt 2 ]]; then
  echo "usage: bench/ab.sh BENCH_A BENCH_B [...] -- [talus_bench options]" >&2
  exit 2
fi
rows=$(mktemp)
trap 'rm -f "$rows"' EXIT
# The order is reversed every other round: the VM drifts within a round too, and a fixed order
# would hand that drift to one binary.
order_fwd=("${!bins[@]}")
order_rev=()
for ((k = ${#bins[@]} - 1; k >= 0; k--)); do order_rev+=("$k"); done
for r in $(seq "${ROUNDS:-3}"); do
  if ((r % 2)); then order=("${order_fwd[@]}"); else order=("${order_rev[@]}"); fi
  for k in "${order[@]}"; do
    # CSV: scene,threads,phase,...,wall_s (7th),...,state_hash (last)
    "${bins[$k]}" "$@" | tail -n +2 |
      awk -F, -v b="$k" -v r="$r" '{printf "%s %s %s/%s/%s %.3f %s\n", b, r, $1, $3, $2, $7, $NF}' | tee -a "$rows"
  done
done
# The VM has a slow mode (runs 30-40 % slower, at random): the minimum is the other estimate.
echo "# median and minimum wall time (s) per binary and phase/threads; binaries: ${bins[*]}"
sort -k1,1 -k3,3 -k4,4n "$rows" | awk '
  { key = $1 " " $3; v[key, ++n[key]] = $4; h[key] = $5 }
  END { for (k in n) { m = n[k]; med = (m % 2) ? v[k, (m + 1) / 2] : 0.5 * (v[k, m / 2] + v[k, m / 2 + 1]);
        printf "%s median %.3f min %.3f hash %s\n", k, med, v[k, 1], h[k] } }' | sort
