#!/usr/bin/env bash
# Builds everything and runs every test tier that this machine can run:
#   1. Release build of everything (host, benchmarks, ARM firmware images)
#   2. ASan + UBSan build of the host code and its tests
#   3. libFuzzer targets, 60 s each (FUZZ_SECONDS), seeded from the golden vectors
#   4. ctest -j2 on the Release build, then on the sanitizer build (accuracy/qemu tiers left to Release)
# Each stage prints its time. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${JOBS:-$(nproc)}
fuzz_seconds=${FUZZ_SECONDS:-60}
# DDS in every test stays on loopback (the network rule).
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"

stage_start=0
stage() { stage_start=$SECONDS; echo; echo "=== $1"; }
stage_done() { echo "=== $1: $((SECONDS - stage_start)) s"; }

stage "dependencies"
bash tools/deps.sh
stage_done "dependencies"

# ccache (from tools/deps.sh) makes a rebuild of unchanged sources cheap, also across clones:
# paths under the tree are hashed relative to it.
launcher=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR="$root"
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

stage "release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCOMPASS_WERROR=ON "${launcher[@]}"
cmake --build build -j "$jobs"
stage_done "release build"

stage "sanitizer build (ASan + UBSan)"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCOMPASS_SANITIZE=ON -DCOMPASS_WERROR=ON "${launcher[@]}" \
  -DCOMPASS_BENCHMARKS=OFF -DCOMPASS_FIRMWARE=OFF
cmake --build build-asan -j "$jobs"
stage_done "sanitizer build"

stage "fuzz build (clang, libFuzzer)"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOMPASS_FUZZ=ON -DCOMPASS_WERROR=ON "${launcher[@]}"
cmake --build build-fuzz -j "$jobs"
stage_done "fuzz build"

stage "fuzz runs (${fuzz_seconds} s each)"
shopt -s nullglob
for fuzzer in build-fuzz/bin/fuzz_*; do
  name=$(basename "$fuzzer"); name=${name#fuzz_}
  corpus="build-fuzz/corpus/$name"; mkdir -p "$corpus"
  seeds=(); [ -d "tests/fuzz/seeds/$name" ] && seeds=("tests/fuzz/seeds/$name")
  echo "--- fuzz_$name"
  "$fuzzer" -max_total_time="$fuzz_seconds" -print_final_stats=1 "$corpus" "${seeds[@]}" 2>&1 | tail -n 15
done
stage_done "fuzz runs"

stage "tests (Release)"
ctest --test-dir build -j2 --output-on-failure
stage_done "tests (Release)"

stage "tests (ASan + UBSan)"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan -j2 --output-on-failure -LE 'accuracy|qemu|bench|lan'
stage_done "tests (ASan + UBSan)"

echo; echo "all stages passed in $SECONDS s"
