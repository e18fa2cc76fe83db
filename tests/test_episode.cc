// Closed-loop episodes and the sweep: reaching in MuJoCo, honest statuses, determinism.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "fixture.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/experiments/sweep.h"
#include "knuckle/loop/plan.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

namespace {
double deg(double r) { return r * 180 / M_PI; }

std::string read(const std::string& p) { return read_file(p); }
// A CSV without the columns named (wall-clock times differ from run to run).
std::string drop_columns(const std::string& csv, const std::vector<std::string>& names) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  for (bool header = true; std::getline(in, line); header = false) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) f.push_back(c);
    if (header)
      for (const auto& n : f) keep.push_back(std::find(names.begin(), names.end(), n) == names.end());
    for (size_t i = 0; i < f.size(); ++i)
      if (i >= keep.size() || keep[i]) out += f[i] + ",";
    out += "\n";
  }
  return out;
}
}  // namespace

class EpisodeGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(EpisodeGrasp, ReachesTheGoalInMuJoCoAtSigmaZeroAndItsCostsAddUp) {
  const Scenario s = grasp(GetParam());
  ASSERT_TRUE(s.plant.gravity);
  const EpisodeResult r = run_episode(s);
  ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
  EXPECT_LE((r.rows.back().theta_rad - s.goal.angles_rad).cwiseAbs().maxCoeff(), s.goal.tolerance_rad);
  double eq2 = 0, pw = 0;
  for (size_t i = 1; i < r.rows.size(); ++i) {
    eq2 += r.rows[i].cost.eq2;
    pw += r.rows[i].cost.positive_work;
    EXPECT_TRUE(r.rows[i].settled);
    EXPECT_EQ(r.rows[i].mj_state.size(), 1u + 3 + 3 + 3);  // time, qpos, qvel, act
  }
  EXPECT_NEAR(r.total().eq2, eq2, 1e-9);
  EXPECT_NEAR(r.total().positive_work, pw, 1e-9);
  EXPECT_EQ(r.pressure_reversals, 0);
}

TEST_P(EpisodeGrasp, WithoutGravityObservedAndPredictedAnglesAgree) {
  Scenario s = grasp(GetParam());
  s.plant.gravity = false;
  const EpisodeResult r = run_episode(s);
  ASSERT_EQ(r.status, PlanStatus::reached);
  double worst = 0;
  for (const EpisodeRow& w : r.rows) worst = std::max(worst, (w.theta_rad - w.theta_pred_rad).cwiseAbs().maxCoeff());
  EXPECT_LT(deg(worst), 0.05);
}

TEST_P(EpisodeGrasp, ReachesUnderTenPercentNoiseInBothNoiseModes) {
  for (const PlantNoise mode : {PlantNoise::per_action, PlantNoise::per_episode}) {
    Scenario s = grasp(GetParam());
    s.finger.sigma = 0.10;
    s.plant.noise = mode;
    s.planner.adapt_stiffness = mode == PlantNoise::per_episode;
    int reached = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      s.planner.seed = seed;
      reached += run_episode(s).status == PlanStatus::reached;
    }
    EXPECT_GE(reached, 5) << to_string(mode);
  }
}

INSTANTIATE_TEST_SUITE_P(Grasps, EpisodeGrasp, ::testing::Values("pinch", "wrap"));

TEST(Episode, GravityOffPinchUnderNoiseReachesWithoutFreeDithering) {
  // Guards against free dithering: from (45°, 0, 0) with gravity off at σ = 0.10 a planner without
  // the rule flips P1 between 0 and 0.25 psi at T = 0 (reversals all free in Eq. 2) to the step cap.
  Scenario s = grasp("pinch");
  s.finger.neutral_rad[0] = 45 * M_PI / 180;
  s.finger.sigma = 0.10;
  s.plant.gravity = false;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    s.planner.seed = seed;
    const EpisodeResult r = run_episode(s);
    EXPECT_EQ(r.status, PlanStatus::reached) << "seed " << seed << ": " << r.reason;
    EXPECT_EQ(r.free_reversals, 0) << "seed " << seed;
    std::set<std::array<double, 3>> at_zero;  // no zero-tension point is stood on twice
    for (const EpisodeRow& row : r.rows)
      if (row.t_n == 0) {
        EXPECT_TRUE(at_zero.insert({row.p_psi[0], row.p_psi[1], row.p_psi[2]}).second) << "seed " << seed;
      }
  }
}

// Under water with a per-episode error and the stiffness posterior, the wrap (σ 0.05, seed
// 9) flipped P1 between 0.5 and 0.75 psi sixteen times on the way up, each step exactly as the belief
// predicted (within 0.02°): two near-equal routes told apart by the search's noise. Holding the
// course (planner.undo_surprise_deg) ends that.
TEST(Episode, AStepThatWentAsPredictedIsNotUndone) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.05;
  s.planner.seed = 9;
  s.planner.stiffness_posterior = true;
  const EpisodeResult held = run_episode(s);
  s.planner.undo_surprise_deg = 0;
  const EpisodeResult flipped = run_episode(s);
  ASSERT_EQ(held.status, PlanStatus::reached);
  ASSERT_EQ(flipped.status, PlanStatus::reached);
  EXPECT_GE(flipped.pressure_reversals, 8);
  EXPECT_EQ(held.reversals, 0);
  EXPECT_LT(held.total().positive_work, 0.9 * flipped.total().positive_work);
  // (A noisy belief is left alone: Loop.HoldingTheCourseLeavesANoisyBeliefAlone.)
}

// The per-action reference of the sweep's noise rows runs in MuJoCo: without noise the MDP's policy is
// the lattice optimum, and without gravity MuJoCo settles on Eq. 1, so the episode walks the optimum.
TEST(Episode, TheLatticeMdpPolicyIsAPlannerOfTheClosedLoop) {
  Scenario s = grasp("pinch");
  s.plant.gravity = false;
  s.finger.sigma = 0;
  validate(s);
  const LatticeMdp mdp{FingerProblem(nominal_belief(s))};
  ASSERT_TRUE(mdp.solved());
  LatticeMdpPolicy policy(mdp);
  const EpisodeResult e = run_episode(s, &policy);
  const PlanResult opt = plan_optimal(s);
  ASSERT_EQ(e.status, PlanStatus::reached) << e.reason;
  // Equal-cost paths differ only in the order of free steps: the same length, end and cost.
  ASSERT_EQ(e.steps(), opt.steps());
  EXPECT_EQ(e.rows.back().p_psi, opt.trace.back().p_psi);
  EXPECT_EQ(e.rows.back().t_n, opt.trace.back().t_n);
  EXPECT_NEAR(e.total().positive_work, opt.total().positive_work, 0.01 * opt.total().positive_work);
}

// Under per-action noise the offset filter takes part of each draw for a bias: by default no offset
// is followed there (planner.offset_under_action_noise); without noise it still absorbs gravity.
TEST(Episode, UnderPerActionNoiseNoOffsetIsFollowedUnlessAsked) {
  auto largest_offset_deg = [](const EpisodeResult& e) {
    double m = 0;
    for (const EpisodeRow& w : e.rows) m = std::max(m, w.offset_rad.cwiseAbs().maxCoeff() * 180 / M_PI);
    return m;
  };
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.10;
  s.planner.seed = 3;
  s.planner.step_cap = 40;
  EXPECT_EQ(largest_offset_deg(run_episode(s)), 0.0);
  s.planner.offset_under_action_noise = true;
  EXPECT_GT(largest_offset_deg(run_episode(s)), 0.05);  // the draws, taken for a bias
  s.planner.offset_under_action_noise = false;
  s.finger.sigma = 0;
  EXPECT_GT(largest_offset_deg(run_episode(s)), 0.0);  // gravity under water, net of buoyancy
}

// Where the estimate is the nominal model (per action, no offset followed) the belief does not
// move, and the episode keeps its tree across steps as the Eq. 1 world's plan does: the same
// planner in both worlds. Built afresh each step, a noise-aware rollout target made the MuJoCo wrap
// dither P2 under 64 N for 200 steps (this seed: 491 N·mm, 206 pressure reversals) where the Eq. 1
// world reached in 104 steps.
TEST(Episode, WhereTheBeliefStaysTheTreeIsKeptAsInTheEq1World) {
  Scenario s = grasp("wrap");
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(30), 0, 0);
  s.finger.sigma = 0.05;
  s.plant.gravity = false;
  s.planner.seed = 24757;
  s.planner.noise_aware_target = true;
  const EpisodeResult e = run_episode(s);
  const PlanResult p = plan_mcts(s);
  const size_t one_search = static_cast<size_t>(s.planner.mcts.iterations) + 1;
  EXPECT_GT(e.nodes, one_search);  // a tree that outlived its step
  EXPECT_GT(p.nodes, one_search);
  ASSERT_EQ(e.status, PlanStatus::reached);
  EXPECT_EQ(e.pressure_reversals, 0);
  EXPECT_LT(e.steps(), 120);
  // Per episode the posterior moves the belief every step: a tree per step, in both worlds.
  s.plant.noise = PlantNoise::per_episode;
  s.planner.noise_aware_target = false;
  EXPECT_LE(run_episode(s).nodes, one_search);
  EXPECT_LE(plan_mcts(s).nodes, one_search);
}

TEST(Episode, UnreachableNeutralEndsAtOnceWithTheReason) {
  Scenario s = grasp("pinch");
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(25), 0, 0);
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.status, PlanStatus::unreachable);
  EXPECT_NE(r.reason.find("K_max/K_min"), std::string::npos) << r.reason;
  EXPECT_EQ(r.steps(), 0);
  EXPECT_LT(r.wall_s, 5.0);
}

TEST(Episode, GravityInAirTakesWrapFromFortyFiveDegreesOutOfReachAndItSaysSo) {
  Scenario s = grasp("wrap");
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(45), 0, 0);
  s.plant.medium = Medium::air;
  ASSERT_TRUE(check_reachability(s.finger, s.goal).reachable);  // Eq. 1 reaches it …
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.status, PlanStatus::unreachable);               // … MuJoCo with gravity in air does not
  EXPECT_NE(r.reason.find("in the plant"), std::string::npos) << r.reason;
  EXPECT_LT(r.steps(), 150);
  s.plant.gravity = false;
  EXPECT_EQ(run_episode(s).status, PlanStatus::reached);
  // Under water (the default) the links weigh 9 % of that: it reaches, as Eq. 1 says.
  s.plant.gravity = true;
  s.plant.medium = Medium::water;
  EXPECT_EQ(run_episode(s).status, PlanStatus::reached);
}

TEST(Episode, SameSeedSameTraceAndRunFolderIsComplete) {
  Scenario s = grasp("wrap");
  s.finger.sigma = 0.10;
  s.planner.seed = 7;
  const EpisodeResult a = run_episode(s), b = run_episode(s);
  EXPECT_EQ(drop_columns(episode_csv(a), {"plan_s"}), drop_columns(episode_csv(b), {"plan_s"}));
  s.planner.seed = 8;
  EXPECT_NE(drop_columns(episode_csv(run_episode(s)), {"plan_s"}), drop_columns(episode_csv(a), {"plan_s"}));

  const fs::path dir = fs::temp_directory_path() / ("knuckle_run_" + std::to_string(::getpid()));
  write_run_folder(dir.string(), s, a);
  EXPECT_EQ(read((dir / "trace.csv").string()), episode_csv(a));
  EXPECT_NE(read((dir / "summary.json").string()).find("\"status\": \""), std::string::npos);
  const Scenario again = load_scenario((dir / "scenario.yaml").string());  // the scenario as run
  EXPECT_EQ(again.finger.sigma, 0.10);
  EXPECT_EQ(again.planner.seed, 8u);
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().string().find(dir.filename().string() + ".tmp."), std::string::npos);
  fs::remove_all(dir);
}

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
  SweepOptions one = opts("one"), two = opts("two");
  one.jobs = 1;
  two.jobs = 2;
  run_sweep(one);
  run_sweep(two);
  const std::string whole = drop_columns(read(one.out_dir + "/trials.csv"), times);
  EXPECT_EQ(whole, drop_columns(read(two.out_dir + "/trials.csv"), times));
  EXPECT_GT(std::count(whole.begin(), whole.end(), '\n'), 30);

  SweepOptions s0 = opts("s0"), s1 = opts("s1"), merged = opts("merged");
  s0.shard = 0, s0.shards = 2;
  s1.shard = 1, s1.shards = 2;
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
  EXPECT_EQ(std::count(variants.begin(), variants.end(), '\n'), 11) << variants;
  EXPECT_EQ(variants.find("unreachable"), std::string::npos) << variants;
  EXPECT_NE(variants.find("pinch,no gravity,reached,74,98.6"), std::string::npos) << variants;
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
      if (r.status == "reached" && r.reference.status == "reached")
        EXPECT_GE(r.cost_pw, r.reference.cost_pw - 1e-9) << r.trial.grasp << " sigma " << r.trial.sigma;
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

TEST(Episode, WritesTheTraceAndSummaryItIsAskedFor) {
  // `--out` and `--summary-json` were accepted and silently ignored by `episode`.
  const fs::path dir = fs::temp_directory_path() / ("knuckle-episode-out-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string csv = (dir / "trace.csv").string(), json = (dir / "summary.json").string();
  const CliRun ok = cli("episode " + model("pinch.yaml") + " --quiet --out " + csv + " --summary-json " + json);
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_EQ(read(csv).rfind("step,action,p1_psi", 0), 0u);
  EXPECT_NE(read(json).find("\"status\": \"reached\""), std::string::npos) << read(json);
  const CliRun bad = cli("episode " + model("pinch.yaml") + " --quiet --out " + (dir / "trace.json").string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--out"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "trace.json"));
  fs::remove_all(dir);
}
