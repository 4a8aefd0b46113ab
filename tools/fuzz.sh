#!/bin/bash
# A fuzz campaign with libFuzzer (Debian's clang) on one target: builds build-fuzz (clang,
# ASan + UBSan + libFuzzer), runs the target for SECONDS on the committed corpus plus seeds,
# then merges what it found into tests/fuzz/corpus/TARGET (the smallest inputs that keep the
# coverage), which ctest replays. Crashes, hangs and runaway allocations are written to
# build-fuzz/crashes/TARGET.
#   tools/fuzz.sh scenario|scenario_build|stl|multisphere|particle_csv|study [SECONDS=600] [JOBS=1]
set -euo pipefail
cd "$(dirname "$0")/.."
target=$1; seconds=${2:-600}; jobs=${3:-1}
if ! command -v clang++ >/dev/null; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get install -y --no-install-recommends clang libclang-rt-14-dev libomp-14-dev
fi
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTALUS_BUILD_TESTS=OFF \
  -DTALUS_BUILD_BENCH=OFF -DTALUS_FUZZ=ON >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "fuzz_$target"
corpus=tests/fuzz/corpus/$target
mkdir -p "$corpus" build-fuzz/new/"$target" build-fuzz/crashes/"$target"
# One job: one process, stopping at the first finding (fix it, run again); more: forked jobs
# that go on past crashes, hangs and runaway allocations, collecting them all.
mode=(); [ "$jobs" -gt 1 ] && mode=(-fork="$jobs" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
seeds=(); [ $target = scenario_build ] && seeds=(tests/fuzz/corpus/scenario)
# -rss_limit_mb: an input may not make talus allocate without bound; -timeout: nor hang.
build-fuzz/fuzz_"$target" build-fuzz/new/"$target" "$corpus" "${seeds[@]}" -max_total_time="$seconds" \
  -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 "${mode[@]}" \
  -artifact_prefix=build-fuzz/crashes/"$target"/ 2>&1 | tail -25
build-fuzz/fuzz_"$target" -merge=1 "$corpus" build-fuzz/new/"$target" 2>&1 | tail -2
