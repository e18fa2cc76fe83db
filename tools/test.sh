#!/usr/bin/env bash
# Install what is missing, build, run the whole suite with ctest.
#   tools/test.sh              Release build in build/
#   tools/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--sanitize" ]; then
  # -g1: line tables only, all the sanitizers' stack traces need; the full -g made this build take
  # a quarter longer (CI's longest step) without a better report.
  tools/setup.sh build-asan -DKNUCKLE_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS="suppressions=$(pwd)/tools/lsan.supp:print_suppressions=0"
  (cd build-asan && ctest --output-on-failure -j"$(nproc)")
else
  tools/setup.sh build
  (cd build && ctest --output-on-failure -j"$(nproc)")
fi
