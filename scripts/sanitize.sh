#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer: builds everything (core,
# plugins, CLI, tests; no benchmarks) with -fsanitize=address,undefined into build-asan/ and runs
# ctest there without the slow cases, the headless-browser pages (Chromium under ASan) and the
# MPI runs (mpirun under ASan). Any sanitizer report fails its test (halt_on_error); leaks are
# reported too. Exit status: ctest's.
#   BUILD_DIR (build-asan), JOBS (nproc), NICE (0) change where, how wide and how nicely.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-asan}"
JOBS="${JOBS:-$(nproc)}"
NICE="${NICE:-0}"
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
nice -n "$NICE" cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROMOPT_BUILD_BENCH=OFF \
  -DROMOPT_REQUIRE_ALL=ON -DROMOPT_TEST_TIMEOUT=300 \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined"
nice -n "$NICE" cmake --build "$BUILD_DIR" -j "$JOBS"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
nice -n "$NICE" ctest --test-dir "$BUILD_DIR" -j "$JOBS" -LE 'slow|mpi' -E 'ViewerBrowser' --output-on-failure
