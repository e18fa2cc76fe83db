// A plan's records (trace.h): the same seed writes the identical trace CSV and different seeds
// under noise different ones.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/records/trace.h"

using namespace knuckle;
using namespace knuckle::test;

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
