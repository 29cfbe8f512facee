#!/usr/bin/env bash
# usage: out_of_tree_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"; src="$2"
. "$src/tests/support/temp_dir.sh"
romopt_test_temp_dir romopt_oot
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" || { cat "$work/install.log"; fail "install"; }
for f in bin/romopt include/romopt/plugin/abi.h include/romopt/plugin/registrar.h \
         lib/cmake/romopt/romoptConfig.cmake lib/cmake/romopt/RomoptPlugin.cmake; do
  [ -e "$work/prefix/$f" ] || fail "installed tree lacks $f"
done
ls "$work/prefix/lib"/libromopt_core.so* > /dev/null || fail "installed tree lacks libromopt_core"
# the application layer's library is installed for the CLI, but neither its headers nor a target:
# an out-of-tree plugin sees core only
ls "$work/prefix/lib"/libromopt_app.so* > /dev/null || fail "installed tree lacks libromopt_app"
for d in experiment study; do
  [ ! -e "$work/prefix/include/romopt/$d" ] || fail "installed tree has the application layer's headers ($d)"
done
! grep -q "romopt::app" "$work/prefix/lib/cmake/romopt"/romoptTargets*.cmake || fail "romopt::app is exported"

cmake -S "$src/examples/plugins/projected_gradient" -B "$work/ex" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/cfg.log" 2>&1 || { cat "$work/cfg.log"; fail "configure example"; }
cmake --build "$work/ex" > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build example"; }
so="$work/ex/romopt_nlp_solver_projected_gradient.so"
[ -f "$so" ] || fail "example plugin not built at $so"
if grep -q "warning" "$work/build.log"; then cat "$work/build.log"; fail "example built with warnings"; fi

romopt="$work/prefix/bin/romopt"
# Only the entry symbol is exported.
exported=$(nm -D --defined-only "$so" | awk '$2 ~ /[TDBRW]/ {print $3}' | grep -v '^_' | sort -u)
[ "$exported" = "romopt_plugin_entry" ] || fail "plugin exports more than its entry symbol: $exported"

# The installed CLI finds its own plugins (in the prefix, not the build tree) ...
"$romopt" plugins --json > "$work/plugins.json"
/usr/bin/python3 - "$work/plugins.json" "$work/prefix" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
files = [p["file"] for p in j["plugins"]]
assert all(f.startswith(sys.argv[2]) for f in files), files
PY
# ... and the example through ROMOPT_PLUGIN_PATH, by name ...
# (the listing is captured first: `romopt ... | grep -q` under pipefail fails when grep exits on its
# match before romopt has written the rest, and romopt is killed by SIGPIPE)
listed=$(ROMOPT_PLUGIN_PATH="$work/ex" "$romopt" plugins --kind nlp_solver) || fail "plugins --kind nlp_solver"
grep -q "nlp_solver projected_gradient 1.0.0" <<< "$listed" || fail "example not listed: $listed"
cat > "$work/exp.json" <<JSON
{"study": "describe", "solver": {"plugin": "projected_gradient", "options": {"tol": 1e-10}}}
JSON
ROMOPT_PLUGIN_PATH="$work/ex" "$romopt" validate "$work/exp.json" || fail "validate"
ROMOPT_PLUGIN_PATH="$work/ex" "$romopt" run "$work/exp.json" --out "$work/result" --quiet > /dev/null || fail "run"
grep -q '"plugin": "projected_gradient"' "$work/result/result.json" || fail "result lacks the plugin"
# ... or by the path of its .so.
cat > "$work/exp2.json" <<JSON
{"study": "describe", "solver": {"plugin": "$so"}}
JSON
"$romopt" run "$work/exp2.json" --out "$work/result2" --quiet > /dev/null || fail "run by path"
# An unknown option of the example is rejected with its pointer.
cat > "$work/exp3.json" <<JSON
{"study": "describe", "solver": {"plugin": "projected_gradient", "options": {"tolerance": 1}}}
JSON
set +e
out=$(ROMOPT_PLUGIN_PATH="$work/ex" "$romopt" validate "$work/exp3.json" 2>&1); code=$?
set -e
[ $code -eq 2 ] || fail "unknown option: exit $code"
echo "$out" | grep -q "/solver/options/tolerance: unknown option" || fail "unknown option message: $out"
echo "out-of-tree plugin: OK"
