#!/usr/bin/env bash
# Installs the Debian packages knuckle needs, if any is missing, then configures and builds.
#   tools/setup.sh [BUILD_DIR] [extra cmake args...]
# Run by demo.sh, test.sh and fuzz.sh; safe to run again (it installs nothing that is present).
# It prints one line per step on stderr; apt-get's and cmake's whole output goes to
# BUILD_DIR/setup.log (written afresh by every run). If a step fails it prints the first error
# lines and the last 30 lines of the log, the log's path, and exits with the step's status.
set -euo pipefail
cd "$(dirname "$0")/.."

# KNUCKLE_EXTRA_PACKAGES adds more (tools/fuzz.sh: clang). pybind11-dev, python3-dev,
# python3-numpy, python3-pytest: the Python bindings; python3-build, python3-venv, python3-pip,
# python3-setuptools, python3-wheel: pip install . and the wheel, offline (setup.py,
# tests/python/pip_install_test.sh); parallel: tests/shards_test.sh.
# shellcheck disable=SC2206  # KNUCKLE_EXTRA_PACKAGES is a list of words
PACKAGES=(g++ make cmake pkg-config libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libgtest-dev
          libmujoco-dev libosmesa6-dev libnlopt-cxx-dev zlib1g-dev ffmpeg python3-matplotlib
          pybind11-dev python3-dev python3-numpy python3-pytest
          python3-build python3-venv python3-pip python3-setuptools python3-wheel
          parallel ${KNUCKLE_EXTRA_PACKAGES:-})

BUILD_DIR=${1:-build}
shift || true
mkdir -p "$BUILD_DIR"
LOG=${BUILD_DIR%/}/setup.log
: >"$LOG"
TAIL_LINES=30

# Runs one step: its line on stderr, its output appended to the log. On failure: what failed, the
# first error lines if the tail does not show them (a compiler's first error can be followed by
# pages of notes), the log's tail and its path; then exits with the step's status.
step() {
  local what=$1 status=0
  shift
  echo "setup: $what" >&2
  echo "=== setup: $what: $*" >>"$LOG"
  "$@" >>"$LOG" 2>&1 || status=$?
  ((status == 0)) && return 0
  echo "setup: FAILED: $what (exit status $status)" >&2
  # A compiler's or linker's "file:line: error:", CMake's "CMake Error", apt's "E: ".
  local errors='[: ]error:|undefined reference|CMake Error|^E: ' lines first
  lines=$(wc -l <"$LOG")
  first=$(grep -n -m 1 -E "$errors" "$LOG" | cut -d: -f1 || true)
  if [ -n "$first" ] && ((first <= lines - TAIL_LINES)); then
    echo "setup: the first errors in $LOG:" >&2
    grep -E "$errors" "$LOG" | head -n 10 >&2
  fi
  echo "setup: the last $TAIL_LINES lines of $LOG:" >&2
  tail -n "$TAIL_LINES" "$LOG" >&2
  echo "setup: the whole output is in $LOG" >&2
  exit "$status"
}

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    SUDO=(sudo)
  fi
  # One step: the package lists, then the packages (a function run by step, so && and not set -e).
  # (env after sudo: sudo would drop DEBIAN_FRONTEND)
  apt_install() {
    "${SUDO[@]}" apt-get update &&
      "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "$@"
  }
  noun=packages
  ((${#missing[@]} == 1)) && noun=package
  step "installing ${#missing[@]} missing $noun: ${missing[*]} (log: $LOG)" apt_install "${missing[@]}"
fi

step "configuring ${BUILD_DIR%/}/ (log: $LOG)" cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@"
step "building ${BUILD_DIR%/}/ with $(nproc) jobs" cmake --build "$BUILD_DIR" -j"$(nproc)"
