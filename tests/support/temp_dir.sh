# The shell tests' temporary folder, the same behaviour as temp_dir.h: `romopt_test_temp_dir NAME`
# sets `work` to a new folder <TMPDIR>/NAME.XXXXXX, removed when the script exits with 0 and kept,
# with one line on stderr naming it, when it fails or ROMOPT_KEEP_TEST_OUTPUT=1 is set.
romopt_test_temp_dir() {
  work=$(mktemp -d "${TMPDIR:-/tmp}/$1.XXXXXX")
  trap romopt_test_temp_dir_exit EXIT
}
romopt_test_temp_dir_exit() {
  local rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "romopt test: kept the test output (the test failed): $work" >&2
  elif [ "${ROMOPT_KEEP_TEST_OUTPUT:-}" = 1 ]; then
    echo "romopt test: kept the test output (ROMOPT_KEEP_TEST_OUTPUT=1): $work" >&2
  else
    rm -rf "$work"
  fi
  return "$rc"
}
