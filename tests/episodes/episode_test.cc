// Closed-loop episodes in MuJoCo (episode.h run_episode): reaching, honest statuses, determinism,
// the run folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <sstream>
#include <set>
#include <string>

#include "episodes/episode_fixture.h"
#include "fixture.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/io/rng.h"
#include "knuckle/loop/plan.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/records/run_folder.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

namespace {
double deg(double r) { return r * 180 / M_PI; }
}  // namespace

class EpisodeGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(EpisodeGrasp, ReachesTheGoalInMuJoCoAtSigmaZeroAndItsCostsAddUp) {
  const Scenario s = grasp(GetParam());
  ASSERT_TRUE(s.plant.gravity);
  const EpisodeResult r = run_episode(s);
  ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
  EXPECT_LE((r.trace.back().theta_rad - s.goal.angles_rad).cwiseAbs().maxCoeff(), s.goal.tolerance_rad);
  double eq2 = 0, pw = 0;
  for (size_t i = 1; i < r.trace.size(); ++i) {
    eq2 += r.trace[i].cost.eq2;
    pw += r.trace[i].cost.positive_work;
    EXPECT_TRUE(r.trace[i].settled);
    EXPECT_EQ(r.trace[i].mj_state.size(), 1u + 3 + 3 + 3);  // time, qpos, qvel, act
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
  for (const EpisodeRow& w : r.trace) worst = std::max(worst, (w.theta_rad - w.theta_pred_rad).cwiseAbs().maxCoeff());
  EXPECT_LT(deg(worst), 0.05);
}

TEST_P(EpisodeGrasp, ReachesUnderTenPercentNoiseInBothNoiseModes) {
  for (const PlantNoise mode : {PlantNoise::per_action, PlantNoise::per_episode}) {
    Scenario s = grasp(GetParam());
    s.finger.sigma = 0.10;
    s.plant.noise = mode;
    if (mode == PlantNoise::per_episode) s.belief.estimator = EstimatorKind::fit;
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
    for (const EpisodeRow& row : r.trace)
      if (row.t_n == 0) {
        EXPECT_TRUE(at_zero.insert({row.p_psi[0], row.p_psi[1], row.p_psi[2]}).second) << "seed " << seed;
      }
  }
}

// Under water with a per-episode error and the stiffness posterior, the wrap (σ 0.05, seed
// 13) flips a pressure back and forth eighteen times on the way up, each step as the belief
// predicted: two near-equal routes told apart by the search's noise. Holding the course
// (planner.undo_surprise_deg) ends that.
TEST(Episode, AStepThatWentAsPredictedIsNotUndone) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.05;
  s.planner.seed = 13;
  s.belief.estimator = EstimatorKind::posterior;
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

// With exact readings and a belief without transition noise, a root the run stands on again does not
// take the step it took there last time: the plant settles where it settled, so that step would lead
// round the same circle. On this draw (per episode, σ 0.05, gravity on) the posterior puts a goal
// point under 0.01° inside the tolerance that the plant holds under 0.01° outside; without the rule
// the run goes P1+, T−, P1−, T+ round it to the step cap.
TEST(Episode, ARootStoodOnAgainDoesNotRepeatTheStepItTookThere) {
  Scenario s = grasp("pinch");
  s.plant.noise = PlantNoise::per_episode;
  s.plant.gravity = true;
  s.finger.sigma = 0.05;
  s.planner.seed = 454443918;
  const EpisodeResult r = run_episode(s);
  ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
  std::map<std::string, int> last;  // a root's controls -> the action taken there last
  int repeated = 0;
  for (size_t k = 1; k < r.trace.size(); ++k) {
    std::ostringstream root;
    root << r.trace[k - 1].p_psi.transpose() << " " << r.trace[k - 1].t_n;
    const auto it = last.find(root.str());
    repeated += it != last.end() && it->second == r.trace[k].action;
    last[root.str()] = r.trace[k].action;
  }
  EXPECT_EQ(repeated, 0);
  EXPECT_LT(r.steps(), 300);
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
  EXPECT_EQ(e.trace.back().p_psi, opt.trace.back().p_psi);
  EXPECT_EQ(e.trace.back().t_n, opt.trace.back().t_n);
  EXPECT_NEAR(e.total().positive_work, opt.total().positive_work, 0.01 * opt.total().positive_work);
}

// Under per-action noise the offset filter takes part of each draw for a bias: by default (auto) no
// offset is followed there, unless belief.estimator: offset asks; without noise it still absorbs gravity.
TEST(Episode, UnderPerActionNoiseNoOffsetIsFollowedUnlessAsked) {
  auto largest_offset_deg = [](const EpisodeResult& e) {
    double m = 0;
    for (const EpisodeRow& w : e.trace) m = std::max(m, w.offset_rad.cwiseAbs().maxCoeff() * 180 / M_PI);
    return m;
  };
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.10;
  s.planner.seed = 3;
  s.planner.step_cap = 40;
  EXPECT_EQ(largest_offset_deg(run_episode(s)), 0.0);
  s.belief.estimator = EstimatorKind::offset;
  EXPECT_GT(largest_offset_deg(run_episode(s)), 0.05);  // the draws, taken for a bias
  s.belief.estimator = EstimatorKind::automatic;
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
  s.planner.experimental.noise_aware_target = true;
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
  s.planner.experimental.noise_aware_target = false;
  EXPECT_LE(run_episode(s).nodes, one_search);
  EXPECT_LE(plan_mcts(s).nodes, one_search);
}

TEST(Episode, OnOneSeedMuJoCoAndTheEq1WorldMeetTheSameDrawsTakeTheSameStepsAtTheSameCost) {
  // Without gravity the MuJoCo plant settles on Eq. 1 (< 0.05°), and a seed's stiffness draws are the
  // same in both worlds (streams::kStiffnessDraws): the MCTS closed loop and the lattice MDP's policy
  // take the same actions in `episode` and in `plan` and pay the same Eq. 2 (MuJoCo charges the
  // plant's drawn K, as the Eq. 1 world charges its own). What separates the worlds' noise rows is
  // then the plant alone (docs/uncertainty.md, "The noise rows").
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.10;
  s.plant.gravity = false;
  const LatticeMdp mdp(FingerProblem(nominal_belief(s)), LatticeMdpOptions{});
  for (const uint64_t seed : {1000u, 1004u}) {
    s.planner.seed = seed;
    LatticeMdpPolicy policy(mdp);
    const EpisodeResult mcts_mj = run_episode(s), policy_mj = run_episode(s, &policy);
    const PlanResult mcts_eq1 = plan_mcts(s), policy_eq1 = plan_lattice_mdp(s, mdp);
    for (const auto& [mj, eq1] : {std::pair{&mcts_mj, &mcts_eq1}, std::pair{&policy_mj, &policy_eq1}}) {
      ASSERT_EQ(mj->trace.size(), eq1->trace.size()) << seed;
      for (size_t i = 0; i < eq1->trace.size(); ++i) ASSERT_EQ(mj->trace[i].action, eq1->trace[i].action) << seed << " " << i;
      EXPECT_NEAR(mj->total().positive_work, eq1->total().positive_work, 1e-3 * eq1->total().positive_work) << seed;
    }
  }
  // Per episode the plant's error is the quasi-static world's.
  s.plant.noise = PlantNoise::per_episode;
  const EpisodeResult e = run_episode(s);
  EXPECT_LT((e.plant_factor - episode_stiffness_factors(0.10, Rng::derive(s.planner.seed, streams::kQuasiStaticWorld), 3))
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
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
  s.belief.model = BeliefModel::eq1;
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.status, PlanStatus::unreachable);               // … MuJoCo with gravity in air does not
  EXPECT_NE(r.reason.find("in the plant"), std::string::npos) << r.reason;
  EXPECT_LT(r.steps(), 150);
  // Planning on the plant's balance (auto, in air) it knows before the first step.
  s.belief.model = BeliefModel::automatic;
  const EpisodeResult knew = run_episode(s);
  EXPECT_EQ(knew.status, PlanStatus::unreachable);
  EXPECT_EQ(knew.steps(), 0);
  EXPECT_NE(knew.reason.find("under the plant's balance"), std::string::npos) << knew.reason;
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
