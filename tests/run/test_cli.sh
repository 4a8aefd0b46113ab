#!/bin/bash
# The command as a user runs it: a bad scenario exits 2 and writes nothing; a good one writes
# the resolved scenario, the summary, the log and the snapshots, and --set reaches the run.
set -u
talus=$1; here=$(cd "$(dirname "$0")" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$talus" run "$here/bad.toml" --out "$tmp/bad" 2> "$tmp/err.txt"; rc=$?
[ $rc -eq 2 ] || fail "bad input exit code $rc, expected 2"
grep -q "bad.toml:13: pairs\[0\].restitution = 1.26 — must be in (0, 1\]" "$tmp/err.txt" || fail "message: $(cat "$tmp/err.txt")"
[ ! -e "$tmp/bad" ] || fail "output folder created for bad input"

"$talus" run "$here/small.toml" --out "$tmp/ok" --threads 2 --quiet --set pairs[0].friction=0.25 || fail "good run rc $?"
for f in scenario.toml summary.json run.log particles.pvd particles_000000.vtp particles_000002.vtp walls.pvd; do
  [ -s "$tmp/ok/$f" ] || fail "missing $f"
done
grep -q "friction = 0.25" "$tmp/ok/scenario.toml" || fail "--set not echoed in scenario.toml"
grep -q "skin_m" "$tmp/ok/scenario.toml" || fail "computed default skin not echoed"
for k in n_particles n_spheres steps sim_time_s wall_time_s sphere_steps_per_s kinetic_energy_j total_mass_kg lost_mass_kg talus_version; do
  grep -q "\"$k\"" "$tmp/ok/summary.json" || fail "summary lacks $k"
done
ls "$tmp/ok" | grep -q '\.tmp$' && fail "temporary files left behind"
/usr/bin/python3 "$here/../io/check_vtk.py" "$tmp/ok" || fail "VTK check"
# A run that blows up stops with a reason and advice, and leaves a readable folder (exit 3).
"$talus" run "$here/small.toml" --out "$tmp/fault" --quiet --set "particles.list[0].velocity_mps=[0.0, 0.0, -20.0]" \
  --set time.expected_max_speed_mps=0.01 --set limits.max_overlap_ratio=0.05 2> "$tmp/fault.txt"; rc=$?
[ $rc -eq 3 ] || fail "physics fault exit code $rc, expected 3"
grep -q '"end_reason": "physics_fault"' "$tmp/fault/summary.json" || fail "summary end_reason"
grep -q "overlap .* exceeds the limit 0.05 (limits.max_overlap_ratio)" "$tmp/fault/run.log" || fail "fault message: $(cat "$tmp/fault/run.log")"
# At 18 m/s this soft rock's own Hertz overlap passes 0.05 of the radius in 4 steps of 71: the
# advice names the material, not the step.
grep -q "the material is too soft for this impact: Hertz theory gives this overlap to an impact at 18.* m/s" \
  "$tmp/fault/run.log" || fail "fault advice: $(cat "$tmp/fault/run.log")"
# A step of 1.5e-4 s against a contact of 6.8e-4 s overshoots: the advice is the step.
"$talus" run "$here/small.toml" --out "$tmp/fault_dt" --quiet --set "particles.list[0].velocity_mps=[0.0, 0.0, -20.0]" \
  --set time.dt_s=1.5e-4 --set time.expected_max_speed_mps=0.001 --set limits.max_overlap_ratio=0.05 2> /dev/null
grep -q "the time step is too large for this impact: at .* m/s the Hertz contact lasts .* s, so reduce time.dt_s" \
  "$tmp/fault_dt/run.log" || fail "fault advice (dt): $(cat "$tmp/fault_dt/run.log")"
# With the default limit (1: the overlap has no meaning beyond) the same impact runs to its end,
# and its deep overlaps (0.27 of the radius) are a warning in run.log and counts in summary.json.
"$talus" run "$here/small.toml" --out "$tmp/deep" --quiet --set "particles.list[0].velocity_mps=[0.0, 0.0, -20.0]" \
  --set time.expected_max_speed_mps=0.01 || fail "deep-overlap run rc $?"
grep -q "warning: deep overlaps: the deepest 0.2[0-9]* of the smaller radius at t = .* between particle 0 and wall 'floor'" \
  "$tmp/deep/run.log" || fail "deep-overlap warning: $(cat "$tmp/deep/run.log")"
/usr/bin/python3 - "$tmp/deep/summary.json" <<'PY' || fail "deep-overlap summary"
import json, sys
s = json.load(open(sys.argv[1]))
assert 0.25 < s["deep_overlap_largest_ratio"] < 0.5, s["deep_overlap_largest_ratio"]
assert s["deep_overlap_steps_over_025"] > 0 and s["deep_overlap_steps_over_01"] >= s["deep_overlap_steps_over_025"], s
assert s["deep_overlap_contacts_over_01"] >= s["deep_overlap_steps_over_01"], s
assert s["end_reason"] == "end_time", s["end_reason"]
PY
# [analysis] with a flow direction and a toe, no [flume]: the front, the runout (none here:
# one layer) and the profile, measured from the toe along the direction.
"$talus" run "$here/small.toml" --out "$tmp/an" --quiet --set 'analysis.flow_direction=[1.0, 0.0, 0.0]' \
  --set 'analysis.toe_m=[-0.2, 0.0, 0.0]' --set time.end_time_s=0.3 || fail "analysis run rc $?"
[ -s "$tmp/an/deposition_profile.csv" ] || fail "no deposition profile"
/usr/bin/python3 - "$tmp/an/summary.json" "$tmp/an/deposition_profile.csv" <<'PY' || fail "analysis summary"
import csv, json, sys
s = json.load(open(sys.argv[1]))
assert "runout_m" in s and s["max_runout_m"] is not None, s
# The farthest sphere's front, from the toe at x = -0.2 m: the spheres lie within x in [-0.2, 0.2].
assert 0.2 < s["max_runout_m"] < 0.45, s["max_runout_m"]
rows = [r for r in csv.reader(l for l in open(sys.argv[2]) if not l.startswith("#"))][1:]
assert any(float(r[2]) > 0 for r in rows), "an empty profile"
PY
# Clumps: clump files next to the spheres', consistent with rigid-body motion.
"$talus" run "$here/clumps.toml" --out "$tmp/clumps" --quiet || fail "clump run rc $?"
for f in clumps.pvd clumps_000000.vtp clumps_000002.vtp clumps.csv; do
  [ -s "$tmp/clumps/$f" ] || fail "missing $f"
done
grep -q "clump 'rock': 5 spheres; against its ellipsoid" "$tmp/clumps/run.log" || fail "shape report missing"
grep -q '"n_clumps": 70' "$tmp/clumps/summary.json" || fail "n_clumps"
/usr/bin/python3 "$here/../io/check_clumps_vtk.py" "$tmp/clumps" || fail "clump VTK check"
# The LIGGGHTS-dump converter: every sphere, each with its clump's mass (the multisphere
# convention), so the per-body masses summed once add up to the run's total mass.
/usr/bin/python3 "$here/../../tools/talus_to_liggghts_dump.py" "$tmp/clumps" "$tmp/clumps.dump" > /dev/null || fail "dump converter"
/usr/bin/python3 - "$tmp/clumps.dump" "$tmp/clumps/summary.json" <<'PY' || fail "dump converter content"
import json, sys
lines = open(sys.argv[1]).read().split("\n")
k = lines.index("ITEM: ATOMS id type mol x y z vx vy vz radius mass")
rows = [l.split() for l in lines[k + 1:] if l.strip()]
s = json.load(open(sys.argv[2]))
assert len(rows) == s["n_spheres"], (len(rows), s["n_spheres"])
body = {r[2]: float(r[10]) for r in rows}
assert len(body) == s["n_clumps"], len(body)
assert abs(sum(body.values()) - s["total_mass_kg"]) < 1e-6 * s["total_mass_kg"], sum(body.values())
PY
# The flume generator with its hinged gate: geometry as STL, walls turning in the VTK frames.
"$talus" run "$here/flume.toml" --out "$tmp/flume" --quiet || fail "flume run rc $?"
for f in flume.stl walls.pvd walls_000002.vtp deposition_profile.csv deposition_map.csv; do [ -s "$tmp/flume/$f" ] || fail "missing $f"; done
for k in runout_m max_runout_m deposit_mass_kg mass_on_slope_kg mass_on_floor_kg; do
  grep -q "\"$k\"" "$tmp/flume/summary.json" || fail "flume summary lacks $k"
done
grep -q "release box foot at H = 0.4" "$tmp/flume/run.log" || fail "flume log line: $(cat "$tmp/flume/run.log")"
grep -q '"n_particles": 200' "$tmp/flume/summary.json" || fail "flume particles"
/usr/bin/python3 "$here/../io/check_walls_vtk.py" "$tmp/flume" 7 || fail "walls VTK check"
# No scenario: the paper's base case (here cut down to 2 kg and a few steps).
"$talus" run --out "$tmp/base" --quiet --set insert[0].mass_kg=2 --set run.settle_max_s=0.01 --set run.max_time_s=0.01 \
  || fail "base case rc $?"
grep -q '"scenario": "examples/06_paper_base/scenario.toml (built in)"' "$tmp/base/summary.json" || fail "base case name"
grep -q "runout" "$tmp/base/run.log" || fail "base case prints no runout"
grep -q "box_foot_height_m = 0.8" "$tmp/base/scenario.toml" || fail "base case scenario not echoed"
# talus check: counts and estimates, nothing written.
"$talus" check "$here/clumps.toml" > "$tmp/check.txt" || fail "check rc $?"
grep -q "particles        70 (70 clumps, 0 free spheres), 390 spheres in all" "$tmp/check.txt" || fail "check: $(cat "$tmp/check.txt")"
grep -q "wall time        about" "$tmp/check.txt" || fail "check: no estimate"
"$talus" check "$here/bad.toml" 2> /dev/null; [ $? -eq 2 ] || fail "check of a bad scenario must exit 2"
# An index of more digits than any array has elements (found by fuzzing the study file).
"$talus" check "$here/small.toml" --set "pairs[99999999999999999999999].friction=0.3" 2> "$tmp/idx.txt"; rc=$?
[ $rc -eq 2 ] && grep -q "'pairs' has no element 99999999999999999999999" "$tmp/idx.txt" || fail "huge index: rc $rc: $(cat "$tmp/idx.txt")"
# Ctrl-C: the run stops after the current frame with a complete, readable folder.
"$talus" run "$here/small.toml" --out "$tmp/int" --quiet --set time.end_time_s=1000 --set time.output_interval_s=0.01 &
pid=$!; sleep 3; kill -INT $pid; wait $pid; rc=$?
[ $rc -eq 130 ] || fail "interrupted run exit code $rc, expected 130"
grep -q '"end_reason": "interrupted"' "$tmp/int/summary.json" || fail "interrupted end_reason"
ls "$tmp/int" | grep -q '\.tmp$' && fail "temporary files left after interrupt"
/usr/bin/python3 "$here/../io/check_vtk.py" "$tmp/int" || fail "VTK after interrupt"
echo PASS
