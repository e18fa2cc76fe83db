// The decision problem: the 8 actions and their bounds, keys, the goal test, the target.
#include <gtest/gtest.h>

#include <set>

#include "fixture.h"
#include "knuckle/finger_problem.h"
#include "knuckle/lattice_search.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario pinch() { return shipped("pinch.yaml"); }
}  // namespace

TEST(Actions, NoneLeavesTheBoundsAtTheStart) {
  const FingerProblem prob(nominal_belief(pinch()));
  const FingerState s = prob.start();
  for (int a : {P1_up, P2_up, P3_up, T_up}) EXPECT_TRUE(prob.available(s, a)) << action_name(a);
  for (int a : {P1_down, P2_down, P3_down, T_down}) EXPECT_FALSE(prob.available(s, a)) << action_name(a);
}

TEST(Actions, NoneLeavesTheBoundsAtTheTop) {
  const FingerProblem prob(nominal_belief(pinch()));
  EXPECT_EQ(prob.pressure_steps(), 20);  // 5 psi / 0.25 psi
  EXPECT_EQ(prob.tension_steps(), 150);  // 150 N / 1 N
  const FingerState s{{20, 20, 20}, 150, Eigen::Vector3d::Zero()};
  for (int a : {P1_up, P2_up, P3_up, T_up}) EXPECT_FALSE(prob.available(s, a)) << action_name(a);
  for (int a : {P1_down, P2_down, P3_down, T_down}) EXPECT_TRUE(prob.available(s, a)) << action_name(a);
}

TEST(Actions, RandomWalkStaysInsideAndChangesOneControlByOneStep) {
  const FingerProblem prob(nominal_belief(pinch()));
  Rng rng(11);
  FingerState s = prob.start();
  for (int i = 0; i < 20000; ++i) {
    int a;
    do a = rng.below(8);
    while (!prob.available(s, a));
    StepCost c;
    const FingerState n = prob.step_ideal(s, a, c);
    const Eigen::Vector3d p = prob.pressures_psi(n);
    ASSERT_GE(p.minCoeff(), 0.0);
    ASSERT_LE(p.maxCoeff(), 5.0);
    ASSERT_GE(prob.tension_n(n), 0.0);
    ASSERT_LE(prob.tension_n(n), 150.0);
    int changed = 0;
    for (int j = 0; j < 3; ++j) changed += std::abs(n.p[j] - s.p[j]);
    changed += std::abs(n.t - s.t);
    ASSERT_EQ(changed, 1);
    ASSERT_EQ(prob.successor_key(s, a), prob.key(n));
    ASSERT_GE(c.positive_work, 0.0);
    ASSERT_GE(c.positive_work, c.eq2 - 1e-12);  // clamping only ever removes negative parts
    s = n;
  }
}

TEST(Actions, KeysAreDistinctPerLatticePoint) {
  Scenario sc = pinch();
  sc.problem.pressure_step_psi = 1.0;
  sc.problem.tension_step_n = 10.0;
  const FingerProblem prob(nominal_belief(sc));
  std::set<uint64_t> keys;
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; b <= 5; ++b)
      for (int c = 0; c <= 5; ++c)
        for (int t = 0; t <= 15; ++t) keys.insert(prob.key_of({a, b, c}, t));
  EXPECT_EQ(keys.size(), 6u * 6 * 6 * 16);
}

TEST(Goal, ToleranceIsOneDegreeOnEveryJoint) {
  const Scenario sc = pinch();
  const FingerProblem prob(nominal_belief(sc));
  FingerState s;
  s.dtheta = sc.goal.angles_rad - sc.finger.neutral_rad + Eigen::Vector3d(deg2rad(0.99), -deg2rad(0.99), 0);
  EXPECT_TRUE(prob.is_goal(s));
  s.dtheta[2] += deg2rad(1.01);
  EXPECT_FALSE(prob.is_goal(s));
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
