#!/bin/bash
# run.rest_rule = "deposit" (run/protocol.hpp): on a small flume whose energy rule is made slow
# (rest_ke_per_particle_j 1e-9), the deposit rule ends the run sooner, at rest, and the deposit
# it leaves is the one the longer run ends with: runout, floor centroid, deposited mass and
# every profile bin within rest_deposit_tolerance_m (5 mm; the mass within a thousandth). Up to
# its end the run is the same run (the rule only reads the state). Without a deposit to watch
# the rule is an input error.
set -u
talus=$1; here=$(cd "$(dirname "$0")" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
args=(--quiet --set 'run.mode="flume"' --set run.settle_max_s=0.3 --set run.max_time_s=3.0
      --set insert[0].count=700 --set output.vtk=false --set run.rest_ke_per_particle_j=1e-9
      --set pairs[0].rolling_friction=0.1 --set pairs[1].rolling_friction=0.1)
"$talus" run "$here/flume.toml" --out "$tmp/energy" "${args[@]}" || fail "energy run rc $?"
"$talus" run "$here/flume.toml" --out "$tmp/deposit" "${args[@]}" --set 'run.rest_rule="deposit"' || fail "deposit run rc $?"
grep -q 'the deposit unchanged for 0.2 s: run.rest_rule = "deposit"' "$tmp/deposit/run.log" || fail "run.log does not say the deposit rule ended the run"
/usr/bin/python3 - "$tmp/energy" "$tmp/deposit" <<'PY' || fail "deposit checks"
import csv, json, sys
e, d = (json.load(open(p + "/summary.json")) for p in sys.argv[1:3])
assert d["end_reason"] == "at_rest" and e["end_reason"] == "at_rest", (d["end_reason"], e["end_reason"])
assert d["sim_time_s"] < e["sim_time_s"] - 0.02, ("the deposit rule did not end the run sooner", d["sim_time_s"], e["sim_time_s"])
assert d["runout_m"] is not None and abs(d["runout_m"] - e["runout_m"]) <= 0.005, (d["runout_m"], e["runout_m"])
assert abs(d["floor_centroid_m"] - e["floor_centroid_m"]) <= 0.005, (d["floor_centroid_m"], e["floor_centroid_m"])
assert abs(d["deposit_mass_kg"] - e["deposit_mass_kg"]) <= 1e-3 * e["initial_mass_kg"], (d["deposit_mass_kg"], e["deposit_mass_kg"])
def profile(folder):
    with open(folder + "/deposition_profile.csv") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))
pe, pd = (profile(p) for p in sys.argv[1:3])
assert len(pe) == len(pd) and pe, (len(pe), len(pd))
worst = max(abs(float(a["mean_height_m"]) - float(b["mean_height_m"])) for a, b in zip(pe, pd))
assert worst <= 0.005, ("a profile bin moved after the deposit rule's end", worst)
print(f"deposit rule: ended at {d['sim_time_s']:.3f} s (energy rule {e['sim_time_s']:.3f} s); "
      f"centroid {d['floor_centroid_m'] - e['floor_centroid_m']:+.2e} m, worst profile bin {worst:.2e} m")
PY
# Nothing to watch: a scenario without [flume] or a flow line.
out=$("$talus" check "$here/../../examples/01_plane_avalanche/scenario.toml" --set 'run.mode="flume"' \
      --set 'run.rest_rule="deposit"' 2>&1); rc=$?
[ $rc = 2 ] || fail "rest_rule = deposit without a deposit: rc $rc, not 2"
echo "$out" | grep -q 'run.rest_rule = "deposit" needs a deposit to watch' || fail "no clear error: $out"
echo "rest_rule: ok"
