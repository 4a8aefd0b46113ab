#!/bin/bash
# `talus calibrate` end to end: shape on the example's rocks (files written, ratios in the
# paper's ranges, the TOML block usable as a scenario's overlay), one rebound evaluation on
# the built-in base case's rock (two postures), and bad input named by file, line and key.
set -u
talus=$1; here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$talus" calibrate shape "$src/examples/08_calibration/rocks.csv" --out "$tmp/shape" -q || fail "shape rc $?"
for f in shape_report.txt shape_trials.csv shape.toml; do test -s "$tmp/shape/$f" || fail "no $f"; done
grep -q "axis ratios a : b : c = 1 : 0.7" "$tmp/shape/shape_report.txt" || fail "ratios: $(cat "$tmp/shape/shape_report.txt")"
test "$(grep -c . "$tmp/shape/shape_trials.csv")" -eq 51 || fail "a row per rock"
# The block over the base case: the scenario takes its clump ratios and classes.
{ echo 'extends = "'"$src"'/examples/06_paper_base/scenario.toml"'; cat "$tmp/shape/shape.toml"; } > "$tmp/over.toml"
"$talus" check "$tmp/over.toml" > "$tmp/check.txt" 2>&1 || { cat "$tmp/check.txt"; fail "the shape block does not load"; }

cat > "$tmp/two.toml" <<'T'
[[rebound]]
onto = "board"
postures = 2
T
"$talus" calibrate rebound "$tmp/two.toml" --out "$tmp/reb" -q || fail "rebound rc $?"
test "$(grep -c '^0,board,0,' "$tmp/reb/rebound_trials.csv")" -eq 2 || fail "two trials: $(cat "$tmp/reb/rebound_trials.csv")"
grep -q 'restitution = 0.64' "$tmp/reb/rebound.toml" || fail "the scenario's e: $(cat "$tmp/reb/rebound.toml")"
# talus plot of a calibration's folder (tools/talusplot/calibration.py): its figure, a PNG.
"$talus" plot "$tmp/reb" > "$tmp/plot.txt" 2>&1 || fail "talus plot of a calibration: $(cat "$tmp/plot.txt")"
head -c 8 "$tmp/reb/figures/rebound.png" | od -An -c | grep -q "P   N   G" || fail "no rebound.png: $(cat "$tmp/plot.txt")"
"$talus" calibrate rebound "$tmp/two.toml" --out "$tmp/reb1" -q --threads 1 || fail "rebound 1 thread rc $?"
cmp -s "$tmp/reb/rebound_trials.csv" "$tmp/reb1/rebound_trials.csv" || fail "trials differ between thread counts"

# Six drops onto the board at 45°: every reading in the trials, the angle in the report; a
# level board's normal reading is its vertical one, a slope's exceeds it where a rock leaves it.
cat > "$tmp/slope.toml" <<'T'
[[rebound]]
onto = "board"
postures = 6
board_angle_deg = 45
reading = "normal_to_board"
T
"$talus" calibrate rebound "$tmp/slope.toml" --out "$tmp/slope" -q || fail "rebound at 45° rc $?"
grep -q 'inclined at 45°' "$tmp/slope/rebound_report.txt" || fail "no angle in the report: $(cat "$tmp/slope/rebound_report.txt")"
head -1 "$tmp/slope/rebound_trials.csv" | grep -q 'reading,board_angle_deg,centre_rise_m,lowest_point_rise_m,normal_rise_m' ||
  fail "trials' columns: $(head -1 "$tmp/slope/rebound_trials.csv")"
awk -F, 'NR > 1 && ($6 != $14 || $10 != "normal_to_board" || $11 != 45) { bad = 1 } END { exit bad }' \
  "$tmp/slope/rebound_trials.csv" || fail "rebound_m is not the normal reading: $(cat "$tmp/slope/rebound_trials.csv")"
awk -F, 'NR > 1 && $12 != $14 { bad = 1 } END { exit bad }' "$tmp/reb/rebound_trials.csv" ||
  fail "a level board's normal and vertical readings differ: $(cat "$tmp/reb/rebound_trials.csv")"
awk -F, 'NR > 1 && $14 > $12 + 0.001 { more = 1 } END { exit !more }' "$tmp/slope/rebound_trials.csv" ||
  fail "at 45° the normal rise should exceed the vertical one: $(cat "$tmp/slope/rebound_trials.csv")"
# A target the median meets over a wide range of e (two postures that do not rise from the
# 45° board at low e): the report says so with the range, not one exact-looking value.
cat > "$tmp/flat.toml" <<'T'
[[rebound]]
onto = "board"
postures = 2
board_angle_deg = 45
target_median_m = 0.0
tolerance_m = 0.0005
T
"$talus" calibrate rebound "$tmp/flat.toml" --out "$tmp/flat" -q || fail "flat median rc $?"
grep -q 'the median stays within ±0.50 mm of the target for e from 0.050 to' "$tmp/flat/rebound_report.txt" &&
  grep -q 'the target does not pin e down' "$tmp/flat/rebound_report.txt" ||
  fail "no range for a flat median: $(grep -v '^  e =' "$tmp/flat/rebound_report.txt")"
grep -q '^# the median stays within' "$tmp/flat/rebound.toml" || fail "no range in the block: $(cat "$tmp/flat/rebound.toml")"

expect_error() {  # file-content expected-message
  printf '%s\n' "$1" > "$tmp/bad.toml"
  out=$("$talus" calibrate "$3" "$tmp/bad.toml" --out "$tmp/bad" -q 2>&1); rc=$?
  [ $rc -eq 2 ] || fail "rc $rc for: $1"
  grep -qF -- "$2" <<< "$out" || fail "expected '$2' for: $1; got: $out"
  [ ! -e "$tmp/bad" ] || fail "an output folder was made for bad input"
}
expect_error $'[[rebound]]\ndrop_height_m = 0.5\ntarget_median_m = 0.6' "bad.toml:3: rebound[0].target_median_m = 0.6 m is not below drop_height_m = 0.5 m" rebound
expect_error $'[[rebound]]\ndrop_height_m = -1' "bad.toml:2: rebound[0].drop_height_m = -1 — must be in (0, 100] m" rebound
expect_error $'[[rebound]]\npostures = 0' "bad.toml:2: rebound[0].postures = 0 — must be in [1, 10000]" rebound
expect_error $'[[rebound]]\nonto = "table"' "rebound[0].onto = \"table\" — must be one of \"board\", \"rock\"" rebound
expect_error $'[[rebound]]\nheight = 0.5' "bad.toml:2: unknown key 'rebound[0].height'" rebound
expect_error $'title = "x"' "no [[rebound]] entries" rebound
expect_error $'[[rebound]]\nboard_angle_deg = 90' "bad.toml:2: rebound[0].board_angle_deg = 90 — must be in [0, 80] °" rebound
expect_error $'[[rebound]]\nreading = "top"' "rebound[0].reading = \"top\" — must be one of \"centre_of_mass\", \"lowest_point\", \"normal_to_board\"" rebound
expect_error $'scenario = "'"$src"$'/examples/03_flume_clumps/scenario.toml"\n[[rebound]]\nonto = "board"' "rebound[0]: give board_material: the scenario $src/examples/03_flume_clumps/scenario.toml has no [flume]" rebound
expect_error $'[tilt]\nstatic_friction = 5.0\nmax_angle_deg = 50' "tilt.static_friction = 5 means sliding at 78.7°, beyond max_angle_deg" tilt
expect_error $'[tilt]\nrate_degps = 0' "bad.toml:2: tilt.rate_degps = 0 — must be in (0, 90] °/s" tilt
expect_error $'[[rebound]\n' "bad.toml:1:" rebound
printf 'a,b\n30,20\n' > "$tmp/rocks.csv"
out=$("$talus" calibrate shape "$tmp/rocks.csv" --out "$tmp/bad" -q 2>&1) && fail "a CSV without c was accepted"
grep -qF "rocks.csv:1: no column 'c'" <<< "$out" || fail "missing column: $out"
printf 'a,b,c\n30,20,15\n31,x,14\n' > "$tmp/rocks.csv"
out=$("$talus" calibrate shape "$tmp/rocks.csv" --out "$tmp/bad" -q 2>&1) && fail "a non-number was accepted"
grep -qF "rocks.csv:3: column 'b' = \"x\"" <<< "$out" || fail "non-number: $out"
echo PASS
