// The sweep (sweep.h run_sweep, merge_sweep): threads and shards change no result, the tables mark
// what was not reached, the noise rows pair each trial with its exact reference, in both worlds.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "episodes/episode_fixture.h"
#include "fixture.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/experiments/sweep.h"
#include "knuckle/io/errors.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/records/trials.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

class SweepTest : public ::testing::Test {
 protected:
  SweepOptions opts(const std::string& name) {
    SweepOptions o;
    o.models_dir = KNUCKLE_MODELS;
    o.out_dir = (base_ / name).string();
    o.table1_trials = 2;
    o.fig7_trials = 1;
    o.fig8_trials = 1;
    o.noise_trials = 0;  // the noise rows have their own test
    o.quiet = true;
    o.plant_variants = false;
    return o;
  }
  void SetUp() override { base_ = fs::temp_directory_path() / ("knuckle_sweep_" + std::to_string(::getpid())); }
  void TearDown() override { fs::remove_all(base_); }
  fs::path base_;
};

TEST_F(SweepTest, ThreadCountDoesNotChangeResultsAndShardsMergedEqualTheWhole) {
  const std::vector<std::string> times = {"planning_s", "wall_s", "planning_s_mean", "planning_s_sd", "wall_s_mean"};
  // One thread for the whole sweep, two for each shard: the merged shards equal the whole in
  // every column but the times, so neither the thread count nor the sharding changes a result.
  SweepOptions one = opts("one");
  one.jobs = 1;
  run_sweep(one);
  const std::string whole = drop_columns(read(one.out_dir + "/trials.csv"), times);
  EXPECT_GT(std::count(whole.begin(), whole.end(), '\n'), 30);

  SweepOptions s0 = opts("s0"), s1 = opts("s1"), merged = opts("merged");
  s0.shard = 0, s0.shards = 2;
  s1.shard = 1, s1.shards = 2;
  s0.jobs = s1.jobs = 2;
  run_sweep(s0);
  run_sweep(s1);
  EXPECT_FALSE(fs::exists(s0.out_dir + "/table1.csv"));  // a shard does not aggregate
  merge_sweep({s0.out_dir, s1.out_dir}, merged);
  EXPECT_EQ(whole, drop_columns(read(merged.out_dir + "/trials.csv"), times));
  for (const char* f : {"table1.csv", "fig7.csv", "fig8.csv"})
    EXPECT_EQ(drop_columns(read(one.out_dir + "/" + f), times), drop_columns(read(merged.out_dir + "/" + f), times)) << f;
  EXPECT_EQ(read(one.out_dir + "/fig6_pinch.csv"), read(merged.out_dir + "/fig6_pinch.csv"));
  // A shard missing is an error, not a silently smaller table.
  EXPECT_THROW(merge_sweep({s0.out_dir}, opts("partial")), InputError);
}

TEST_F(SweepTest, TablesMarkUnreachablePointsAndReportTheReachedOnes) {
  SweepOptions o = opts("marks");
  o.plant_variants = true;
  run_sweep(o);
  // Every plant variant reaches both grasps; without gravity MuJoCo settles on Eq. 1 (< 0.05°), and the
  // stiffening knuckle is where Eq. 1 is furthest off.
  const std::string variants = read(o.out_dir + "/plant_variants.csv");
  EXPECT_EQ(std::count(variants.begin(), variants.end(), '\n'), 19) << variants;
  EXPECT_EQ(variants.find("unreachable"), std::string::npos) << variants;
  EXPECT_NE(variants.find("pinch,no gravity,eq1,reached,74,98.6"), std::string::npos) << variants;
  // Planning on the plant's balance, each option's closed loop and its model's optimum executed open
  // loop are within 3 % of that optimum (columns 9 and 12: ratio, open_loop_ratio).
  int plant_rows = 0;
  std::istringstream lines(variants);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> c;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) c.push_back(cell);
    if (c.size() < 13 || c[2] != "plant") continue;
    ++plant_rows;
    EXPECT_NEAR(std::stod(c[8]), 1.0, 0.03) << line;
    EXPECT_EQ(c[9], "reached") << line;
    EXPECT_NEAR(std::stod(c[11]), 1.0, 0.03) << line;
  }
  EXPECT_EQ(plant_rows, 8);
  const std::string fig7 = read(o.out_dir + "/fig7.md");
  EXPECT_NE(fig7.find("| pinch | 25 | unreachable |"), std::string::npos) << fig7;
  EXPECT_NE(fig7.find("| wrap | 60 | unreachable |"), std::string::npos) << fig7;
  EXPECT_NE(fig7.find("| pinch | 50 | 1/1 |"), std::string::npos) << fig7;
  const std::string t1 = read(o.out_dir + "/table1.md");
  EXPECT_NE(t1.find("| pinch | 2/2 |"), std::string::npos) << t1;
  EXPECT_NE(t1.find("153.4"), std::string::npos);  // the paper's figure beside ours
}

// The noise rows, each trial against its exact reference, in the quasi-static world where
// both references are exact: per episode the oracle of the draw is a lower bound on every run of
// that draw; per action the reference is plan_lattice_mdp of the same scenario and seed.
TEST_F(SweepTest, NoiseRowsMeasureEachTrialAgainstItsExactReference) {
  SweepOptions q = opts("noise");
  q.world = SweepWorld::quasi_static;
  q.table1_trials = 1, q.noise_trials = 1;
  const std::vector<TrialResult> rs = run_sweep(q);
  int noise = 0, per_action_checked = 0;
  for (const TrialResult& r : rs) {
    if (r.trial.experiment != "noise") {
      EXPECT_EQ(r.reference.status, "none");
      continue;
    }
    ++noise;
    EXPECT_EQ(r.trial.gravity, "off");  // Eq. 1 has no gravity: one row, not two equal ones
    Scenario s = load_scenario(std::string(KNUCKLE_MODELS) + "/" + r.trial.grasp + ".yaml");
    s.finger.neutral_rad[0] = r.trial.neutral1_deg * M_PI / 180;
    s.finger.sigma = r.trial.sigma;
    s.planner.seed = r.trial.seed;
    if (r.trial.noise == "per_episode") {
      s.plant.noise = PlantNoise::per_episode;
      const PlanResult oracle = plan_oracle(s);
      EXPECT_EQ(r.reference.status, to_string(oracle.status));
      EXPECT_DOUBLE_EQ(r.reference.cost_pw, oracle.total().positive_work);
      EXPECT_TRUE(std::isnan(r.reference.expected_pw));
      if (r.status == "reached" && r.reference.status == "reached") {
        EXPECT_GE(r.cost_pw, r.reference.cost_pw - 1e-9) << r.trial.grasp << " sigma " << r.trial.sigma;
      }
    } else if (r.trial.sigma == 0.10) {  // one σ a grasp: each check solves the MDP again
      const PlanResult ref = plan_lattice_mdp(s);
      EXPECT_EQ(r.reference.status, to_string(ref.status));
      EXPECT_DOUBLE_EQ(r.reference.cost_pw, ref.status == PlanStatus::reached ? ref.total().positive_work : 0);
      EXPECT_DOUBLE_EQ(r.reference.expected_pw, ref.expected_nmm);
      ++per_action_checked;
    }
  }
  EXPECT_EQ(noise, 12);
  EXPECT_EQ(per_action_checked, 2);
  // The table: one row per grasp, mode and σ, with its reference and ratio.
  const std::string md = read(q.out_dir + "/noise.md"), csv = read(q.out_dir + "/noise.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13) << csv;
  EXPECT_NE(md.find("| pinch | per episode | off | 0.1 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| wrap | per action | off | 0.05 | "), std::string::npos) << md;
}

// In MuJoCo the references pair with the trial's own plant: per episode the oracle of the draw the
// trial's plant made, per action the MDP's policy in the same plant on the same seed (one trial each,
// gravity on, rebuilt here from the trial's fields).
TEST_F(SweepTest, NoiseRowsInMuJoCoPairEachTrialWithItsOwnPlant) {
  SweepOptions o = opts("noise_mujoco");
  o.table1_trials = 1, o.noise_trials = 1;
  const std::vector<TrialResult> rs = run_sweep(o);
  int checked = 0;
  for (const TrialResult& r : rs) {
    if (r.trial.experiment != "noise" || r.trial.gravity != "on" || r.trial.sigma != 0.05) continue;
    Scenario s = load_scenario(std::string(KNUCKLE_MODELS) + "/" + r.trial.grasp + ".yaml");
    s.finger.neutral_rad[0] = r.trial.neutral1_deg * M_PI / 180;
    s.finger.sigma = r.trial.sigma;
    s.planner.seed = r.trial.seed;
    s.plant.gravity = true;
    if (r.trial.noise == "per_episode") {
      s.plant.noise = PlantNoise::per_episode;
      const EpisodeResult e = run_episode(s);
      EXPECT_DOUBLE_EQ(r.cost_pw, e.total().positive_work);
      EXPECT_NEAR(r.reference.cost_pw, plan_optimal_for(s, e.plant_factor).total().positive_work, 1e-6);
    } else {
      const LatticeMdp mdp{FingerProblem(nominal_belief(s))};
      LatticeMdpPolicy policy(mdp);
      const EpisodeResult ref = run_episode(s, &policy);
      EXPECT_EQ(r.reference.status, to_string(ref.status));
      EXPECT_NEAR(r.reference.cost_pw, ref.total().positive_work, 1e-6);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 4);  // two grasps, two modes
}

TEST_F(SweepTest, TheQuasiStaticWorldIsThePlanAndItsShardsDoNotMixWithMuJoCos) {
  SweepOptions q = opts("qs");
  q.world = SweepWorld::quasi_static;
  const std::vector<TrialResult> rs = run_sweep(q);
  // Each trial is `knuckle plan` of its scenario: Table I's first pinch trial costs what plan_mcts does.
  Scenario s = load_scenario(std::string(KNUCKLE_MODELS) + "/pinch.yaml");
  const TrialResult& first = rs[0];
  ASSERT_EQ(first.trial.experiment, "table1");
  ASSERT_EQ(first.trial.grasp, "pinch");
  s.planner.seed = first.trial.seed;
  EXPECT_DOUBLE_EQ(first.cost_pw, plan_mcts(s).total().positive_work);
  EXPECT_EQ(first.trial.world, "quasi_static");
  EXPECT_NE(read(q.out_dir + "/trials.csv").find(",quasi_static,"), std::string::npos);
  EXPECT_NE(read(q.out_dir + "/table1.md").find("World: quasi-static Eq. 1"), std::string::npos);
  // Fig. 4's stiffness band: K0 (1 + α P)(1 ± σ) at 5 psi, σ 0.10: 250 × 1.1.
  EXPECT_NE(read(q.out_dir + "/fig4.csv").find("5.00,250.0000,0.10,200.0000,225.0000,275.0000,300.0000"),
            std::string::npos);
  // A quasi-static shard cannot be merged into a MuJoCo sweep.
  SweepOptions s0 = opts("q0");
  s0.world = SweepWorld::quasi_static;
  s0.shard = 0, s0.shards = 2;
  run_sweep(s0);
  SweepOptions s1 = opts("m1");
  s1.shard = 1, s1.shards = 2;
  run_sweep(s1);
  try {
    merge_sweep({s0.out_dir, s1.out_dir}, opts("mixed"));
    ADD_FAILURE() << "mixed worlds merged";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quasi_static world"), std::string::npos) << e.what();
  }
}
