#!/usr/bin/env bash
# Sets up (packages + build, see setup.sh) and runs the whole test suite with ctest.
# The tests run with TMPDIR set to a fresh empty folder, and a test that leaves anything in it
# fails the run (scripts/ctest_fresh_tmpdir.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR="${BUILD_DIR:-build}"
. scripts/ctest_fresh_tmpdir.sh
ctest_fresh_tmpdir --test-dir "$BUILD_DIR" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 900
