# Sourced by test.sh and sanitize.sh: `ctest_fresh_tmpdir ARGS...` runs `ctest ARGS...` with TMPDIR
# set to a fresh empty folder. The tests remove their temporary output when they pass
# (tests/support/temp_dir.h), so after a green ctest anything left in it is a test that leaks, and
# the function fails naming it. After a red ctest the folder is kept for the failed tests' output.
# Returns ctest's status, or 1 for a leak.
ctest_fresh_tmpdir() {
  local test_tmp rc=0
  test_tmp=$(mktemp -d "${TMPDIR:-/tmp}/romopt_ctest_tmp.XXXXXX")
  TMPDIR="$test_tmp" ctest "$@" || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "ctest failed; the tests' temporary output is in $test_tmp" >&2
    return "$rc"
  fi
  if [ -n "$(ls -A "$test_tmp")" ]; then
    echo "ctest passed but the tests left these in TMPDIR ($test_tmp):" >&2
    ls -A "$test_tmp" | sed 's/^/  /' >&2
    return 1
  fi
  rmdir "$test_tmp"
}
