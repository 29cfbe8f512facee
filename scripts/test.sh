#!/usr/bin/env bash
# Sets up (packages + build, see setup.sh) and runs the whole test suite with ctest.
# The tests run with TMPDIR set to a fresh empty folder: they remove their temporary output when
# they pass (tests/support/temp_dir.h), so after a green ctest anything left in it is a test that
# leaks, and the script fails naming it. After a red ctest the folder is kept for the failed
# tests' output.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR="${BUILD_DIR:-build}"
test_tmp=$(mktemp -d "${TMPDIR:-/tmp}/romopt_ctest_tmp.XXXXXX")
rc=0
TMPDIR="$test_tmp" ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 900 || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "test.sh: ctest failed; the tests' temporary output is in $test_tmp" >&2
  exit "$rc"
fi
if [ -n "$(ls -A "$test_tmp")" ]; then
  echo "test.sh: ctest passed but the tests left these in TMPDIR ($test_tmp):" >&2
  ls -A "$test_tmp" | sed 's/^/  /' >&2
  exit 1
fi
rmdir "$test_tmp"
