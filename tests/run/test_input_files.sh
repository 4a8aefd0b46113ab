#!/bin/bash
# Every file a user can name, named as something that is not a regular file of sane size:
# a character device (/dev/zero), a FIFO, a folder, a 20 GB sparse file, a link to a device,
# a name longer than the file system allows. Each must be a cited input error (exit 2, the file
# named) in under a second, never a reader that waits or fills memory (core/input_file.hpp).
set -uo pipefail
talus=${1:?usage: test_input_files.sh TALUS}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

mkfifo "$tmp/fifo"
mkdir "$tmp/folder"
truncate -s 20G "$tmp/sparse" 2>/dev/null || truncate -s 2G "$tmp/sparse"  # sparse: no blocks written
ln -s /dev/zero "$tmp/link"
long="$tmp/$(printf 'n%.0s' $(seq 1 5000))"
# Under a second in a release build; a sanitizer build (CTest sets TALUS_INPUT_MAX_MS) is slower to start.
max_ms=${TALUS_INPUT_MAX_MS:-1000}
bad=(/dev/zero "$tmp/fifo" "$tmp/folder" "$tmp/sparse" "$tmp/link" "$long")
checked=0

# expect WHAT CMD...: exit 2 within a second, the message names the file (its first 200 characters).
expect() {
  local what=$1 file=$2; shift 2
  local t0 t1 rc
  t0=$(date +%s%N)
  timeout 10 "$@" > "$tmp/out" 2>&1 < /dev/null; rc=$?
  t1=$(date +%s%N)
  local ms=$(( (t1 - t0) / 1000000 ))
  [ "$rc" -eq 2 ] || fail "$what = ${file:0:60}: exit $rc (want 2) after $ms ms: $(head -c 400 "$tmp/out")"
  [ "$ms" -lt "$max_ms" ] || fail "$what = ${file:0:60}: $ms ms (want under $max_ms ms)"
  grep -qF -- "${file:0:200}" "$tmp/out" || fail "$what = ${file:0:60}: the message does not name the file: $(head -c 400 "$tmp/out")"
  checked=$((checked + 1))
}

write_scenario() {  # a valid small scenario with the extra lines in $2, into $1
  { cat "$here/small.toml"; printf '%s\n' "$2"; } > "$1"
}

for f in "${bad[@]}"; do
  expect "the scenario (run)" "$f" "$talus" run "$f" --out "$tmp/o"
  expect "the scenario (check)" "$f" "$talus" check "$f"
  printf 'extends = "%s"\n' "$f" > "$tmp/ext.toml"
  expect "extends" "$f" "$talus" run "$tmp/ext.toml" --out "$tmp/o"
  expect "particles.csv" "$f" "$talus" run "$here/small.toml" --out "$tmp/o" --set "particles.csv=\"$f\""
  write_scenario "$tmp/mesh.toml" "$(printf '[[meshes]]\nfile = "%s"\nname = "m"\nmaterial = "rock"\n' "$f")"
  expect "meshes[].file" "$f" "$talus" run "$tmp/mesh.toml" --out "$tmp/o"
  write_scenario "$tmp/ms.toml" "$(printf '[clumps.r]\nshape = "multisphere"\nfile = "%s"\n' "$f")"
  expect "clumps.*.file (multisphere)" "$f" "$talus" run "$tmp/ms.toml" --out "$tmp/o"
  expect "the study file" "$f" "$talus" study "$f" --out "$tmp/study"
  printf 'base = "%s"\n[[sweep]]\nkey = "pairs[0].friction"\nvalues = [0.2, 0.3]\n[[measured]]\nprofile = "%s"\n' \
    "$here/small.toml" "$f" > "$tmp/study.toml"
  expect "[[measured]] profile" "$f" "$talus" study "$tmp/study.toml" --out "$tmp/study" --dry-run
  expect "calibrate rebound's measurements" "$f" "$talus" calibrate rebound "$f" --out "$tmp/cal"
  expect "calibrate tilt's measurements" "$f" "$talus" calibrate tilt "$f" --out "$tmp/cal"
  expect "calibrate shape's rocks CSV" "$f" "$talus" calibrate shape "$f" --out "$tmp/cal"
done

# --resume: the folder itself, and a checkpoint in it, as each of them (skipped, said, exit 2).
for f in /dev/zero "$tmp/fifo" "$tmp/sparse" "$long"; do
  expect "--resume DIR" "$f" "$talus" run --resume "$f"
done
for f in "$tmp/fifo" "$tmp/folder" "$tmp/sparse" "$tmp/link"; do
  rm -rf "$tmp/res"; mkdir "$tmp/res"
  if [ -d "$f" ]; then mkdir "$tmp/res/checkpoint_000000000100.tcp"; elif [ -p "$f" ]; then mkfifo "$tmp/res/checkpoint_000000000100.tcp"
  elif [ -L "$f" ]; then ln -s /dev/zero "$tmp/res/checkpoint_000000000100.tcp"; else truncate -s 20G "$tmp/res/checkpoint_000000000100.tcp"; fi
  expect "a checkpoint in --resume DIR" "checkpoint_000000000100.tcp" "$talus" run --resume "$tmp/res"
done
echo "PASS: $checked hostile inputs, each a cited error (exit 2) in under $max_ms ms"
