// The plan (plan.h plan_mcts: the MCTS planner in the loop with Eq. 1 as the world) against the
// exact lattice optimum, and its statuses.
#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
void expect_consistent(const FingerProblem& prob, const PlanResult& r) {
  double eq2 = 0, pw = 0;
  for (size_t i = 1; i < r.trace.size(); ++i) {
    eq2 += r.trace[i].cost.eq2;
    pw += r.trace[i].cost.positive_work;
    EXPECT_NEAR(r.trace[i].cumulative.eq2, eq2, 1e-9);
    EXPECT_NEAR(r.trace[i].cumulative.positive_work, pw, 1e-9);
  }
  if (r.status == PlanStatus::reached) {
    const TraceRow& f = r.trace.back();
    EXPECT_LE((f.theta_rad - prob.goal().angles_rad).cwiseAbs().maxCoeff(), prob.goal().tolerance_rad + 1e-12);
  }
}
}  // namespace

class PlannerGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(PlannerGrasp, ReachesWithinTwoPercentOfTheExactOptimumAtSigmaZero) {
  const Scenario s = grasp(GetParam());
  const PlanResult opt = plan_optimal(s);
  ASSERT_EQ(opt.status, PlanStatus::reached);
  for (uint64_t seed : {1, 2, 3}) {
    Scenario t = s;
    t.planner.seed = seed;
    const PlanResult r = plan_mcts(t);
    ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
    // The target is 1.10 × the optimum (docs/results.md, "Figures"); the design does much better,
    // so hold it to that.
    EXPECT_LE(r.total().positive_work, 1.02 * opt.total().positive_work);
    EXPECT_LE(r.steps(), opt.steps() + 4);  // no wandering
    EXPECT_EQ(r.pressure_reversals, 0);
    expect_consistent(FingerProblem(nominal_belief(t)), r);
  }
  expect_consistent(FingerProblem(nominal_belief(s)), opt);
}

TEST_P(PlannerGrasp, ReachesUnderTenPercentStiffnessNoise) {
  Scenario s = grasp(GetParam());
  s.finger.sigma = 0.10;
  int reached = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    s.planner.seed = seed;
    const PlanResult r = plan_mcts(s);
    reached += r.status == PlanStatus::reached;
    expect_consistent(FingerProblem(nominal_belief(s)), r);
  }
  EXPECT_GE(reached, 5);
}

INSTANTIATE_TEST_SUITE_P(Grasps, PlannerGrasp, ::testing::Values("pinch", "wrap"));

TEST(Planner, SampledNoiseModelAlsoPlansAndIsSeeded) {
  Scenario s = grasp("pinch");
  s.planner.mcts.noise = NoiseModel::sampled;
  const PlanResult r = plan_mcts(s);  // σ = 0: sampling changes nothing
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_NEAR(r.total().positive_work, plan_optimal(s).total().positive_work, 1e-9);
}

TEST(Planner, UnreachableNeutralIsReportedAtOnce) {
  Scenario s = grasp("pinch");
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(25), 0, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_mcts(s);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, PlanStatus::unreachable);
  EXPECT_NE(r.reason.find("K_max/K_min"), std::string::npos) << r.reason;
  EXPECT_EQ(r.steps(), 0);
  EXPECT_LT(secs, 1.0);  // a verdict, not a 100 s wait (a bound, not a benchmark)
  EXPECT_EQ(plan_optimal(s).status, PlanStatus::unreachable);
}

TEST(Planner, GoalOffTheLatticeIsUnreachableWithTheReason) {
  // Reachable with continuous controls, but with 2.5 psi steps no pressure lattice value puts the
  // middle joint within a 0.1° band for any tension that also fits the other joints.
  Scenario s = grasp("pinch");
  s.problem.pressure_step_psi = 2.5;
  s.goal.tolerance_rad = deg2rad(0.1);
  const PlanResult r = plan_mcts(s);
  ASSERT_EQ(r.status, PlanStatus::unreachable);
  EXPECT_NE(r.reason.find("lattice"), std::string::npos) << r.reason;
}

TEST(Planner, PrintedEq2MakesThePlannerFarmPressureCycles) {
  // docs/DESIGN.md §2: minimising the signed Eq. 2 rewards releasing pressure. The planner is not
  // changed for it; it is measured (`knuckle bench` reports the figures).
  Scenario s = grasp("pinch");
  s.problem.cost = CostMode::eq2;
  s.planner.step_cap = 300;
  const PlanResult r = plan_mcts(s);
  EXPECT_GT(r.pressure_reversals, 10);
  EXPECT_LT(r.total().eq2, 0.0);
}

TEST(Planner, NeverReturnsToAZeroTensionPointItStoodOn) {
  // Nothing can be gained by coming back to a T = 0 lattice point (Δθ = 0 there whatever
  // the stiffness), so the planner does not; with positive work a run has no free reversal.
  for (const char* g : {"pinch", "wrap"})
    for (const PlantNoise noise : {PlantNoise::per_action, PlantNoise::per_episode})
      for (uint64_t seed = 1; seed <= 4; ++seed) {
        Scenario s = grasp(g);
        s.finger.sigma = 0.10;
        s.finger.neutral_rad[0] = deg2rad(45);
        s.plant.noise = noise;
        s.planner.seed = seed;
        const PlanResult r = plan_mcts(s);
        // Per episode a run may end in a limit cycle under tension or on a draw that leaves no goal
        // (the bench's per-episode block); neither is dithering at a free state.
        if (noise == PlantNoise::per_action) {
          EXPECT_EQ(r.status, PlanStatus::reached) << g << " seed " << seed;
        }
        EXPECT_EQ(r.free_reversals, 0) << g << " seed " << seed;
        std::set<std::array<double, 3>> at_zero;
        for (const TraceRow& row : r.trace)
          if (row.t_n == 0) {
            EXPECT_TRUE(at_zero.insert({row.p_psi[0], row.p_psi[1], row.p_psi[2]}).second)
                << g << " seed " << seed << " step " << row.step;
          }
      }
}
