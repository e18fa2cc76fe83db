#!/usr/bin/env bash
# The installed package as a user meets it: `cmake --install` into a fresh prefix, then
#   - the prefix holds the CLI, headers, the five static libraries, models, plot script, CMake
#     package and pkg-config file;
#   - examples/cpp configures with find_package(knuckle) against that prefix alone, builds, and its
#     programs print what the build's own CLI prints: plan_pinch the status and positive work of
#     `knuckle plan models/pinch.yaml`, episode_pinch those of `knuckle episode` (MuJoCo) and a PNG
#     still (OSMesa);
#   - the installed `knuckle --version` runs and names the project's version, the installed front
#     runs `episode` through the knuckle-sim beside it, and the installed Python package (when
#     built) plans the same pinch from PYTHONPATH=P/lib/python3/dist-packages alone;
#   - `pkg-config --cflags --libs knuckle` works and plan_pinch.cc compiles and links with those
#     flags alone, and prints the same.
#   tests/install_test.sh BUILD_DIR SOURCE_DIR   (ctest: Install.consumer_builds_against_prefix)
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/knuckle-install-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix

fail() {
  echo "install_test: FAILED: $*" >&2
  exit 1
}
# Runs a step with its output in a log; on failure names the step and shows the log's tail.
step() {
  local what=$1 log
  shift
  log=$tmp/step-$((++steps)).log
  "$@" >"$log" 2>&1 || {
    echo "install_test: FAILED: $what (exit status $?): $*" >&2
    tail -n 30 "$log" >&2
    exit 1
  }
}
steps=0
cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
# "status  reached" and "cost pos. work  98.640 N·mm" of a CLI summary, as "reached 98.640".
status_and_cost() {
  awk '$1 == "status" { s = $2 } /^cost pos\. work/ { c = $4 } END { if (s == "" || c == "") exit 1; print s, c }'
}

step "cmake --install into a fresh prefix" cmake --install "$build" --prefix "$prefix"
libdir=$(cache_value CMAKE_INSTALL_LIBDIR)
for f in bin/knuckle bin/knuckle-sim include/knuckle/planners/plan_result.h include/knuckle/scenario/scenario.h include/knuckle/estimators/offset_filter.h \
         share/knuckle/models/pinch.yaml share/knuckle/models/finger.xml share/knuckle/plot_sweep.py \
         "$libdir/cmake/knuckle/knuckleConfig.cmake" "$libdir/cmake/knuckle/knuckleConfigVersion.cmake" \
         "$libdir/pkgconfig/knuckle.pc"; do
  [ -f "$prefix/$f" ] || fail "the install has no $f"
done
for layer in io scenario model problem estimators planners worlds loop records sim episodes render experiments; do
  [ -f "$prefix/$libdir/libknuckle_$layer.a" ] || fail "the install has no $libdir/libknuckle_$layer.a"
done

# What the build's own CLI prints, on the source tree's models.
"$build/knuckle" plan "$src/models/pinch.yaml" >"$tmp/plan.txt" || fail "$build/knuckle plan $src/models/pinch.yaml"
expected_plan=$(status_and_cost <"$tmp/plan.txt") || fail "no status or positive work in: $(cat "$tmp/plan.txt")"
"$build/knuckle" episode "$src/models/pinch.yaml" >"$tmp/episode.txt" || fail "$build/knuckle episode $src/models/pinch.yaml"
expected_episode=$(status_and_cost <"$tmp/episode.txt") || fail "no status or positive work in: $(cat "$tmp/episode.txt")"
[ "${expected_plan%% *}" = reached ] || fail "knuckle plan did not reach the pinch: $expected_plan"

# The consumer project, against the prefix. The compiler is the build's (a sanitized build's
# libraries bring the sanitizers' runtime with them through knuckle::core).
cxx=$(cache_value CMAKE_CXX_COMPILER)
example=$tmp/example
step "configure examples/cpp against $prefix" \
  cmake -S "$src/examples/cpp" -B "$example" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
found=$(sed -n 's/^knuckle_DIR:PATH=//p' "$example/CMakeCache.txt")
[ "$found" = "$prefix/$libdir/cmake/knuckle" ] || fail "find_package(knuckle) found '$found', not the fresh prefix"
step "build examples/cpp" cmake --build "$example" -j2

# Installed models by default: they must be the source tree's, so the numbers agree exactly.
got=$("$example/plan_pinch" | sed 's/ N·mm$//') || fail "plan_pinch exited $?: $got"
[ "$got" = "$expected_plan" ] || fail "plan_pinch printed '$got', knuckle plan '$expected_plan' (status, N·mm)"
got=$("$example/episode_pinch" "$prefix/share/knuckle/models/pinch.yaml" "$tmp/still.png" | head -n 1 | sed 's/ N·mm$//') ||
  fail "episode_pinch exited $?: $got"
[ "$got" = "$expected_episode" ] || fail "episode_pinch printed '$got', knuckle episode '$expected_episode'"
[ "$(head -c 8 "$tmp/still.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
  fail "episode_pinch wrote no PNG still to $tmp/still.png"

# The installed CLI runs from its prefix and is the build's.
version=$("$prefix/bin/knuckle" --version) || fail "$prefix/bin/knuckle --version exited $?"
[ "$version" = "$("$build/knuckle" --version)" ] ||
  fail "installed knuckle --version printed '$version', the build's '$("$build/knuckle" --version)'"

# The installed front hands a simulating command to the knuckle-sim beside it.
got=$("$prefix/bin/knuckle" episode "$prefix/share/knuckle/models/pinch.yaml" | status_and_cost) ||
  fail "the installed knuckle episode printed no status or cost"
[ "$got" = "$expected_episode" ] || fail "the installed knuckle episode printed '$got', the build's '$expected_episode'"

# The installed sweep finds the installed models and plot script from any folder (no ./models).
step "the installed knuckle sweep, from a folder without models/" \
  sh -c "cd '$tmp' && '$prefix/bin/knuckle' sweep --table1-trials 1 --fig7-trials 1 --fig8-trials 1 --noise-trials 0 --jobs 2 --quiet --out '$tmp/sweep'"
[ -f "$tmp/sweep/table1.csv" ] || fail "the installed knuckle sweep wrote no table1.csv"
[ -f "$tmp/sweep/table1.png" ] || fail "the installed knuckle sweep drew no table1.png (plot script not found?)"

# The Python package, where the build made it: importable from the prefix alone, the same plan.
if [ -d "$build/python/knuckle" ]; then
  pypath=$prefix/$libdir/python3/dist-packages
  # A sanitized module needs the sanitizer's runtime (and the C++ one) before the interpreter's
  # libraries, as ctest's Python.pytest gives it (CMakeLists.txt).
  preload=
  if [ "$(cache_value KNUCKLE_SANITIZE)" = ON ]; then
    preload="$("$cxx" -print-file-name=libasan.so):$("$cxx" -print-file-name=libstdc++.so)"
  fi
  got=$(cd "$tmp" && PYTHONPATH=$pypath LD_PRELOAD=$preload ASAN_OPTIONS=detect_leaks=0 /usr/bin/python3 -c "
import knuckle
assert knuckle.__file__.startswith('$pypath'), knuckle.__file__
r = knuckle.plan('$prefix/share/knuckle/models/pinch.yaml')
print(r.status, '%.3f' % r.cost_positive_work_nmm)") || fail "the installed Python package (PYTHONPATH=$pypath) failed: $got"
  [ "$got" = "$expected_plan" ] || fail "the installed Python package planned '$got', knuckle plan '$expected_plan'"
fi

# pkg-config alone: flags, then plan_pinch.cc compiled and linked with nothing else.
export PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
flags=$(pkg-config --cflags --libs knuckle) || fail "pkg-config --cflags --libs knuckle (PKG_CONFIG_PATH=$PKG_CONFIG_PATH)"
models=$(pkg-config --variable=modelsdir knuckle)
[ "${version#"knuckle $(pkg-config --modversion knuckle) "}" != "$version" ] ||
  fail "pkg-config's version $(pkg-config --modversion knuckle) is not that of '$version'"
[ -f "$models/pinch.yaml" ] || fail "pkg-config's modelsdir '$models' holds no pinch.yaml"
# shellcheck disable=SC2086  # the flags are words
step "compile and link plan_pinch.cc with pkg-config's flags: $flags" \
  "$cxx" -std=c++20 -O1 "-DKNUCKLE_MODELS_DIR=\"$models\"" "$src/examples/cpp/plan_pinch.cc" $flags -o "$tmp/plan_pinch_pc"
got=$("$tmp/plan_pinch_pc" | sed 's/ N·mm$//') || fail "plan_pinch built with pkg-config exited $?: $got"
[ "$got" = "$expected_plan" ] || fail "plan_pinch built with pkg-config printed '$got', knuckle plan '$expected_plan'"
echo "install_test: the prefix, find_package(knuckle), the examples ($got N·mm), --version and pkg-config all work"
