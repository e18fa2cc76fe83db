#!/usr/bin/env bash
# Fuzzes the readers of user input (scenario YAML, a run folder's trace.csv, the trials merger),
# the folder marker that decides what an output may replace, and the check that no output is an
# input or another output, with libFuzzer under ASan + UBSan, each for SECONDS (default 60), from the seed corpus in
# tests/fuzz/corpus/. Fails on any finding (a crash input is left in build-fuzz/findings/).
#   tools/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
KNUCKLE_EXTRA_PACKAGES="clang-14 libclang-rt-14-dev" tools/setup.sh build-fuzz -DKNUCKLE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p build-fuzz/findings
# One fuzzer a core at a time (each is single-threaded): every target still gets SECONDS of its
# own, in about a third of the wall time on two cores.
fuzz_one() {
  local t=$1 work="build-fuzz/corpus/$1"  # grows here; the committed seeds stay as they are
  mkdir -p "$work"
  echo "fuzz: $t for ${seconds} s" >&2
  if ! build-fuzz/fuzz_$t "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" -max_len=4096 \
       -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$(pwd)/build-fuzz/findings/${t}-" -print_final_stats=1 \
       > "build-fuzz/fuzz_$t.log" 2>&1; then
    echo "fuzz: $t FOUND A FAILURE; the input is in build-fuzz/findings/, the log:" >&2
    tail -n 40 "build-fuzz/fuzz_$t.log" >&2
    return 1
  fi
  echo "fuzz: $t done: $(grep -E "stat::number_of_executed_units" "build-fuzz/fuzz_$t.log" | tail -n 1)" >&2
}
status=0
running=0
for t in ${KNUCKLE_FUZZ_ONLY:-scenario run_folder trials marker paths}; do
  if ((running >= $(nproc))); then
    wait -n || status=1
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
while ((running > 0)); do
  wait -n || status=1
  running=$((running - 1))
done
exit $status
