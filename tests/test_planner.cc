// The planner against the exact lattice optimum, its statuses, and its determinism.
#include <gtest/gtest.h>

#include <chrono>

#include "fixture.h"
#include "knuckle/lattice_search.h"
#include "knuckle/planner.h"
#include "knuckle/trace.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario grasp(const std::string& name) { return shipped(name + ".yaml"); }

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
    // The target is 1.10; the design does much better, so hold it to that.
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

TEST(Planner, SameSeedGivesTheIdenticalTrace) {
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.10;
  s.planner.seed = 42;
  const PlanResult a = plan_mcts(s), b = plan_mcts(s);
  // The CSV holds every control, angle and cost to 9 significant digits; plan_s is wall time.
  auto without_time = [](PlanResult r) {
    for (auto& row : r.trace) row.plan_s = 0;
    return trace_csv(r);
  };
  EXPECT_EQ(without_time(a), without_time(b));
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (size_t i = 0; i < a.trace.size(); ++i) EXPECT_EQ(a.trace[i].theta_rad, b.trace[i].theta_rad);
}

TEST(Planner, DifferentSeedsUnderNoiseGiveDifferentTraces) {
  Scenario s = grasp("wrap");
  s.finger.sigma = 0.10;
  s.planner.seed = 1;
  const PlanResult a = plan_mcts(s);
  s.planner.seed = 2;
  const PlanResult b = plan_mcts(s);
  EXPECT_NE(trace_csv(a), trace_csv(b));
}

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

TEST(LatticeSearch, OptimalPathIsMonotoneForTheDefaultGrasps) {
  for (const char* g : {"pinch", "wrap"}) {
    const PlanResult opt = plan_optimal(grasp(g));
    EXPECT_EQ(opt.reversals, 0) << g;
    // Pressure while the tendon is slack, tension last (the structure Eq. 2 rewards). The first
    // tension step is free (Δθ_i−1 = 0), so the optimum may take it before pumping: ties.
    for (const auto& row : opt.trace)
      if (row.action >= 0 && row.action < T_up) {
        EXPECT_LE(row.t_n, 1.0) << g << " step " << row.step;
      }
  }
}
