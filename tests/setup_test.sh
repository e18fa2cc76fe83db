#!/usr/bin/env bash
# tools/setup.sh as a user meets it, on a copy beside a tiny CMake project, with dpkg-query,
# apt-get and sudo replaced by fakes on PATH (nothing is installed):
#   - missing packages (some of the list, and one of KNUCKLE_EXTRA_PACKAGES) are installed with one
#     apt-get install naming exactly those; stderr is one line per step, stdout nothing, and
#     apt-get's and cmake's output is in BUILD_DIR/setup.log;
#   - with nothing missing, apt-get is not run;
#   - a compiler error: non-zero exit, the failed step, the error line itself (even when pages of
#     notes follow it) and the log's path on stderr;
#   - apt-get failing: its status, its last message and the log's path.
#   tests/setup_test.sh SOURCE_DIR   (ctest: Setup.one_line_per_step_and_the_log_on_failure)
set -euo pipefail
src=$(cd "$1" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/knuckle-setup-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

fail() {
  echo "setup_test: FAILED: $*" >&2
  for f in "$tmp"/stderr "$tmp"/tree/build/setup.log; do
    [ -f "$f" ] && { echo "--- $f:" >&2; tail -n 40 "$f" >&2; }
  done
  exit 1
}

# The fakes. dpkg-query: every package is installed but those in FAKE_MISSING. apt-get: records
# its arguments, prints progress as apt does, fails with FAKE_APT_STATUS. sudo: runs the command.
mkdir -p "$tmp/bin" "$tmp/tree/tools"
cat >"$tmp/bin/dpkg-query" <<'EOF'
#!/usr/bin/env bash
pkg=${!#}
for m in $FAKE_MISSING; do
  [ "$m" = "$pkg" ] && { echo "dpkg-query: no packages found matching $pkg" >&2; exit 1; }
done
printf 'install ok installed'
EOF
cat >"$tmp/bin/apt-get" <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_APT_CALLS"
for i in $(seq 1 50); do echo "Get:$i http://deb.debian.org/debian bookworm/main amd64 fake-$i [$i kB]"; done
[ "$1" = install ] && [ "${FAKE_APT_STATUS:-0}" != 0 ] && { echo "E: Unable to locate package fake-broken"; exit "$FAKE_APT_STATUS"; }
exit 0
EOF
printf '#!/usr/bin/env bash\nexec "$@"\n' >"$tmp/bin/sudo"
chmod +x "$tmp/bin"/*
export PATH="$tmp/bin:$PATH" FAKE_APT_CALLS="$tmp/apt-calls"
cp "$src/tools/setup.sh" "$tmp/tree/tools/setup.sh"
cat >"$tmp/tree/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.20)
project(setup_test LANGUAGES CXX)
add_executable(hello main.cc)
EOF
good_main='int main() { return 0; }'
# The first error, then many lines of candidates: the error is far above the log's last 30 lines.
bad_main='#include <iostream>
#include <vector>
int main() { std::cout << std::vector<int>{}; }'

# Runs the copy of setup.sh; its status in $status, stdout and stderr in files.
run_setup() {
  status=0
  (cd "$tmp" && tree/tools/setup.sh build) >"$tmp/stdout" 2>"$tmp/stderr" || status=$?
}
stderr_has() { grep -qF -- "$1" "$tmp/stderr" || fail "stderr does not say '$1'"; }

# 1. Missing packages, then a good build.
echo "$good_main" >"$tmp/tree/main.cc"
rm -f "$FAKE_APT_CALLS"
FAKE_MISSING="pybind11-dev python3-dev python3-numpy python3-pytest parallel clang-14" \
  KNUCKLE_EXTRA_PACKAGES="clang-14" run_setup
((status == 0)) || fail "setup.sh exited $status with packages missing and a good project"
[ ! -s "$tmp/stdout" ] || fail "setup.sh wrote to stdout: $(cat "$tmp/stdout")"
[ "$(wc -l <"$tmp/stderr")" -eq 3 ] || fail "expected 3 lines on stderr (install, configure, build), got $(wc -l <"$tmp/stderr")"
grep -vq '^setup: ' "$tmp/stderr" && fail "a line on stderr does not start with 'setup: '"
stderr_has "setup: installing 6 missing packages: pybind11-dev python3-dev python3-numpy python3-pytest parallel clang-14"
stderr_has "setup: configuring build/"
stderr_has "setup: building build/"
[ "$(cat "$FAKE_APT_CALLS")" = "update
install -y --no-install-recommends pybind11-dev python3-dev python3-numpy python3-pytest parallel clang-14" ] ||
  fail "apt-get was called as: $(cat "$FAKE_APT_CALLS")"
log=$tmp/tree/build/setup.log
grep -q "Get:50 http://deb.debian.org" "$log" || fail "apt-get's output is not in build/setup.log"
grep -q "Build files have been written" "$log" || fail "cmake's configure output is not in build/setup.log"
grep -q "Built target hello" "$log" || fail "the build's output is not in build/setup.log"
[ -x "$tmp/tree/build/hello" ] || fail "setup.sh did not build the project"

# 2. Nothing missing: no apt-get, two lines.
rm -f "$FAKE_APT_CALLS"
FAKE_MISSING="" run_setup
((status == 0)) || fail "setup.sh exited $status with nothing missing"
[ ! -e "$FAKE_APT_CALLS" ] || fail "apt-get ran with nothing missing: $(cat "$FAKE_APT_CALLS")"
[ "$(wc -l <"$tmp/stderr")" -eq 2 ] || fail "expected 2 lines on stderr (configure, build), got $(wc -l <"$tmp/stderr")"
grep -q "Get:" "$log" && fail "build/setup.log still holds the previous run's apt-get output (not written afresh)"

# 3. A compiler error.
echo "$bad_main" >"$tmp/tree/main.cc"
FAKE_MISSING="" run_setup
((status != 0)) || fail "setup.sh exited 0 on a compiler error"
stderr_has "setup: FAILED: building build/"
stderr_has "setup: the first errors in build/setup.log:"
stderr_has "main.cc:3:24: error: no match for"  # the first error, above the tail
stderr_has "setup: the last 30 lines of build/setup.log:"
stderr_has "setup: the whole output is in build/setup.log"
grep -q "main.cc:3:24: error: no match for" "$log" || fail "the compiler error is not in build/setup.log"

# 4. apt-get failing.
echo "$good_main" >"$tmp/tree/main.cc"
FAKE_MISSING="parallel" FAKE_APT_STATUS=100 run_setup
((status == 100)) || fail "setup.sh exited $status when apt-get install exited 100"
stderr_has "setup: FAILED: installing 1 missing package: parallel"
stderr_has "(exit status 100)"
stderr_has "E: Unable to locate package fake-broken"
stderr_has "setup: the whole output is in build/setup.log"
echo "setup_test: one line per step, the whole output in build/setup.log, and what failed on failure"
