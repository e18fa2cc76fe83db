#!/usr/bin/env bash
# Install what is missing, build, run the whole suite with ctest.
#   tools/test.sh              Release build in build/
#   tools/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--sanitize" ]; then
  tools/setup.sh build-asan -DKNUCKLE_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS="suppressions=$(pwd)/tools/lsan.supp:print_suppressions=0"
  (cd build-asan && ctest --output-on-failure -j"$(nproc)")
else
  tools/setup.sh build
  (cd build && ctest --output-on-failure -j"$(nproc)")
fi
