#!/bin/bash
# The run folder (run/run_folder.hpp, io/folder_lock.hpp): one writer per folder, the
# manifest, the declared summary keys.
#  - a second `talus run` (or a --resume) into a folder a run is writing is refused, naming the
#    holder, and the first run completes untouched (its state hash that of the same run alone);
#  - a run killed outright (SIGKILL) leaves no lock behind: a new run or a resume goes ahead;
#  - manifest.json lists the files that are there, the flume as built and the end reasons;
#  - every key summary.json holds is declared (docs/run_folder.md, `talus keys --run-folder`).
set -uo pipefail
talus=$(readlink -f "${1:?usage: test_run_folder.sh TALUS}")
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
hash_of() { sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }

# A run of a few seconds: the small flume released and filmed (as tests/run/test_camera.sh).
slow=(--quiet --threads 1 --set 'run.mode="flume"' --set run.settle_max_s=0.2 --set run.max_time_s=0.6
      --set insert[0].count=150 --set camera.enabled=true --set 'camera.depth="width"' --set camera.fps=250
      --set pairs[0].rolling_friction=0.1 --set pairs[1].rolling_friction=0.1)
"$talus" run "$here/flume.toml" --out "$tmp/alone" "${slow[@]}" || fail "the run alone: exit $?"

"$talus" run "$here/flume.toml" --out "$tmp/x" "${slow[@]}" & first=$!
for _ in $(seq 1 400); do [ -s "$tmp/x/manifest.json" ] && break; sleep 0.05; done
[ -s "$tmp/x/manifest.json" ] || fail "the first run wrote no manifest.json"
"$talus" run "$here/small.toml" --out "$tmp/x" --quiet 2> "$tmp/second.err"; rc=$?
[ $rc -eq 2 ] || fail "a second run into a folder being written: exit $rc (want 2): $(cat "$tmp/second.err")"
grep -q "is being written by another talus process (pid $first on " "$tmp/second.err" \
  || fail "the refusal does not name the holder: $(cat "$tmp/second.err")"
"$talus" run --resume "$tmp/x" 2> "$tmp/resume.err"; rc=$?
[ $rc -eq 2 ] && grep -q "pid $first" "$tmp/resume.err" || fail "a resume of a folder being written: exit $rc: $(cat "$tmp/resume.err")"
wait $first || fail "the first run, beside the refused ones: exit $?"
[ "$(hash_of "$tmp/x")" = "$(hash_of "$tmp/alone")" ] || fail "the first run's state differs from the same run alone"
grep -q '"end_reason": "at_rest"\|"end_reason": "max_time"' "$tmp/x/summary.json" || fail "the first run's summary: $(grep end_reason "$tmp/x/summary.json")"

# The manifest: parseable, the files that are there, the flume as built, the end reasons.
/usr/bin/python3 - "$tmp/x" "$here/flume.toml" <<'PY' || fail "manifest.json"
import json, os, re, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
assert m["format"] == "talus run folder" and m["state"] == "ended", m
assert m["end_reason"] in m["end_reasons"] and m["end_reasons"][m["end_reason"]]["complete"], m["end_reason"]
assert m["run_mode"] == "flume" and m["flume"]["slope_angle_deg"] > 0, m["flume"]
# The flume as built is the scenario's (the resolved scenario.toml says the same angle).
angle = re.search(r"^slope_angle_deg = (\S+)", open(os.path.join(d, "scenario.toml")).read(), re.M)
assert angle and abs(float(angle.group(1)) - m["flume"]["slope_angle_deg"]) < 1e-12, (angle, m["flume"])
listed = {f["name"] for f in m["files"]}
for f in os.listdir(d):
    if f.startswith(".") or f.endswith(".tmp"):
        continue
    series = re.sub(r"_\d{6}\.vtp$", "_NNNNNN.vtp", f)
    assert series in listed, (f, sorted(listed))
for f in m["files"]:
    if "NNNNNN" not in f["name"]:
        assert os.path.exists(os.path.join(d, f["name"])), f
    else:
        n = len([g for g in os.listdir(d) if re.fullmatch(f["name"].replace("NNNNNN", r"\d{6}"), g)])
        assert n == f["count"], (f, n)
PY

# Every key of every summary is declared (a flume with the camera has the most).
"$talus" keys --run-folder > "$tmp/run_folder.md" || fail "talus keys --run-folder: exit $?"
/usr/bin/python3 - "$tmp/run_folder.md" "$tmp/x/summary.json" "$tmp/alone/summary.json" <<'PY' || fail "undeclared summary keys"
import json, re, sys
declared = set(re.findall(r"^\| `([a-z_0-9]+)` \|", open(sys.argv[1]).read(), re.M))
for f in sys.argv[2:]:
    missing = [k for k in json.load(open(f)) if k not in declared]
    assert not missing, (f, missing)
PY

# Killed outright: the kernel drops the lock; the next run into the folder goes ahead.
"$talus" run "$here/flume.toml" --out "$tmp/k" "${slow[@]}" & pid=$!
for _ in $(seq 1 400); do [ -s "$tmp/k/manifest.json" ] && break; sleep 0.05; done
kill -9 $pid; wait $pid 2>/dev/null
grep -q "pid $pid" "$tmp/k/.talus.lock" || fail "the lock file does not say who held it: $(cat "$tmp/k/.talus.lock")"
"$talus" run "$here/small.toml" --out "$tmp/k" --quiet || fail "a run into the folder of a killed run: exit $?"
echo "PASS: one writer per folder (a second run and a resume refused, the first untouched), manifest, summary keys"
