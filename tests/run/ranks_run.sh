#!/bin/bash
# `mpirun -np N talus run`: one run split over N ranks writes the folder one process writes, bit
# for bit (every snapshot, the camera's files, the deposit's, the state hash; the log and the
# summary differ only in timings and the ranks' own lines): the mesh flume with its hinged gate
# (spheres) and the peer's clump flume, on 2 and 3 ranks (oversubscribed on 2 cores) of one
# thread and on 2 ranks of 2 threads.
set -u
talus=$1; examples=$(cd "$(dirname "$0")/../../examples" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mpi=(mpirun --allow-run-as-root --oversubscribe -x OMP_NUM_THREADS=1)
compare() {  # folder of one process, folder of ranks, their count
  local a=$1 b=$2 n=$3
  for f in $(cd "$a" && find . -type f ! -name run.log ! -name summary.json ! -name .talus.lock | sort); do
    cmp -s "$a/$f" "$b/$f" || fail "$n ranks: $f differs from one process's"
  done
  [ "$(cd "$a" && find . -type f | wc -l)" = "$(cd "$b" && find . -type f | wc -l)" ] || fail "$n ranks: other files"
  /usr/bin/python3 - "$a/summary.json" "$b/summary.json" "$n" <<'PY' || fail "$n ranks: summary"
import json, sys
a, b, n = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), int(sys.argv[3])
timing = {"wall_time_s", "sphere_steps_per_s", "ranks", "rank_imbalance_max", "checkpoint_write_s", "peak_memory_mib",
          "threads", "threads_min"}
for k in a:
    if k not in timing:
        assert a[k] == b[k], (k, a[k], b[k])
assert b["ranks"] == n and a["ranks"] == 1, (a["ranks"], b["ranks"])
assert b["rank_imbalance_max"] >= 1.0
PY
}
run_case() {  # name, scenario, settings...
  local name=$1 scenario=$2; shift 2
  "$talus" run "$scenario" --out "$tmp/$name-1" --quiet --threads 1 "$@" || fail "$name: one process rc $?"
  for n in 2 3; do
    "${mpi[@]}" -np $n "$talus" run "$scenario" --out "$tmp/$name-$n" --quiet --threads 1 "$@" || fail "$name: $n ranks rc $?"
    compare "$tmp/$name-1" "$tmp/$name-$n" $n
    grep -q "^ranks: $n × 1 thread" "$tmp/$name-$n/run.log" || fail "$name: the log does not say the ranks"
  done
  # Two ranks of two threads each (passive waits: four threads on two cores).
  OMP_WAIT_POLICY=passive "${mpi[@]}" -x OMP_WAIT_POLICY -np 2 "$talus" run "$scenario" --out "$tmp/$name-2x2" --quiet --threads 2 "$@" \
    || fail "$name: 2 ranks x 2 threads rc $?"
  compare "$tmp/$name-1" "$tmp/$name-2x2" 2
  grep -q "^ranks: 2 × 2 threads" "$tmp/$name-2x2/run.log" || fail "$name: the log does not say 2 threads"
  echo "$name: the same folder on 1 process, 2 and 3 ranks, 2 ranks x 2 threads ($(grep -o '"state_hash": "[0-9a-f]*"' "$tmp/$name-1/summary.json"))"
}
# The gate swings open at 1.0 s: the moving mesh on every rank.
run_case mesh "$examples/04_flume_mesh/scenario.toml" --set time.end_time_s=1.03 --set time.output_interval_s=0.01
run_case clumps "$examples/03_flume_clumps/scenario.toml" --set time.end_time_s=0.05 --set time.output_interval_s=0.01
echo PASS
