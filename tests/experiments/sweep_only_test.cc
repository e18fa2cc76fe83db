// `knuckle sweep --only`: a part run alone gives the rows it gives in the whole sweep, because trials
// keep the whole sweep's numbers and seeds; it writes only its own tables.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "fixture.h"
#include "knuckle/experiments/sweep.h"
#include "knuckle/io/errors.h"
#include "knuckle/records/trials.h"

namespace knuckle {
namespace {

namespace fs = std::filesystem;
using test::read_file;

class SweepOnly : public ::testing::Test {
 protected:
  SweepOptions opts(const std::string& name, std::vector<std::string> only = {}) {
    SweepOptions o;
    o.models_dir = KNUCKLE_MODELS;
    o.out_dir = (base_ / name).string();
    o.world = SweepWorld::quasi_static;  // Eq. 1: the same numbering, in seconds
    o.table1_trials = 2, o.fig7_trials = 1, o.fig8_trials = 1;
    o.noise_trials = 0;  // the noise rows come after the paper's experiments, so their absence moves nothing
    o.quiet = true;
    o.only = std::move(only);
    return o;
  }
  void SetUp() override { base_ = fs::temp_directory_path() / ("knuckle_sweep_only_" + std::to_string(::getpid())); }
  void TearDown() override { fs::remove_all(base_); }
  // Everything of a trial but its timings.
  static std::string row(const TrialResult& r) {
    return std::to_string(r.trial.index) + " " + r.trial.experiment + " " + r.trial.grasp + " " +
           std::to_string(r.trial.seed) + " " + r.status + " " + std::to_string(r.steps) + " " +
           std::to_string(r.cost_pw) + " " + std::to_string(r.cost_eq2) + " " + std::to_string(r.reference.cost_pw);
  }
  fs::path base_;
};

TEST_F(SweepOnly, EachPartAloneGivesItsRowsOfTheWholeSweep) {
  const std::vector<TrialResult> whole = run_sweep(opts("whole"));
  for (const std::string part : {"table1", "fig7", "fig8"}) {
    const std::vector<TrialResult> alone = run_sweep(opts(part, {part}));
    std::vector<std::string> want, got;
    for (const TrialResult& r : whole)
      if (r.trial.experiment == part) want.push_back(row(r));
    for (const TrialResult& r : alone) got.push_back(row(r));
    ASSERT_FALSE(want.empty()) << part;
    EXPECT_EQ(got, want) << part;
    // Only its own tables; Table I alone is Table I of the whole sweep but for the timings.
    for (const char* other : {"table1.csv", "fig7.csv", "fig8.csv", "noise.csv", "fig4.csv"})
      EXPECT_EQ(fs::exists(base_ / part / other), std::string(other).starts_with(part + ".")) << part << " " << other;
  }
  // Fig. 6 alone runs the first Table I trial of each grasp and draws the same paths.
  const std::vector<TrialResult> fig6 = run_sweep(opts("fig6", {"fig6"}));
  ASSERT_EQ(fig6.size(), 2u);
  for (const char* g : {"pinch", "wrap"})
    EXPECT_EQ(read_file(base_ / "fig6" / ("fig6_" + std::string(g) + ".csv")),
              read_file(base_ / "whole" / ("fig6_" + std::string(g) + ".csv")));
  // Fig. 4 (the stiffness map) runs no trial.
  EXPECT_TRUE(run_sweep(opts("fig4", {"fig4"})).empty());
  EXPECT_EQ(read_file(base_ / "fig4" / "fig4.csv"), read_file(base_ / "whole" / "fig4.csv"));
}

TEST_F(SweepOnly, ShardsOfAPartMergeIntoThePart) {
  SweepOptions s0 = opts("s0", {"table1"}), s1 = opts("s1", {"table1"});
  s0.shard = 0, s0.shards = 2;
  s1.shard = 1, s1.shards = 2;
  run_sweep(s0);
  run_sweep(s1);
  merge_sweep({s0.out_dir, s1.out_dir}, opts("merged", {"table1"}));
  const std::vector<TrialResult> merged = parse_trials(read_file(base_ / "merged" / "trials.csv"), "merged");
  EXPECT_EQ(merged.size(), 4u);  // two trials of each grasp
  // The whole sweep's merge expects every trial: a part's shards are not the whole sweep.
  EXPECT_THROW(merge_sweep({s0.out_dir, s1.out_dir}, opts("not_whole")), InputError);
}

}  // namespace
}  // namespace knuckle
