#!/bin/bash
# A rank that stops answering without dying (here: SIGSTOP) must not leave the others waiting
# for ever: with TALUS_RANK_TIMEOUT_S=3 the job ends within seconds, non-zero, and run.log
# says why. (A rank that dies, mpirun itself stops the job.) A timeout that is not a number of
# seconds is said in run.log, and the run goes on with the default.
set -u
talus=$1; examples=$(cd "$(dirname "$0")/../../examples" && pwd); tmp=$(mktemp -d)
fail() { echo "FAIL: $*"; exit 1; }
TALUS_RANK_TIMEOUT_S=3 mpirun --allow-run-as-root --oversubscribe -x OMP_NUM_THREADS=1 -x TALUS_RANK_TIMEOUT_S -np 2 \
  "$talus" run "$examples/04_flume_mesh/scenario.toml" --out "$tmp/run" --quiet --threads 1 > "$tmp/out.txt" 2>&1 &
job=$!
trap 'kill -9 $job 2>/dev/null; pkill -9 -f -- "--out $tmp/run" 2>/dev/null; rm -rf "$tmp"' EXIT
# Wait for the ranks to step (run.log names them), then stop rank 1.
for _ in $(seq 1 300); do grep -q "^ranks: 2" "$tmp/run/run.log" 2>/dev/null && break; sleep 0.2; done
grep -q "^ranks: 2" "$tmp/run/run.log" || fail "the ranks did not start"
stopped=""
for p in $(pgrep -f -- "--out $tmp/run"); do
  [ -r /proc/$p/environ ] || continue
  r=$(tr '\0' '\n' < /proc/$p/environ | sed -n 's/^OMPI_COMM_WORLD_RANK=//p')
  [ "$r" = 1 ] && kill -STOP "$p" && stopped=$p
done
[ -n "$stopped" ] || fail "no rank 1 to stop"
start=$(date +%s)
for _ in $(seq 1 300); do kill -0 $job 2>/dev/null || break; sleep 0.1; done
kill -0 $job 2>/dev/null && fail "the job still runs $(( $(date +%s) - start )) s after rank 1 stopped"
wait $job; rc=$?
[ $rc -ne 0 ] || fail "the job ended with status 0"
grep -q "^error: no progress for" "$tmp/run/run.log" || fail "run.log does not say why: $(tail -2 "$tmp/run/run.log")"
ended=$(( $(date +%s) - start ))
TALUS_RANK_TIMEOUT_S=soon mpirun --allow-run-as-root --oversubscribe -x OMP_NUM_THREADS=1 -x TALUS_RANK_TIMEOUT_S -np 2 \
  "$talus" run "$examples/04_flume_mesh/scenario.toml" --out "$tmp/bad" --quiet --threads 1 --set time.end_time_s=0.01 \
  || fail "a bad TALUS_RANK_TIMEOUT_S stopped the run"
grep -q "^warning: TALUS_RANK_TIMEOUT_S = 'soon' is not a number of seconds > 0: the ranks wait 600 s" "$tmp/bad/run.log" \
  || fail "no warning for TALUS_RANK_TIMEOUT_S=soon"
echo "PASS: the job ended $ended s after rank 1 stopped (status $rc), run.log says why; a bad timeout is warned of"
