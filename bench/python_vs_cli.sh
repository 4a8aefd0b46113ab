#!/bin/bash
# Stepping from Python against the command line (docs/python.md): the 40 kg spheres of
# examples/02_flume_spheres for END_S simulated seconds (the first settling of the release box),
# output off, in alternation ROUNDS times (default 3, the order reversed every other round), on
# THREADS threads held fixed. The CLI's stepping time is its summary's wall_time_s; Python's is
# the time around Simulation.run_until (the same steps: the state hashes are compared). Prints
# one row per run, the ratio of the medians and the median of each round's ratio (python / cli:
# above 1 is slower from Python).
#   bench/python_vs_cli.sh BUILD_DIR [END_S=0.3] [THREADS=1]
set -euo pipefail
build=$(cd "$1" && pwd); end_s=${2:-0.3}; threads=${3:-1}
here=$(cd "$(dirname "$0")/.." && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
scenario=$here/examples/02_flume_spheres/scenario.toml
sets=(--set time.end_time_s="$end_s" --set time.output_interval_s="$end_s" --set output.vtk=false)
cli() {
  "$build/talus" run "$scenario" --out "$tmp/cli" --quiet --threads "$threads" --fixed-threads "${sets[@]}"
  /usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print('cli', s['wall_time_s'], int(s['state_hash'],16))" \
    "$tmp/cli/summary.json"
}
py() {
  PYTHONPATH=$build/python /usr/bin/python3 - "$scenario" "$end_s" "$threads" <<'PY'
import sys, time, talus
path, end_s, threads = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
sim = talus.Simulation(talus.load(path, set={"time.end_time_s": end_s, "output.vtk": False}), threads=threads)
t0 = time.perf_counter()
sim.run_until(end_s)
print("python", time.perf_counter() - t0, sim.state_hash)
PY
}
rows=$tmp/rows
for r in $(seq "${ROUNDS:-3}"); do
  if ((r % 2)); then cli; py; else py; cli; fi
done | tee "$rows"
/usr/bin/python3 - "$rows" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
t = {k: [float(r[1]) for r in rows if r[0] == k] for k in ("cli", "python")}
hashes = {r[2] for r in rows}
assert len(hashes) == 1, f"the state hashes differ: {hashes}"
m = {k: statistics.median(v) for k, v in t.items()}
# Each round's pair, run back to back, shares the machine's state of the moment: the median of
# the pairs' ratios is the firmer figure on a machine whose speed drifts from minute to minute.
pairs = sorted(p / c for p, c in zip(t["python"], t["cli"]))
print(f"median stepping time: cli {m['cli']:.3f} s, python {m['python']:.3f} s; python / cli = {m['python'] / m['cli']:.4f}"
      f" (same state hash {int(hashes.pop()):x})")
print(f"per-round python / cli: median {statistics.median(pairs):.4f}, from {pairs[0]:.4f} to {pairs[-1]:.4f} "
      f"over {len(pairs)} rounds")
PY
