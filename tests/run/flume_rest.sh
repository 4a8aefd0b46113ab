#!/bin/bash
# The flume end to end, small: settle with the gate shut, release, run to rest. The run ends
# at rest, its mass adds up (slope + floor + lost = initial), and the same seed gives the same
# runout and state, bit for bit, on 2 threads, on 1, and with the count changing mid-run.
set -u
talus=$1; here=$(cd "$(dirname "$0")" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
args=(--quiet --set 'run.mode="flume"' --set run.settle_max_s=0.2 --set run.max_time_s=4.0
      --set insert[0].count=150 --set output.vtk=false
      --set pairs[0].rolling_friction=0.1 --set pairs[1].rolling_friction=0.1)  # spheres roll for ever without it
"$talus" run "$here/flume.toml" --out "$tmp/a" "${args[@]}" || fail "run a rc $?"
"$talus" run "$here/flume.toml" --out "$tmp/b" "${args[@]}" --threads 1 || fail "run b rc $?"
# The thread count changed between every slice of steps (the governor's path under load,
# forced by its test switch): the same bits.
TALUS_TEST_THREAD_CYCLE=1 "$talus" run "$here/flume.toml" --out "$tmp/d" "${args[@]}" --threads 2 || fail "run d rc $?"
# Cut short while the rock still moves: not at rest, whatever its energy then.
"$talus" run "$here/flume.toml" --out "$tmp/c" "${args[@]}" --set run.max_time_s=0.3 || fail "run c rc $?"
/usr/bin/python3 - "$tmp/a/summary.json" "$tmp/b/summary.json" "$tmp/c/summary.json" "$tmp/d/summary.json" <<'PY' || fail "summary checks"
import json, sys
a, b, c, d = (json.load(open(p)) for p in sys.argv[1:5])
assert d["thread_changes"] > 100 and d["threads_min"] == 1, (d["thread_changes"], d["threads_min"])
assert d["state_hash"] == a["state_hash"], ("thread count changing mid-run", d["state_hash"], a["state_hash"])
assert a["end_reason"] == "at_rest" and a["at_rest"] is True, (a["end_reason"], a["at_rest"])
assert a["final_ke_per_particle_j"] < 1e-6, a["final_ke_per_particle_j"]
assert c["end_reason"] == "max_time" and c["at_rest"] is False, (c["end_reason"], c["at_rest"])
assert a["release_time_s"] is not None and a["time_after_release_s"] > 0.5, a
total = a["mass_on_slope_kg"] + a["mass_on_floor_kg"] + a["lost_mass_kg"]
assert abs(total - a["initial_mass_kg"]) < 1e-9 * a["initial_mass_kg"], (total, a["initial_mass_kg"])
assert a["mass_on_floor_kg"] > 0.5 * a["initial_mass_kg"], "the rock did not leave the box"
for k in ("runout_m", "max_runout_m", "state_hash", "steps"):
    assert a[k] == b[k], (k, a[k], b[k])   # same seed, 2 threads vs 1: identical
print("flume to rest OK:", a["steps"], "steps, max runout", a["max_runout_m"])
PY
echo PASS
