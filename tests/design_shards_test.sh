#!/usr/bin/env bash
# A design study beyond one machine, as docs/design.md shows it: three shards run by GNU parallel
# (`knuckle design STUDY --shard i/3`), joined with `knuckle design STUDY --merge`, must give the
# designs.csv, report.md and best_plan.csv of the one-process study byte for byte (every figure of
# a design is exact, none is a time).
#   tests/design_shards_test.sh KNUCKLE SOURCE_DIR   (ctest: Design.three_shards_with_gnu_parallel_equal_one_process)
set -euo pipefail
knuckle=$1
src=$(cd "$2" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/knuckle-design-shards-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "design_shards_test: FAILED: $*" >&2
  exit 1
}
command -v parallel >/dev/null || fail "GNU parallel is not installed (tools/setup.sh installs the Debian package parallel)"

# The Fig. 7 study on a coarser lattice, with robustness draws: seconds, not minutes.
cat >"$tmp/study.yaml" <<STUDY
base: $src/models/pinch.yaml
goals:
  - {name: pinch, angles_deg: [85, 25, 20]}
  - {name: wrap, angles_deg: [60, 40, 25]}
variables:
  - {key: problem.tension_step_n, values: [2]}
  - {key: finger.neutral_deg, knuckle: 1, range: [25, 60], steps: 8}
robustness: {sigma: 0.1, draws: 2}
STUDY

parallel --will-cite --halt now,fail=1 -q "$knuckle" design "$tmp/study.yaml" --jobs 1 --quiet --shard {}/3 --out "$tmp/shard{}" \
  ::: 0 1 2 >"$tmp/parallel.log" 2>&1 || { cat "$tmp/parallel.log" >&2; fail "a shard failed under GNU parallel"; }
total=0
for i in 0 1 2; do
  n=$(($(wc -l <"$tmp/shard$i/designs.csv") - 1))
  ((n > 0)) || fail "shard $i/3 evaluated no design ($tmp/shard$i/designs.csv)"
  total=$((total + n))
done
((total == 8)) || fail "the shards evaluated $total designs, the study has 8"
"$knuckle" design "$tmp/study.yaml" --merge "$tmp"/shard{0,1,2} --out "$tmp/merged" --quiet --no-plot >"$tmp/merge.log" 2>&1 ||
  { cat "$tmp/merge.log" >&2; fail "knuckle design --merge of the three shards"; }
"$knuckle" design "$tmp/study.yaml" --jobs 2 --out "$tmp/one" --quiet --no-plot >"$tmp/one.log" 2>&1 ||
  { cat "$tmp/one.log" >&2; fail "the one-process knuckle design"; }
for f in designs.csv report.md best_plan.csv; do
  cmp -s "$tmp/one/$f" "$tmp/merged/$f" || { diff "$tmp/one/$f" "$tmp/merged/$f" | head -n 20 >&2; fail "the merged $f differs from the one-process study's"; }
done
echo "design_shards_test: 3 shards ($total designs) merged equal the one-process study"
