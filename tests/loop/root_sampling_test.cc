// Root sampling (root_sampling.h) in a run of the plan (plan.h): seeded, it reaches, and it is not
// certainty equivalence's run.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(RootSampling, APerEpisodeRunIsSeededAndReaches) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.1;
  s.planner.seed = 2;
  s.planner.experimental.root_particles = 8;
  const PlanResult r1 = plan_mcts(s), r2 = plan_mcts(s);
  ASSERT_EQ(r1.status, PlanStatus::reached);
  ASSERT_EQ(r1.steps(), r2.steps());
  for (int i = 1; i <= r1.steps(); ++i) EXPECT_EQ(r1.trace[i].action, r2.trace[i].action) << i;
  EXPECT_EQ(r1.total().positive_work, r2.total().positive_work);
  EXPECT_EQ(r1.free_reversals, 0);
  s.planner.experimental.root_particles = 0;  // certainty equivalence: another run
  EXPECT_NE(plan_mcts(s).total().positive_work, r1.total().positive_work);
}
