#!/bin/bash
# What the camera costs a user: the whole `talus run` of the paper's base case with the camera
# (500 fps, forces binned) and the snapshots' force chains, against the same run with both off,
# in alternating rounds (ABAB...) so a drift of the machine falls on both. Prints, per run, the
# stepping wall time from summary.json and the whole-process time, then the ratios.
#   bench/camera_overhead.sh build/talus [rounds=1] [extra talus args ...]
# KEEP=DIR keeps the runs' folders there (on1, off1, ...).
set -u
talus=$1; rounds=${2:-1}; shift; shift || true
if [ -n "${KEEP:-}" ]; then tmp=$KEEP; mkdir -p "$tmp"; else tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT; fi
printf "round,variant,process_s,wall_time_s,steps,state_hash,camera_frames\n"
for r in $(seq 1 "$rounds"); do
  for v in on off; do
    if [ $v = on ]; then set_args=(); else set_args=(--set camera.enabled=false --set output.contact_forces=false); fi
    t0=$(date +%s.%N)
    "$talus" run --out "$tmp/$v$r" --quiet "${set_args[@]}" "$@" || { echo "run $v$r failed"; exit 1; }
    t1=$(date +%s.%N)
    /usr/bin/python3 - "$tmp/$v$r/summary.json" "$r" "$v" "$t0" "$t1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]},{sys.argv[3]},{float(sys.argv[5]) - float(sys.argv[4]):.2f},{s['wall_time_s']:.2f},{s['steps']},{s['state_hash']},{s.get('camera_frames', 0)}")
PY
  done
done | tee "$tmp/rows.csv"
/usr/bin/python3 - "$tmp/rows.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
on = [r for r in rows if r[1] == "on"]; off = [r for r in rows if r[1] == "off"]
for k, name in ((2, "whole process"), (3, "stepping (summary wall_time_s)")):
    a = sum(float(r[k]) for r in on); b = sum(float(r[k]) for r in off)
    print(f"# {name}: camera on / off = {a / b:.4f} ({a:.1f} s / {b:.1f} s)")
print("# same state with and without the camera:", {r[5] for r in on} == {r[5] for r in off})
PY
