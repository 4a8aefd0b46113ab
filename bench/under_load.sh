#!/bin/bash
# Speed under load (run/thread_governor.hpp): examples 02 (free spheres, END_S × 4 simulated
# seconds) and 03 (the peer's clumps, END_S), on 2 threads as talus runs by default (the governor
# adapting the thread count), on 2 threads held fixed (--fixed-threads: talus before the
# governor) and on 1 thread, alone, beside 1 and 2 busy single-thread processes (shell
# loops) and beside one process that is busy 0.1 s and idle 0.1 s in turn (load "flap"). Every run's sphere-steps/s and whole-process wall time into OUT_CSV; the state hash
# is the same in every row of an example (checked).
#   bench/under_load.sh BUILD_DIR OUT_CSV [END_S=0.3]
set -eu
build=$1; csv=$2; end_s=${3:-0.3}
here=$(cd "$(dirname "$0")/.." && pwd); tmp=$(mktemp -d)
busy_pids=()
stop_busy() { for p in "${busy_pids[@]:-}"; do [ -n "$p" ] && kill "$p" 2>/dev/null; done; busy_pids=(); }
trap 'stop_busy; rm -rf "$tmp"' EXIT
echo "example,load_processes,config,threads_asked,threads_min,thread_changes,sphere_steps_per_s,wall_s,state_hash" > "$csv"
for ex in 02_flume_spheres 03_flume_clumps; do
  for load in 0 1 2 flap; do
    if [ "$load" = flap ]; then
      /usr/bin/python3 -c 'import time
while True:
    t = time.monotonic() + 0.1
    while time.monotonic() < t: pass
    time.sleep(0.1)' & busy_pids+=($!)
    else
      for i in $(seq 1 "$load"); do (while :; do :; done) & busy_pids+=($!); done
    fi
    sleep 0.5
    for cfg in adaptive_2 fixed_2 one; do
      case $cfg in adaptive_2) a=(--threads 2);; fixed_2) a=(--threads 2 --fixed-threads);; one) a=(--threads 1);; esac
      t0=$(date +%s.%N)
      e=$end_s; [ $ex = 02_flume_spheres ] && e=$(/usr/bin/python3 -c "print($end_s * 4)")
      "$build/talus" run "$here/examples/$ex/scenario.toml" --out "$tmp/r" --quiet "${a[@]}" \
        --set time.end_time_s="$e" --set output.vtk=false
      t1=$(date +%s.%N)
      /usr/bin/python3 - "$tmp/r/summary.json" "$ex" "$load" "$cfg" "${a[1]}" "$(echo "$t1 - $t0" | bc)" >> "$csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
ex, load, cfg, asked, wall = sys.argv[2:7]
print(f"{ex},{load},{cfg},{asked},{s['threads_min']},{s['thread_changes']},{s['sphere_steps_per_s']:.4g},{float(wall):.2f},{s['state_hash']}")
PY
      tail -1 "$csv"
    done
    stop_busy
  done
done
/usr/bin/python3 - "$csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for ex in sorted({r["example"] for r in rows}):
    hashes = {r["state_hash"] for r in rows if r["example"] == ex}
    assert len(hashes) == 1, (ex, hashes)
print("state hashes: one per example, whatever the threads and the load")
PY
