#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer: builds everything (core,
# plugins, CLI, tests; no benchmarks) with -fsanitize=address,undefined into build-asan/ and runs
# ctest there without the slow cases, the headless-browser pages (Chromium under ASan), the
# MPI runs (mpirun under ASan) and the DART contact-point cross-checks (CrossEngine.*ContactPoints:
# the report is raised inside DART's own Jacobian code, in the uninstrumented system libdart, not
# in romopt; the DART mass-matrix and bias cross-checks still run); test_qp_alloc is not built
# (it interposes malloc, which ASan's allocator does not allow). Any sanitizer report fails its
# test (halt_on_error); leaks are reported too, and so is a test that leaves files in TMPDIR.
# Exit status: ctest's, or 1 for such a test.
#   scripts/sanitize.sh [TARGET...]: only these test executables (with the CLI and every plugin)
#   and their tests, e.g. test_multibody test_trajopt.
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
if [ $# -gt 0 ]; then
  plugins=$(cmake --build "$BUILD_DIR" --target help | sed -n 's/^\.\.\. \(romopt_plugin_[a-z0-9_]*\).*/\1/p')
  # shellcheck disable=SC2086
  nice -n "$NICE" cmake --build "$BUILD_DIR" -j "$JOBS" --target romopt $plugins "$@"
else
  nice -n "$NICE" cmake --build "$BUILD_DIR" -j "$JOBS"
fi
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# (the executables not built register a *_NOT_BUILT test each)
# (in a fresh TMPDIR, as test.sh runs them: a test that leaves anything there fails the run)
. scripts/ctest_fresh_tmpdir.sh
ctest() { nice -n "$NICE" "$(type -P ctest)" "$@"; }
ctest_fresh_tmpdir --test-dir "$BUILD_DIR" -j "$JOBS" -LE 'slow|mpi' -E 'ViewerBrowser|_NOT_BUILT|CrossEngine\.[A-Za-z]*ContactPoints' --output-on-failure
