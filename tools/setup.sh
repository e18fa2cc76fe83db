#!/usr/bin/env bash
# Installs the Debian packages knuckle needs, if any is missing, then configures and builds.
#   tools/setup.sh [BUILD_DIR] [extra cmake args...]
# Sourced by demo.sh and test.sh; safe to run again (it installs nothing that is present).
set -euo pipefail
cd "$(dirname "$0")/.."

# KNUCKLE_EXTRA_PACKAGES adds more (tools/fuzz.sh: clang).
PACKAGES=(g++ make cmake pkg-config libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libgtest-dev libmujoco-dev libosmesa6-dev zlib1g-dev ffmpeg python3-matplotlib ${KNUCKLE_EXTRA_PACKAGES:-})

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

BUILD_DIR=${1:-build}
shift || true
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@" >&2
cmake --build "$BUILD_DIR" -j"$(nproc)" >&2
