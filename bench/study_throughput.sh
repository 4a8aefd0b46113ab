#!/bin/bash
# Study throughput (study/study.hpp): the same 8 small flume runs (tests/run/flume.toml, 2 × 2
# points × 2 seeds, 240 spheres) three ways on this machine, one after the other: by hand (a
# shell loop of `talus run`, 2 threads each), as `talus study` (2 processes × 1 thread), and
# as `mpirun -np 2 talus study` (1 process × 1 thread a rank). Runs per hour and whole wall
# time per way into OUT_CSV; the state hashes must be the same every way (checked).
#   bench/study_throughput.sh BUILD_DIR OUT_CSV [MAX_TIME_S=2.5]
set -eu
build=$(readlink -f "$1"); csv=$2; max_t=${3:-2.5}
here=$(cd "$(dirname "$0")/.." && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/s.toml" <<TOML
base = "$here/tests/run/flume.toml"
seeds = 2
set = ['run.mode="flume"', "run.settle_max_s=0.3", "run.max_time_s=$max_t", "insert[0].count=240", "output.vtk=false"]
[matrix]
"pairs[0].friction" = [0.35, 0.6]
"pairs[1].friction" = [0.25, 0.4]
TOML
echo "way,runs,wall_s,runs_per_hour,state_hashes" > "$csv"
hashes() { /usr/bin/python3 -c "import csv,sys; print(' '.join(sorted(r['state_hash'] for r in csv.DictReader(open(sys.argv[1])))))" "$1"; }
# By hand: what a user types without a study, each run on both cores.
t0=$(date +%s.%N); hand=""
for f0 in 0.35 0.6; do for f1 in 0.25 0.4; do for seed in 1 2; do
  "$build/talus" run "$here/tests/run/flume.toml" --out "$tmp/hand" --quiet --threads 2 --set 'run.mode="flume"' \
    --set run.settle_max_s=0.3 --set run.max_time_s="$max_t" --set insert[0].count=240 --set output.vtk=false \
    --set "pairs[0].friction=$f0" --set "pairs[1].friction=$f1" --set "insert[0].seed=$seed"
  hand="$hand $(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['state_hash'])" "$tmp/hand/summary.json")"
done; done; done
t1=$(date +%s.%N)
hand=$(echo $hand | tr ' ' '\n' | sort | tr '\n' ' ' | sed 's/ $//')
echo "by_hand_2_threads,8,$(echo "$t1 - $t0" | bc),$(echo "8 * 3600 / ($t1 - $t0)" | bc -l | xargs printf %.0f),$hand" >> "$csv"
t0=$(date +%s.%N)
"$build/talus" study "$tmp/s.toml" --out "$tmp/local" --processes 2 --threads-per-run 1 --quiet
t1=$(date +%s.%N)
echo "study_2x1,8,$(echo "$t1 - $t0" | bc),$(echo "8 * 3600 / ($t1 - $t0)" | bc -l | xargs printf %.0f),$(hashes "$tmp/local/results.csv")" >> "$csv"
if command -v mpirun > /dev/null && ldd "$build/talus" | grep -q libmpi; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
  t0=$(date +%s.%N)
  mpirun -np 2 --oversubscribe --bind-to none "$build/talus" study "$tmp/s.toml" --out "$tmp/mpi" --processes 1 \
    --threads-per-run 1 --quiet
  t1=$(date +%s.%N)
  echo "mpi_2_ranks_x1,8,$(echo "$t1 - $t0" | bc),$(echo "8 * 3600 / ($t1 - $t0)" | bc -l | xargs printf %.0f),$(hashes "$tmp/mpi/results.csv")" >> "$csv"
fi
/usr/bin/python3 - "$csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len({r["state_hashes"] for r in rows}) == 1, "the ways gave other states"
base = float(rows[0]["wall_s"])
for r in rows:
    print(f"{r['way']:>18}: {float(r['wall_s']):7.1f} s, {r['runs_per_hour']:>6} runs/h, {base / float(r['wall_s']):.2f}x by hand")
PY
