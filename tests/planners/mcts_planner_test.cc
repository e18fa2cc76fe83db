// The MCTS planner (mcts_planner.h) on its own: its probe (ProbeRule) opens a run and ends for good
// at the first step a search chooses.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

// The probe opens a run and ends for good at the first step a search chooses: a later return to
// P = 0 under the cap, the belief still unsure, is searched like any other root.
TEST(Probe, ItEndsForTheRunAtTheFirstSearchedStep) {
  Belief b = nominal_belief(grasp("pinch"));
  b.stiffness_sd = Eigen::Vector3d(0.1, 0.1, 0.1);
  const FingerProblem prob(b);
  MctsPlanner planner(grasp("pinch").planner.mcts, 1, /*reuse_tree=*/false, {0.02, 10.0}, {0.1 * M_PI / 180});
  FingerState root = prob.start();
  for (int step = 0; step < 3; ++step) {
    const SearchStats st = planner.choose(prob, root, step, {});
    EXPECT_TRUE(st.probe) << step;
    EXPECT_EQ(st.action, T_up) << step;
    EXPECT_EQ(st.iterations, 0) << step;
    root = prob.apply(root, T_up);
  }
  FingerState pressed = root;
  pressed.p[2] = 1;
  EXPECT_FALSE(planner.choose(prob, pressed, 3, {}).probe);  // a pressurised root: the search
  const SearchStats back = planner.choose(prob, root, 4, {});  // P = 0 again, T = 3 N, sd 0.1
  EXPECT_FALSE(back.probe);
  EXPECT_GT(back.iterations, 0);
  // A new run (step 0) probes again; a sure belief never does.
  EXPECT_TRUE(planner.choose(prob, prob.start(), 0, {}).probe);
  b.stiffness_sd.setZero();
  const FingerProblem sure(b);
  EXPECT_FALSE(planner.choose(sure, sure.start(), 0, {}).probe);
}

// A root stood on again does not take the step it took there last time where a return observes
// what it observed (exact readings, no per-action redraw): the lattice point that step reached is
// closed for the run. Where the world redraws the stiffness at each action a return is a fresh draw
// of the goal test, and the same step is allowed again.
TEST(Circle, ARootStoodOnAgainTakesAnotherStepUnlessTheWorldRedrawsPerAction) {
  Scenario s = grasp("pinch");
  s.planner.probe_sd = 0;
  const FingerProblem prob(nominal_belief(s));
  NominalModel estimator(3);
  FingerState root = prob.start();
  for (int k = 0; k < 40; ++k) root = prob.apply(root, T_up);  // off the zero-tension points closed anyway
  for (const bool redrawn : {false, true}) {
    MctsPlanner planner(s.planner, estimator, /*noisy_readings=*/false, redrawn);
    const int first = planner.choose(prob, root, 0, {}).action;
    const FingerState away = prob.apply(root, first);
    planner.choose(prob, away, 1, {});
    const int again = planner.choose(prob, root, 2, {}).action;
    ASSERT_GE(first, 0);
    if (redrawn)
      EXPECT_EQ(again, first);
    else
      EXPECT_NE(again, first);
  }
}
