#!/bin/bash
# `talus study` end to end on the small flume (study/study.hpp): a 2 × 2 matrix with 2 seeds
# and a sweep point whose runs fail (a time step the build refuses): results.csv has a row per
# run with the varied values, the failed runs recorded with their exit code while the others
# finish, summary.csv a row per point; measured results (a run's own profile: error 0, rank 1),
# a sweep value equal to the base run once, the figures; 2 MPI ranks give the local study's
# results; a study killed outright (SIGKILL to it and its runs) and started again does not redo
# the runs that had completed and ends with the same results.csv (wall times aside) as the
# uninterrupted one; Ctrl-C checkpoints the runs, which resume to the same results; runs of
# another scenario under the same names are refused; --dry-run lists the runs, and over a
# begun study where each stands.
set -u
talus=$(readlink -f "$1"); here=$(cd "$(dirname "$0")" && pwd); tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# The small flume every study here runs (a study's `set`).
small=$(cat <<'TOML'
set = ['run.mode="flume"', "run.settle_max_s=0.2", "run.max_time_s=1.5", "insert[0].count=60", "output.vtk=false",
       "pairs[0].rolling_friction=0.1", "pairs[1].rolling_friction=0.1"]
TOML
)
cat > "$tmp/s.toml" <<TOML
base = "$here/flume.toml"
seeds = 2
seed_keys = ["insert[0].seed"]
$small
processes = 2
[matrix]
"pairs[0].friction" = [0.3, 0.6]
"materials.rock.youngs_modulus_pa" = [5e7, 1e8]
[[sweep]]
key = "time.dt_s"
values = [1e-3]
TOML
"$talus" study "$tmp/s.toml" --dry-run > "$tmp/dry.txt" || fail "dry run rc $?"
grep -q "10 rows (5 points × seeds), 10 runs" "$tmp/dry.txt" || fail "dry run: $(head -1 "$tmp/dry.txt")"
"$talus" study "$tmp/s.toml" --out "$tmp/a" --quiet; rc=$?
[ $rc -eq 4 ] || fail "a study with failed runs: exit $rc, not 4"
/usr/bin/python3 - "$tmp/a" <<'PY' || fail "results checks"
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/results.csv")))
assert len(rows) == 10, len(rows)
ok = [r for r in rows if r["exit_code"] == "0"]
bad = [r for r in rows if r["exit_code"] != "0"]
assert len(ok) == 8 and len(bad) == 2, ([r["exit_code"] for r in rows])
assert all(r["end_reason"] in ("at_rest", "max_time") for r in ok), [r["end_reason"] for r in ok]
assert all(r["exit_code"] == "2" and r["time.dt_s"] == "0.001" for r in bad), bad
combos = {(r["pairs[0].friction"], r["materials.rock.youngs_modulus_pa"], r["seed"]) for r in ok}
assert combos == {(f, e, s) for f in ("0.3", "0.6") for e in ("50000000", "100000000") for s in ("1", "2")}, combos
assert len({r["state_hash"] for r in ok}) == 8, "every run its own state"
summ = list(csv.DictReader(open(f"{d}/summary.csv")))
assert [s["runs_complete"] for s in summ] == ["2", "2", "2", "2", "0"], [s["runs_complete"] for s in summ]
for s in summ[:4]:
    assert float(s["max_runout_m_min"]) <= float(s["max_runout_m_mean"]) <= float(s["max_runout_m_max"]), s
    assert float(s["floor_centroid_m_min"]) <= float(s["floor_centroid_m_mean"]) <= float(s["floor_centroid_m_max"]), s
# The deposit's centroid on the floor lies between the toe and the farthest particle at rest.
assert all(0 <= float(r["floor_centroid_m"]) < float(r["max_runout_m"]) for r in ok), [(r["floor_centroid_m"], r["max_runout_m"]) for r in ok]
assert all(r["floor_centroid_m"] == "" for r in bad), bad
PY
# Measured results (here: one run's own profile and maximum runout, so that its point must
# agree exactly and rank first), a sweep value that is the base's (run once), and the same
# study over 2 MPI ranks: the same results.csv, wall times aside.
run0="$tmp/a/runs/p000_youngs_modulus_pa=50000000_friction=0.3_seed=1"
/usr/bin/python3 - "$run0" "$tmp" <<'PY' || fail "making the measured profile"
import csv, json, sys
run, tmp = sys.argv[1:3]
rows = [r for r in csv.reader(open(f"{run}/deposition_profile.csv")) if r and not r[0].startswith("#")]
with open(f"{tmp}/measured.csv", "w") as f:
    f.write("x_m,height_m\n")
    for r in rows[1:]:
        f.write(f"{r[0]},{r[2]}\n")
s = json.load(open(f"{run}/summary.json"))
open(f"{tmp}/max_runout.txt", "w").write(repr(s["max_runout_m"]))
PY
cat > "$tmp/m.toml" <<TOML
base = "$here/flume.toml"
seeds = 1
seed_keys = ["insert[0].seed"]
set = ['run.mode="flume"', "run.settle_max_s=0.2", "run.max_time_s=1.5", "insert[0].count=60", "output.vtk=false",
       "pairs[0].rolling_friction=0.1", "pairs[1].rolling_friction=0.1", "materials.rock.youngs_modulus_pa=5e7",
       "pairs[0].friction=0.3"]
[[sweep]]
key = "pairs[0].friction"
values = [0.6, 0.3]
[[sweep]]
key = "materials.rock.youngs_modulus_pa"
values = [5e7]
[[measured]]
label = "run p000 itself"
max_runout_m = $(cat "$tmp/max_runout.txt")
profile = "measured.csv"
TOML
"$talus" study "$tmp/m.toml" --out "$tmp/m" --processes 1 2> "$tmp/m.err"; rc=$?
[ $rc -eq 0 ] || fail "measured study: exit $rc: $(cat "$tmp/m.err")"
[ "$(ls -d "$tmp"/m/runs/*/ | wc -l)" -eq 2 ] || fail "a sweep value that is the base's was run again: $(ls "$tmp/m/runs")"
grep -q "1. pairs\[0\].friction = 0.3: profile RMSE 0.0000 m, overlap 1.000" "$tmp/m.err" || fail "ranking: $(cat "$tmp/m.err")"
/usr/bin/python3 - "$tmp/m" "$tmp/a" <<'PY' || fail "measured checks"
import csv, sys
m, a = sys.argv[1:3]
rows = list(csv.DictReader(open(f"{m}/results.csv")))
assert len(rows) == 3, len(rows)
same = [r for r in rows if r["pairs[0].friction"] == "0.3"][0]
other = [r for r in rows if r["pairs[0].friction"] == "0.6"][0]
base = [r for r in rows if r["group"] == "materials.rock.youngs_modulus_pa"][0]
ref = [r for r in csv.DictReader(open(f"{a}/results.csv")) if r["run"].startswith("p000_") and r["seed"] == "1"][0]
assert same["state_hash"] == ref["state_hash"], "the same scenario, another state"
assert float(same["profile_rmse_m"]) == 0 and float(same["profile_overlap"]) == 1 and float(same["max_runout_error_m"]) == 0, same
assert float(other["profile_rmse_m"]) > 0 and float(other["profile_overlap"]) < 1, other
assert base["run"] == same["run"], "the base value's run is not shared"
summ = {s["point"]: s for s in csv.DictReader(open(f"{m}/summary.csv"))}
assert summ["1"]["rank_in_group"] == "1" and summ["0"]["rank_in_group"] == "2", summ
# One seed: a mean, and no spread (an empty sd, not 0).
assert all(s["runs_complete"] == "1" and s["max_runout_m_mean"] and s["max_runout_m_std"] == "" for s in summ.values()), summ
PY
# The study's figures and table (talus plot DIR).
"$talus" plot "$tmp/m" > "$tmp/plot.txt" 2>&1 || fail "talus plot of a study: $(cat "$tmp/plot.txt")"
for f in sweep_0.png sweep_1.png summary.md; do
  [ -s "$tmp/m/figures/$f" ] || fail "talus plot of a study: no $f ($(cat "$tmp/plot.txt"))"
done
[ "$(grep -c '^| [0-9]' "$tmp/m/figures/summary.md")" -eq 3 ] || fail "summary.md: $(cat "$tmp/m/figures/summary.md")"
grep -q "(one run)" "$tmp/m/figures/summary.md" && ! grep -q "± 0.000" "$tmp/m/figures/summary.md" || fail "summary.md shows a spread of one run: $(cat "$tmp/m/figures/summary.md")"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
# MPI's part needs a talus built with it and an mpirun that can start two processes here.
if command -v mpirun > /dev/null && ldd "$talus" | grep -q libmpi \
   && timeout 60 mpirun -np 2 --oversubscribe --bind-to none true > "$tmp/probe.txt" 2>&1; then
  ASAN_OPTIONS=detect_leaks=0 timeout 300 mpirun -np 2 --oversubscribe --bind-to none "$talus" study "$tmp/m.toml" \
      --out "$tmp/mpi" --processes 1 2> "$tmp/mpi.err"; rc=$?
  [ $rc -eq 0 ] || fail "2 MPI ranks: exit $rc: $(tail -20 "$tmp/mpi.err")"
  grep -q "(rank 1)" "$tmp/mpi.err" || fail "rank 1 ran nothing: $(cat "$tmp/mpi.err")"
  /usr/bin/python3 - "$tmp/m/results.csv" "$tmp/mpi/results.csv" <<'PY' || fail "2 MPI ranks: results.csv differs from the local study's"
import csv, sys
a, b = ([{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
assert a == b, [(x, y) for x, y in zip(a, b) if x != y][:2]
PY
  cmp -s "$tmp/m/summary.csv" "$tmp/mpi/summary.csv" || fail "2 MPI ranks: summary.csv differs"
  # Each rank its own disk (another working folder, a relative --out): rank 0 gathers the runs' files.
  mkdir -p "$tmp/r0" "$tmp/r1"
  ASAN_OPTIONS=detect_leaks=0 timeout 300 mpirun --oversubscribe --bind-to none \
      -np 1 --wdir "$tmp/r0" "$talus" study "$tmp/m.toml" --out out --processes 1 : \
      -np 1 --wdir "$tmp/r1" "$talus" study "$tmp/m.toml" --out out --processes 1 2> "$tmp/mpi2.err"; rc=$?
  [ $rc -eq 0 ] || fail "2 MPI ranks on their own disks: exit $rc: $(tail -20 "$tmp/mpi2.err")"
  [ -n "$(ls "$tmp/r1/out/runs" 2>/dev/null)" ] || fail "rank 1 ran nothing in its own folder"
  cmp -s "$tmp/m/summary.csv" "$tmp/r0/out/summary.csv" || fail "2 MPI ranks on their own disks: rank 0's summary.csv differs"
  for f in "$tmp"/r1/out/runs/*/summary.json; do
    cmp -s "$f" "$tmp/r0/out/runs/${f#$tmp/r1/out/runs/}" || fail "rank 0 did not gather $f"
  done
  # Ranks that read other studies: refused on every rank before anything runs.
  sed 's/values = \[0.6, 0.3\]/values = [0.6, 0.4]/' "$tmp/m.toml" > "$tmp/m_other.toml"
  ASAN_OPTIONS=detect_leaks=0 timeout 120 mpirun --oversubscribe --bind-to none \
      -np 1 "$talus" study "$tmp/m.toml" --out "$tmp/mix" : -np 1 "$talus" study "$tmp/m_other.toml" --out "$tmp/mix" \
      2> "$tmp/mix.err"; rc=$?
  [ $rc -ne 0 ] && grep -q "lists other runs here than on rank 0" "$tmp/mix.err" || fail "mismatched ranks: rc $rc: $(tail -5 "$tmp/mix.err")"
  [ -e "$tmp/mix/runs" ] && fail "mismatched ranks started runs"
else
  echo "note: talus built without MPI, or no mpirun that starts here ($(head -3 "$tmp/probe.txt" 2>/dev/null)): the 2-rank studies not run"
fi
# Killed outright once three runs are complete, then started again.
setsid "$talus" study "$tmp/s.toml" --out "$tmp/b" --quiet & pid=$!
for _ in $(seq 1 2400); do
  [ "$(ls "$tmp"/b/runs/*/summary.json 2>/dev/null | wc -l)" -ge 3 ] && break
  sleep 0.05
done
kill -9 -- -$pid 2>/dev/null; wait $pid 2>/dev/null
done_before=$(ls "$tmp"/b/runs/*/summary.json | wc -l)
[ "$done_before" -lt 10 ] || fail "the study ended before it was killed: nothing tested"
# Where the killed study stands (--dry-run over its folder): its complete runs and the rest.
"$talus" study "$tmp/s.toml" --out "$tmp/b" --dry-run > "$tmp/bdry.txt" || fail "dry run over a begun study: rc $?"
[ "$(grep -c ' complete: ' "$tmp/bdry.txt")" -eq "$done_before" ] && grep -q "^$done_before complete, 0 failed, " "$tmp/bdry.txt" \
  || fail "dry run over $done_before complete runs: $(grep -v 'at most' "$tmp/bdry.txt")"
stat -c '%n %Y.%y' "$tmp"/b/runs/*/summary.json | sort > "$tmp/before.txt"
"$talus" study "$tmp/s.toml" --out "$tmp/b" 2> "$tmp/b.err"; rc=$?
[ $rc -eq 4 ] || fail "restarted study: exit $rc: $(cat "$tmp/b.err")"
grep -q "runs complete and" "$tmp/b.err" || fail "the restarted study did not count the completed runs: $(head -3 "$tmp/b.err")"
while read -r f stamp; do
  [ "$(stat -c '%Y.%y' "$f")" = "$stamp" ] || fail "$f was run again"
done < "$tmp/before.txt"
/usr/bin/python3 - "$tmp/a/results.csv" "$tmp/b/results.csv" <<'PY' || fail "results differ after the restart"
import csv, sys
a, b = ([{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
assert a == b, [(x, y) for x, y in zip(a, b) if x != y][:2]
PY
# SIGKILL to the study alone (not its process group): its runs die with it (they get SIGTERM,
# checkpoint and stop), no `talus run` is left writing its folders, a second study into the
# folder is refused while the first holds it, and the restart ends with the results of the
# study never interrupted.
"$talus" study "$tmp/s.toml" --out "$tmp/f" --quiet & pid=$!
for _ in $(seq 1 2400); do
  [ "$(ls "$tmp"/f/runs/*/manifest.json 2>/dev/null | wc -l)" -ge 2 ] && break
  sleep 0.05
done
"$talus" study "$tmp/s.toml" --out "$tmp/f" 2> "$tmp/f2.err"; rc=$?
[ $rc -eq 2 ] && grep -q "is being written by another talus study (pid $pid " "$tmp/f2.err" \
  || fail "a second study into a folder being written: exit $rc: $(cat "$tmp/f2.err")"
kill -9 $pid; wait $pid 2>/dev/null
left=""
for _ in $(seq 1 100); do
  left=$(pgrep -f -- "--out $tmp/f/runs/" || true)
  [ -z "$left" ] && break
  sleep 0.05
done
[ -z "$left" ] || fail "runs left running 5 s after their study was killed: $(ps -o pid,args -p $left | tail -n +2)"
"$talus" study "$tmp/s.toml" --out "$tmp/f" --quiet; rc=$?
[ $rc -eq 4 ] || fail "the study restarted after SIGKILL: exit $rc"
/usr/bin/python3 - "$tmp/a/results.csv" "$tmp/f/results.csv" <<'PY' || fail "results differ after SIGKILL and restart"
import csv, sys
a, b = ([{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
assert a == b, [(x, y) for x, y in zip(a, b) if x != y][:2]
PY
# The same names with another scenario (here a shorter time limit in the study's set): the
# runs made before are not this study's; refused, nothing run or changed.
sed 's/run.max_time_s=1.5/run.max_time_s=1.4/' "$tmp/s.toml" > "$tmp/s2.toml"
"$talus" study "$tmp/s2.toml" --out "$tmp/b" 2> "$tmp/b2.err"; rc=$?
[ $rc -eq 2 ] || fail "a study over runs of another scenario: exit $rc, not 2: $(tail -2 "$tmp/b2.err")"
grep -q "summary.json is of another scenario" "$tmp/b2.err" && grep -q "runs in .* are not this study's" "$tmp/b2.err" \
  || fail "runs of another scenario: $(cat "$tmp/b2.err")"
while read -r f stamp; do [ "$(stat -c '%Y.%y' "$f")" = "$stamp" ] || fail "$f was run again by the refused study"; done < "$tmp/before.txt"
"$talus" study "$tmp/s2.toml" --out "$tmp/b" --dry-run | grep -q "runs in .* are not this study's" || fail "the dry run did not name the runs of another scenario"
# Ctrl-C mid-run (runs of a few seconds: a smaller time step): the running runs stop with
# checkpoints, another scenario is refused on those runs, and the study started again resumes
# them (their checkpoints' checksum, after the build, must be the study's own) and ends with
# the results of the study never interrupted.
sed -e 's/"output.vtk=false",/"output.vtk=false", "time.dt_s=2e-6",/' -e '/^\[matrix\]/,$d' "$tmp/s.toml" > "$tmp/long.toml"
printf '[[sweep]]\nkey = "pairs[0].friction"\nvalues = [0.3]\n' >> "$tmp/long.toml"
sed 's/run.max_time_s=1.5/run.max_time_s=1.4/' "$tmp/long.toml" > "$tmp/long2.toml"
"$talus" study "$tmp/long.toml" --out "$tmp/e" --quiet || fail "the study of longer runs: exit $?"
setsid "$talus" study "$tmp/long.toml" --out "$tmp/d" --quiet & pid=$!
for _ in $(seq 1 2400); do
  [ "$(ls -d "$tmp"/d/runs/*/scenario.toml 2>/dev/null | wc -l)" -ge 2 ] && break
  sleep 0.05
done
sleep 0.5
kill -INT $pid; wait $pid; rc=$?
[ $rc -eq 130 ] || fail "Ctrl-C to a study: exit $rc, not 130"
[ "$(ls "$tmp"/d/runs/*/checkpoint_*.tcp 2>/dev/null | wc -l)" -ge 1 ] || fail "Ctrl-C left no checkpoint: $(ls "$tmp"/d/runs/*)"
"$talus" study "$tmp/long2.toml" --out "$tmp/d" 2> "$tmp/d2.err"; rc=$?
[ $rc -eq 2 ] && grep -q "is of another scenario" "$tmp/d2.err" \
  || fail "checkpoints of another scenario: exit $rc: $(cat "$tmp/d2.err")"
"$talus" study "$tmp/long.toml" --out "$tmp/d" --quiet || fail "the study resumed after Ctrl-C: exit $?"
[ "$(grep -l "resumed" "$tmp"/d/runs/*/run.log | wc -l)" -ge 1 ] || fail "no run was resumed from its checkpoint"
/usr/bin/python3 - "$tmp/e/results.csv" "$tmp/d/results.csv" <<'PY' || fail "results differ after Ctrl-C and resume"
import csv, sys
a, b = ([{k: v for k, v in r.items() if k != "wall_time_s"} for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
assert len(a) == 2 and a == b, [(x, y) for x, y in zip(a, b) if x != y][:2]
PY
# A bad study file: its line and key, exit 2, nothing run.
printf 'seeds = 0\nbogus = 1\n' > "$tmp/bad.toml"
"$talus" study "$tmp/bad.toml" --out "$tmp/c" 2> "$tmp/c.err"; [ $? -eq 2 ] || fail "bad study: not exit 2"
grep -q "bad.toml:1: seeds" "$tmp/c.err" && grep -q "bad.toml:2: unknown key 'bogus'" "$tmp/c.err" || fail "bad study: $(cat "$tmp/c.err")"
[ -e "$tmp/c" ] && fail "a bad study created its folder"
# A [[measured]] that cannot be used: each mistake named with its line.
printf 'x_m,height_m\n0.0,0.1\n0.5,0.2\n0.4,0.0\n' > "$tmp/back.csv"
cat > "$tmp/meas_bad.toml" <<TOML
[[sweep]]
key = "pairs[0].friction"
values = [0.3]
[[measured]]
where = { "pairs[1].friction" = 0.3 }
profile = "back.csv"
colour = "red"
[[measured]]
label = "nothing measured"
TOML
"$talus" study "$tmp/meas_bad.toml" --dry-run > /dev/null 2> "$tmp/mb.err"; [ $? -eq 2 ] || fail "bad [[measured]]: not exit 2"
for m in "meas_bad.toml:5: \[\[measured\]\] where: 'pairs\[1\].friction' is not a key this study varies" \
         "back.csv:4: x = 0.4 m after 0.5 m: x must increase" "meas_bad.toml:7: unknown key 'measured\[0\].colour'" \
         "meas_bad.toml:8: a \[\[measured\]\] needs runout_m, max_runout_m or profile"; do
  grep -q "$m" "$tmp/mb.err" || fail "bad [[measured]]: no '$m' in: $(cat "$tmp/mb.err")"
done
# Cases: named sets of values on the base, run and written as points of the group "case"; a case
# with the values of a matrix point of the first study gives that run's state.
cat > "$tmp/cases.toml" <<TOML
base = "$here/flume.toml"
seeds = 1
seed_keys = ["insert[0].seed"]
$small
[[case]]
label = "as p000"
set = ["materials.rock.youngs_modulus_pa=5e7", "pairs[0].friction=0.3"]
[[case]]
label = "stiff and rough"
set = ["materials.rock.youngs_modulus_pa=1e8", "pairs[0].friction=0.6"]
TOML
"$talus" study "$tmp/cases.toml" --out "$tmp/cases" --quiet 2> "$tmp/cases.err" || fail "cases: $(cat "$tmp/cases.err")"
/usr/bin/python3 - "$tmp/cases" "$tmp/a" <<'PY' || fail "case checks"
import csv, sys
d, a = sys.argv[1:3]
rows = {r["case"]: r for r in csv.DictReader(open(f"{d}/results.csv"))}
ref = {r["run"]: r for r in csv.DictReader(open(f"{a}/results.csv"))}
assert set(rows) == {"as p000", "stiff and rough"}, rows.keys()
assert all(r["group"] == "case" and r["exit_code"] == "0" for r in rows.values()), rows
assert rows["as p000"]["state_hash"] == ref["p000_youngs_modulus_pa=50000000_friction=0.3_seed=1"]["state_hash"]
assert rows["stiff and rough"]["state_hash"] == ref["p003_youngs_modulus_pa=100000000_friction=0.6_seed=1"]["state_hash"]
assert rows["as p000"]["run"] == "p000_case=as_p000_seed=1", rows["as p000"]["run"]
PY
# Hostile sizes: a matrix of 20^4 points (refused before it is expanded), a profile that never ends.
/usr/bin/python3 -c "
v = ', '.join(str(0.3 + i * 0.001) for i in range(20))
print('[matrix]')
for k in ('pairs[0].friction', 'pairs[1].friction', 'pairs[0].restitution', 'pairs[1].restitution'): print(f'\"{k}\" = [{v}]')
print('[[measured]]\nprofile = \"/dev/zero\"')" > "$tmp/big.toml"
timeout 20 "$talus" study "$tmp/big.toml" --dry-run > /dev/null 2> "$tmp/big.err"; [ $? -eq 2 ] || fail "a 160,000-point study: not exit 2"
grep -q "a study is at most 100000 runs" "$tmp/big.err" && grep -q "profile: /dev/zero: a character device, not a regular file" "$tmp/big.err" || fail "$(cat "$tmp/big.err")"
echo PASS
