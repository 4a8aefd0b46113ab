#!/bin/bash
# Rounds of the LIGGGHTS peer and talus on the same flume, one after the other, and the ratio
# of their throughput per core in each round: on these VMs the speed drifts by 20-30 % within
# minutes, so a ratio from adjacent runs, repeated, says more than one pair of runs. Each
# round runs talus just before and just after the peer and takes the mean of the two, so that
# a drift during the round does not fall on one side only. Two measures: the loops' throughput
# per phase (sphere-steps per second per core, as the peer's parse_log.py reads its log), and
# the whole processes (what a user waits for: start, insertion, settling and the avalanche;
# the peer through mpirun), as sphere-steps per second of the whole process per core.
#
#   bench/vs_liggghts.sh CASE THREADS ROUNDS [SETTLE_S RUN_S]
#     CASE     spheres (the peer's sphere run, talus --size small) or
#              clumps (the peer's -var shape clump, talus --size clumps)
#     THREADS  1 or 2 (the peer: MPI ranks, split across the channel on 2: -var py 2)
#
# Needs the Debian packages liggghts and openmpi-bin, and build/bench/talus_bench. Raw logs go
# to $RUNROOT (default /tmp/vs_liggghts). Prints one line per round and phase, then the median
# ratio per phase.
set -euo pipefail
case_=${1:?CASE: spheres or clumps}
nt=${2:?THREADS}
rounds=${3:?ROUNDS}
settle=${4:-1.0}
run=${5:-1.0}
here=$(cd "$(dirname "$0")/.." && pwd)
peer=$here/../shared/peers/liggghts
[ -d "$peer" ] || peer=/work/shared/peers/liggghts
bench=$here/build/bench/talus_bench
root=${RUNROOT:-/tmp/vs_liggghts}
mkdir -p "$root"
case $case_ in
  spheres) size=small; pvars=() ;;
  clumps) size=clumps; pvars=(-var shape clump) ;;
  *) echo "vs_liggghts.sh: CASE is spheres or clumps, not '$case_'" >&2; exit 2 ;;
esac
grid=()
[ "$nt" = 2 ] && grid=(-var px 1 -var py 2 -var pz 1)
results=$root/ratios.txt
: > "$results"
echo "round,phase,peer_per_core,talus_per_core,ratio"
now() { date +%s.%N; }
for r in $(seq 1 "$rounds"); do
  name=${case_}_np${nt}_r$r
  t0=$(now)
  "$bench" --size "$size" --threads "$nt" --settle "$settle" --run "$run" > "$root/talus_${name}_before.csv"
  t1=$(now)
  RUNROOT=$root "$peer/run_case.sh" "$name" "$nt" "${pvars[@]}" "${grid[@]}" \
    -var tsettle "$settle" -var trun1 "$run" > /dev/null
  # Loop-time rows of the settle and first run phases: sphere-steps/s per core, last column.
  mapfile -t prow < <(/usr/bin/python3 "$peer/parse_log.py" "$root/$name/screen.txt" |
                      awk '$1=="settle" || $1=="run1" {print $NF}')
  t2=$(now)
  "$bench" --size "$size" --threads "$nt" --settle "$settle" --run "$run" > "$root/talus_${name}_after.csv"
  t3=$(now)
  # Per-core throughput of each phase, the mean of the runs before and after the peer.
  mapfile -t trow < <(paste -d, <(awk -F, 'NR>1 {print $9}' "$root/talus_${name}_before.csv") \
                                <(awk -F, 'NR>1 {print $9}' "$root/talus_${name}_after.csv") |
                      awk -F, '{printf "%.4g\n", ($1 + $2) / 2}')
  for k in 0 1; do
    phase=$([ $k = 0 ] && echo settle || echo avalanche)
    ratio=$(awk -v a="${trow[$k]}" -v b="${prow[$k]}" 'BEGIN {printf "%.3f", a / b}')
    echo "$r,$phase,${prow[$k]},${trow[$k]},$ratio" | tee -a "$results"
  done
  # Whole processes: the sphere-steps both phases stepped over each process's wall time.
  pwall=$(sed -n 's/.*total_wall_s=\([0-9.]*\).*/\1/p' "$root/$name/wall.txt")
  pss=$(/usr/bin/python3 "$peer/parse_log.py" "$root/$name/screen.txt" |
        awk '$1=="settle" || $1=="run1" {s += $2 * $3} END {printf "%.0f", s}')
  tss=$(awk -F, 'NR>1 {s += $4 * $6} END {printf "%.0f", s}' "$root/talus_${name}_before.csv")
  twall=$(echo "($t1 - $t0 + $t3 - $t2) / 2" | bc -l)
  ratio=$(awk -v ps="$pss" -v pw="$pwall" -v ts="$tss" -v tw="$twall" 'BEGIN {printf "%.3f", (ts / tw) / (ps / pw)}')
  printf "%s,whole,%.4g,%.4g,%s\n" "$r" "$(echo "$pss / $pwall / $nt" | bc -l)" "$(echo "$tss / $twall / $nt" | bc -l)" "$ratio" | tee -a "$results"
  echo "# round $r whole processes: peer $pwall s ($pss sphere-steps), talus $(printf %.2f "$twall") s ($tss)" >&2
done
for phase in settle avalanche whole; do
  awk -F, -v p=$phase '$2==p {print $5}' "$results" | sort -n |
    awk -v p=$phase '{v[NR]=$1} END {m = NR % 2 ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2;
                     printf "# median ratio %s: %.3f (%d rounds, min %.3f, max %.3f)\n", p, m, NR, v[1], v[NR]}'
done
