#!/usr/bin/env bash
# usage: require_all_test.sh SOURCE_DIR [CMAKE]
# A configure with one optional dependency missing fails under ROMOPT_REQUIRE_ALL=ON with a message
# naming it and its Debian package, and passes without the option (what needs it is left out).
set -euo pipefail
src="$1"; cmake="${2:-cmake}"
. "$src/tests/support/temp_dir.sh"
romopt_test_temp_dir romopt_require_all
fail() { echo "FAIL: $*"; exit 1; }

# configure NAME EXPECTED(pass|fail) ARGS...: the configure's log is $work/NAME.log
configure() {
  local name="$1" expected="$2"; shift 2
  local rc=0
  "$cmake" -S "$src" -B "$work/$name" -DCMAKE_BUILD_TYPE=Release "$@" > "$work/$name.log" 2>&1 || rc=$?
  if [ "$expected" = fail ] && [ "$rc" -eq 0 ]; then
    cat "$work/$name.log"; fail "$name: the configure passed (with $*)"
  fi
  if [ "$expected" = pass ] && [ "$rc" -ne 0 ]; then
    cat "$work/$name.log"; fail "$name: the configure failed (with $*)"
  fi
  rm -rf "${work:?}/$name"
}
expect_log() {  # NAME TEXT: the log of NAME says TEXT
  grep -qF -- "$2" "$work/$1.log" || { cat "$work/$1.log"; fail "$1: the configure log does not say '$2'"; }
}

# MuJoCo named at a path where it is not
configure mujoco fail -DROMOPT_REQUIRE_ALL=ON -DMUJOCO_LIBRARY=/nonexistent/libmujoco.so
expect_log mujoco "ROMOPT_REQUIRE_ALL is ON and these optional dependencies are missing"
expect_log mujoco "MuJoCo"
expect_log mujoco "libmujoco-dev"
# DART (the cross-engine test's) not found
configure dart fail -DROMOPT_REQUIRE_ALL=ON -DCMAKE_DISABLE_FIND_PACKAGE_DART=ON
expect_log dart "DART 6.12"
expect_log dart "libdart-dev libdart-utils-urdf-dev"
# both at once: one error lists both
configure both fail -DROMOPT_REQUIRE_ALL=ON -DMUJOCO_LIBRARY=/nonexistent/libmujoco.so -DCMAKE_DISABLE_FIND_PACKAGE_DART=ON
expect_log both "libmujoco-dev"
expect_log both "libdart-dev"
# the viewer's three.js and the browser of its tests
configure viewer fail -DROMOPT_REQUIRE_ALL=ON -DROMOPT_THREE_JS=/nonexistent/three.min.js -DROMOPT_CHROMIUM=/nonexistent/chromium
expect_log viewer "libjs-three"
expect_log viewer "Debian: chromium"
# without the option the same configure passes and says what it leaves out
configure user pass -DROMOPT_REQUIRE_ALL=OFF -DMUJOCO_LIBRARY=/nonexistent/libmujoco.so -DCMAKE_DISABLE_FIND_PACKAGE_DART=ON
expect_log user "the mujoco simulator plugin and the tests that use it are not built"
expect_log user "test_robot_cross_engine skips"
echo "PASS: ROMOPT_REQUIRE_ALL stops a configure that lacks MuJoCo, DART, three.js or Chromium; without it the configure passes"
