#!/bin/bash
# Checkpoints and --resume end to end (run/checkpoint.hpp): a run killed outright (SIGKILL) at
# a random moment and resumed ends with the same state hash and the same files, bit for bit,
# as the run never interrupted, also on another thread count; for free spheres (the small
# flume, camera on) and for clumps with the hinged gate (the base case, small). A truncated
# newest checkpoint is skipped for the one before. SIGTERM stops within a second with a
# checkpoint, exit 130 and a complete folder. A folder without checkpoints, a changed
# scenario and --resume with --set are refused; a complete run leaves no checkpoint behind; an
# output folder holding the scenario itself is refused before anything is written; the memory
# and disk guards, and a disk that fills during a run.
set -u
talus=$1; here=$(cd "$(dirname "$0")" && pwd); tmp=$(mktemp -d); trap 'kill -9 $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# Waits until DIR holds at least N checkpoints (at most 60 s).
wait_checkpoints() {
  for _ in $(seq 1 1200); do
    [ "$(ls "$1"/checkpoint_*.tcp 2>/dev/null | wc -l)" -ge "$2" ] && return 0
    sleep 0.05
  done
  fail "no checkpoint appeared in $1"
}
# The same outputs: every file of A in B with the same bytes (run.log, scenario.toml and the
# summary's timings aside), and no file more or less.
same_outputs() {
  local a=$1 b=$2
  diff <(cd "$a" && ls | grep -v '\.tcp$') <(cd "$b" && ls | grep -v '\.tcp$') || fail "$b: other files than $a"
  for f in $(cd "$a" && ls); do
    case $f in run.log|scenario.toml|summary.json) continue;; esac
    cmp -s "$a/$f" "$b/$f" || fail "$b/$f differs from $a/$f"
  done
  /usr/bin/python3 - "$a/summary.json" "$b/summary.json" <<'PY' || fail "$b/summary.json differs from $a's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for k in ("wall_time_s", "sphere_steps_per_s", "threads", "threads_min", "thread_changes", "peak_memory_mib", "checkpoints_written",
          "checkpoint_write_s", "checkpoint_bytes", "resumed_from",
          "scenario_hash"):  # the checkpointed run's scenario holds its checkpoint interval (as scenario.toml)
    a.pop(k, None); b.pop(k, None)
diff = [k for k in set(a) | set(b) if a.get(k) != b.get(k)]
assert not diff, [(k, a.get(k), b.get(k)) for k in diff]
PY
}
# Kills a run with SIGKILL once it has written N checkpoints, a random 0-0.3 s later.
kill_after() {
  wait_checkpoints "$1" "$2"
  sleep "0.$(printf '%02d' $((RANDOM % 30)))"
  kill -9 "$3" 2>/dev/null
  wait "$3" 2>/dev/null
}

spheres=("$here/flume.toml" --quiet --set 'run.mode="flume"' --set run.settle_max_s=0.2 --set run.max_time_s=4.0
         --set insert[0].count=150 --set camera.enabled=true --set camera.fps=250
         --set pairs[0].rolling_friction=0.1 --set pairs[1].rolling_friction=0.1)
clumps=(--quiet --set insert[0].mass_kg=3 --set run.settle_max_s=0.15 --set run.max_time_s=0.6)

# 1. Free spheres: uninterrupted on 2 threads; killed on 2, resumed on 1.
"$talus" run "${spheres[@]}" --out "$tmp/s_full" --threads 2 || fail "s_full rc $?"
ls "$tmp/s_full" | grep -q '\.tcp$' && fail "a complete run left its checkpoints"
"$talus" run "${spheres[@]}" --out "$tmp/s" --threads 2 --checkpoint-every 0.05 & pid=$!
kill_after "$tmp/s" 1 $pid
ls "$tmp/s" | grep -q summary.json && fail "the run ended before it was killed: nothing tested"
test -s "$tmp/s/run.log" || fail "a killed run left no run.log (it is kept current)"
"$talus" run --resume "$tmp/s" --threads 1 --quiet || fail "resume s rc $?"
grep -q "resumed" "$tmp/s/run.log" || fail "run.log does not say the run was resumed"
same_outputs "$tmp/s_full" "$tmp/s"

# 2. Clumps and the hinged gate: killed, the newest checkpoint truncated, resumed from the one
# before with the thread count changing between every slice of steps (the governor's path).
"$talus" run "${clumps[@]}" --out "$tmp/c_full" --threads 2 || fail "c_full rc $?"
"$talus" run "${clumps[@]}" --out "$tmp/c" --threads 2 --checkpoint-every 0.04 & pid=$!
kill_after "$tmp/c" 2 $pid
newest=$(ls "$tmp/c"/checkpoint_*.tcp | sort | tail -1)
head -c $(( $(stat -c %s "$newest") / 2 )) "$newest" > "$tmp/half" && mv "$tmp/half" "$newest"
TALUS_TEST_THREAD_CYCLE=1 "$talus" run --resume "$tmp/c" --threads 2 --quiet 2> "$tmp/c.err" || fail "resume c rc $?: $(cat "$tmp/c.err")"
grep -q "truncated.*skipped" "$tmp/c.err" || fail "the truncated checkpoint was not reported: $(cat "$tmp/c.err")"
same_outputs "$tmp/c_full" "$tmp/c"

# 3. SIGTERM: out within a second, with a checkpoint and a summary; resumed, the same run.
"$talus" run "${clumps[@]}" --out "$tmp/t" --threads 2 --set checkpoint.every_s=0.04 & pid=$!
wait_checkpoints "$tmp/t" 1
start=$(date +%s.%N); kill -TERM $pid; wait $pid; rc=$?; took=$(echo "$(date +%s.%N) - $start" | bc)
[ $rc -eq 130 ] || fail "SIGTERM: exit $rc, not 130"
/usr/bin/python3 -c "import sys; sys.exit(0 if float('$took') < 1.5 else 1)" || fail "SIGTERM took $took s"
grep -q '"end_reason": "interrupted"' "$tmp/t/summary.json" || fail "interrupted run: no summary saying so"
"$talus" run --resume "$tmp/t" --quiet || fail "resume t rc $?"
same_outputs "$tmp/c_full" "$tmp/t"

# 4. Refusals, exit 2 and a reason.
mkdir -p "$tmp/empty"
"$talus" run --resume "$tmp/empty" --quiet 2> "$tmp/e.err"; [ $? -eq 2 ] || fail "resume without checkpoints: not exit 2"
grep -q "no checkpoint" "$tmp/e.err" || fail "resume without checkpoints: $(cat "$tmp/e.err")"
"$talus" run --resume "$tmp/s" --set time.dt_s=1e-6 2> "$tmp/e.err"; [ $? -eq 2 ] || fail "resume with --set: not exit 2"
cp "$here/flume.toml" "$tmp/edit.toml"
"$talus" run "$tmp/edit.toml" "${spheres[@]:1}" --out "$tmp/e" --checkpoint-every 0.05 & pid=$!
kill_after "$tmp/e" 1 $pid
sed -i 's/^title = .*/title = "edited"/' "$tmp/edit.toml"
grep -q edited "$tmp/edit.toml" || echo 'title = "edited"' | cat - "$tmp/edit.toml" > "$tmp/x" && mv "$tmp/x" "$tmp/edit.toml"
"$talus" run --resume "$tmp/e" --quiet 2> "$tmp/e.err"; [ $? -eq 2 ] || fail "resume of an edited scenario: not exit 2"
grep -q "another scenario" "$tmp/e.err" || fail "edited scenario: $(cat "$tmp/e.err")"
# 5. The user's scenario named scenario.toml in the folder given as --out: refused, kept.
mkdir -p "$tmp/own" && cp "$here/flume.toml" "$tmp/own/scenario.toml"
"$talus" run "$tmp/own/scenario.toml" --out "$tmp/own" --quiet 2> "$tmp/e.err"; [ $? -eq 2 ] || fail "--out holding the scenario: not exit 2"
cmp -s "$here/flume.toml" "$tmp/own/scenario.toml" || fail "the user's scenario.toml was changed"
# 6. Resource guards: more memory asked for than there is, refused with the figures before
# anything is allocated; on a 300 KB tmpfs (where mount is allowed) a run that may write more
# is refused before anything is written, and one let through fills the disk and stops with
# exit 4, end_reason "error", its summary and no half-written file.
TALUS_MEMORY_LIMIT_BYTES=100000 "$talus" check "$here/flume.toml" 2> "$tmp/m.err"; [ $? -eq 2 ] || fail "memory guard: not exit 2"
grep -q "this machine has .* GB available" "$tmp/m.err" || fail "memory guard: $(cat "$tmp/m.err")"
mkdir -p "$tmp/tiny"
if mount -t tmpfs -o size=300k tmpfs "$tmp/tiny" 2>/dev/null; then
  trap 'umount "$tmp/tiny" 2>/dev/null; kill -9 $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
  "$talus" run "$here/flume.toml" --out "$tmp/tiny/a" --quiet 2> "$tmp/d.err"; [ $? -eq 2 ] || fail "disk guard: not exit 2"
  grep -q "MB free" "$tmp/d.err" || fail "disk guard: $(cat "$tmp/d.err")"
  [ -e "$tmp/tiny/a" ] && fail "disk guard: the folder was created"
  "$talus" run "$here/flume.toml" --out "$tmp/tiny/b" --quiet --skip-resource-check 2> /dev/null; rc=$?
  [ $rc -eq 4 ] || fail "full disk: exit $rc, not 4"
  grep -q '"end_reason": "error"' "$tmp/tiny/b/summary.json" || fail "full disk: no summary saying error"
  ls "$tmp/tiny/b" | grep -q '\.tmp$' && fail "full disk: a .tmp was left: $(ls "$tmp/tiny/b")"
  umount "$tmp/tiny"
else
  echo "(no tmpfs here: the disk guard and a full disk not tested)"
fi
echo PASS
