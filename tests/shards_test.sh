#!/usr/bin/env bash
# A sweep beyond one machine, as docs/results.md shows it: four shards run by GNU parallel
# (`knuckle sweep --shard i/4`), joined with `knuckle sweep --merge`, must give the CSV files of
# the one-process sweep with the same seed, equal in every column but the times
# (tests/compare_sweep_csv.py). Small trial counts keep it to seconds; the comparator is checked
# to fail on a changed value and to ignore a changed time, so a pass means something.
#   tests/shards_test.sh KNUCKLE SOURCE_DIR
#   (ctest: Sweep.four_shards_with_gnu_parallel_equal_one_process)
set -euo pipefail
knuckle=$1
src=$(cd "$2" && pwd)
compare=("/usr/bin/python3" "$src/tests/compare_sweep_csv.py")  # Debian's python3, not a pyenv one on PATH
tmp=$(mktemp -d "${TMPDIR:-/tmp}/knuckle-shards-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

fail() {
  echo "shards_test: FAILED: $*" >&2
  exit 1
}
command -v parallel >/dev/null || fail "GNU parallel is not installed (tools/setup.sh installs the Debian package parallel)"

# The same experiments everywhere: seed, trial counts, models.
# The quasi-static world: sharding is the same in either world, and the in-process sweep tests
# (tests/experiments/sweep_test.cc) shard the MuJoCo world.
sweep=(sweep --models "$src/models" --world quasi_static --seed 7 --table1-trials 2 --fig7-trials 1 --fig8-trials 2 --noise-trials 1 --quiet)

# --halt now,fail=1: the first shard that fails stops the others and parallel exits non-zero.
parallel --will-cite --halt now,fail=1 -q "$knuckle" "${sweep[@]}" --jobs 1 --shard {}/4 --out "$tmp/shards/{}" \
  ::: 0 1 2 3 >"$tmp/parallel.log" 2>&1 || { cat "$tmp/parallel.log" >&2; fail "a shard failed under GNU parallel"; }
total=0
for i in 0 1 2 3; do
  n=$(($(wc -l <"$tmp/shards/$i/trials.csv") - 1))
  ((n > 0)) || fail "shard $i/4 ran no trials ($tmp/shards/$i/trials.csv)"
  total=$((total + n))
done

"$knuckle" "${sweep[@]}" --merge "$tmp"/shards/{0,1,2,3} --out "$tmp/merged" --no-plot >"$tmp/merge.log" 2>&1 ||
  { cat "$tmp/merge.log" >&2; fail "knuckle sweep --merge of the four shards"; }
"$knuckle" "${sweep[@]}" --jobs 2 --out "$tmp/one" --no-plot >"$tmp/one.log" 2>&1 ||
  { cat "$tmp/one.log" >&2; fail "the one-process knuckle sweep"; }
one=$(($(wc -l <"$tmp/one/trials.csv") - 1))
((total == one)) || fail "the shards ran $total trials, the one-process sweep $one"

"${compare[@]}" "$tmp/one" "$tmp/merged" || fail "the merged shards differ from the one-process sweep (above)"

# The comparator itself: a changed cost must fail it, a changed time must not.
# Sets column $2 of line 2 of CSV $1 to $3.
set_value() {
  awk -F, -v OFS=, -v col="$2" -v val="$3" \
    'NR == 1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; if (!c) exit 1 } NR == 2 { $c = val } { print }' \
    "$1" >"$1.new" && mv "$1.new" "$1"
}
cp -r "$tmp/merged" "$tmp/perturbed"
set_value "$tmp/perturbed/trials.csv" planning_s 12345.000000 || fail "trials.csv has no column planning_s"
set_value "$tmp/perturbed/table1.csv" wall_s_mean 12345.0000 || fail "table1.csv has no column wall_s_mean"
"${compare[@]}" "$tmp/one" "$tmp/perturbed" >/dev/null || fail "the comparator did not ignore a changed time"
set_value "$tmp/perturbed/fig8.csv" cost_positive_work_mean 1.2345 || fail "fig8.csv has no column cost_positive_work_mean"
if "${compare[@]}" "$tmp/one" "$tmp/perturbed" 2>"$tmp/compare.log"; then
  fail "the comparator accepted a changed cost in fig8.csv"
fi
grep -q "fig8.csv: line 2, column 'cost_positive_work_mean'" "$tmp/compare.log" ||
  fail "the comparator's message does not name fig8.csv, line 2, cost_positive_work_mean: $(cat "$tmp/compare.log")"
echo "shards_test: 4 shards ($total trials) merged equal the one-process sweep in every column but the times"
