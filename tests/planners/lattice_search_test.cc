// The exact lattice search (lattice_search.h): the shape of its optimum, and the problem's target
// (finger_problem.h) whose closed-form cost bounds it.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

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

TEST(Target, ClosedFormMonotoneCostMatchesItsReplayAndBoundsTheOptimum) {
  for (const char* g : {"pinch", "wrap"}) {
    const Scenario sc = shipped(std::string(g) + ".yaml");
    const FingerProblem prob(nominal_belief(sc));
    const auto& tg = prob.target();
    ASSERT_TRUE(tg.exists) << g;
    EXPECT_TRUE(prob.ideal_is_goal(tg.p, tg.t)) << g;
    // Replay the monotone path: pressures at T = 0, then tension.
    FingerState s = prob.start();
    double pw = 0;
    StepCost c;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < tg.p[j]; ++i) s = prob.step_ideal(s, 2 * j, c), pw += c.positive_work;
    for (int t = 0; t < tg.t; ++t) s = prob.step_ideal(s, T_up, c), pw += c.positive_work;
    EXPECT_NEAR(pw, tg.cost_nmm, 1e-9) << g;
    const PlanResult opt = plan_optimal(sc);
    ASSERT_EQ(opt.status, PlanStatus::reached) << g;
    EXPECT_LE(opt.total().positive_work, tg.cost_nmm + 1e-9) << g;
  }
}
