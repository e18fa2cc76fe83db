// A sweep's trials (trials.h): the plan of trials, their CSV round trip, the merge of shards, and
// every bad field an input error naming the shard.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "knuckle/io/errors.h"
#include "knuckle/records/trials.h"

using namespace knuckle;

namespace {

// Guards against: `--merge` died of "stoi".
TEST(Trials, ANonNumericFieldAndAForeignTrialAreInputErrorsNamingTheShard) {
  TrialPlan o;
  o.table1_trials = 1, o.fig7_trials = 1, o.fig8_trials = 1, o.noise_trials = 1;
  const std::vector<Trial> all = sweep_trials(o);
  std::vector<TrialResult> rs;
  for (const Trial& t : all) {
    TrialResult r;
    r.trial = t;
    r.status = "reached";
    r.steps = 74;
    if (t.experiment == "noise") {
      r.free_reversals = 2;
      r.reference.status = "cut_off";
      r.reference.cost_pw = 12.5;
      if (t.noise == "per_action") r.reference.expected_pw = 189.25;
    }
    rs.push_back(r);
  }
  const std::string text = trials_csv(rs);
  const std::vector<TrialResult> back = parse_trials(text, "s0/trials.csv");
  ASSERT_EQ(back.size(), rs.size());
  EXPECT_EQ(merge_trials({back}, {"s0/trials.csv"}, all).size(), all.size());
  // The noise rows after the paper's experiments (their numbers and seeds unchanged): both grasps,
  // both modes, gravity on and off, three σ; their references survive the round trip (NaN as empty).
  ASSERT_EQ(all.size(), 30u + 24u);
  EXPECT_EQ(all[29].experiment, "fig8");
  for (size_t i = 30; i < all.size(); ++i) {
    EXPECT_EQ(back[i].trial.experiment, "noise");
    EXPECT_EQ(back[i].trial.noise, all[i].noise);
    EXPECT_EQ(back[i].trial.gravity, all[i].gravity);
    EXPECT_EQ(back[i].free_reversals, 2);
    EXPECT_EQ(back[i].reference.status, "cut_off");
    EXPECT_DOUBLE_EQ(back[i].reference.cost_pw, 12.5);
    if (all[i].noise == "per_action") EXPECT_DOUBLE_EQ(back[i].reference.expected_pw, 189.25);
    else EXPECT_TRUE(std::isnan(back[i].reference.expected_pw));
  }
  EXPECT_EQ(back[0].reference.status, "none");
  EXPECT_EQ(back[0].trial.gravity, "scenario");
  EXPECT_EQ(back[0].trial.noise, "scenario");
  // A noise row's seed depends on its grasp, σ and trial only: every mode and gravity of one grasp
  // and σ meets the same draws; different σ or grasps do not.
  std::map<std::pair<std::string, double>, std::set<uint64_t>> seeds;
  for (size_t i = 30; i < all.size(); ++i) seeds[{all[i].grasp, all[i].sigma}].insert(all[i].seed);
  ASSERT_EQ(seeds.size(), 6u);
  std::set<uint64_t> distinct;
  for (const auto& [key, s] : seeds) {
    EXPECT_EQ(s.size(), 1u) << key.first << " " << key.second;
    distinct.insert(*s.begin());
  }
  EXPECT_EQ(distinct.size(), 6u);
  std::string bad_noise = text;
  bad_noise.replace(bad_noise.find(",per_episode,"), 13, ",per_step,");
  try {
    parse_trials(bad_noise, "s0/trials.csv");
    FAIL() << "accepted an unknown noise mode";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("column 'noise'"), std::string::npos) << e.where();
  }

  std::string bad = text;
  bad.replace(bad.find(",74,"), 4, ",lots,");
  try {
    parse_trials(bad, "s0/trials.csv");
    FAIL() << "accepted a non-numeric steps field";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s0/trials.csv");
    EXPECT_EQ(e.where(), "line 2, column 'steps'");
  }
  std::vector<TrialResult> other = back;
  other[3].trial.seed += 1;  // a shard of a sweep with another --seed
  EXPECT_THROW(merge_trials({other}, {"s1/trials.csv"}, all), InputError);
  EXPECT_THROW(merge_trials({back, {back[0]}}, {"a", "b"}, all), InputError);  // twice
  EXPECT_THROW(merge_trials({{back.begin(), back.end() - 1}}, {"a"}, all), InputError);  // one missing
}

}  // namespace
