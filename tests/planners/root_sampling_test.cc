// Root sampling's particles (root_sampling.h): spread as the belief, each showing the root's reading;
// with a sure belief the search is certainty equivalence's, action and value.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/io/rng.h"
#include "knuckle/mcts/mcts.h"
#include "knuckle/planners/root_sampling.h"
#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

// Root sampling (root_sampling.h). Its particles are the belief's: K0 scaled by
// factors spread as the belief's sd, each showing the root's reading at the root's controls; with a
// belief all but sure the search is certainty equivalence's, action and value; and a run is seeded.
TEST(RootSampling, ParticlesSpreadAsTheBeliefAndAgreeWithTheRoot) {
  Scenario s = grasp("pinch");
  Belief b = nominal_belief(s);
  b.stiffness_sd = Eigen::Vector3d(0.03, 0.06, 0.10);
  const FingerProblem mean(b);
  FingerState root = mean.observed({4, 2, 0}, 40, mean.finger().neutral_rad + Eigen::Vector3d(0.50, 0.21, 0.07));
  Rng rng(7);
  const ParticleProblem particles(mean, root, 4000, rng);
  for (int j = 0; j < 3; ++j) {
    double sum = 0, sq = 0;
    for (int k = 0; k < particles.size(); ++k) {
      const double f = particles.particle(k).finger().k0_nmm_per_rad[j] / mean.finger().k0_nmm_per_rad[j];
      sum += f, sq += f * f;
    }
    const double m = sum / particles.size(), sd = std::sqrt(sq / particles.size() - m * m);
    EXPECT_NEAR(m, 1.0, 4 * b.stiffness_sd[j] / std::sqrt(4000.0)) << j;
    EXPECT_NEAR(sd, b.stiffness_sd[j], 0.05 * b.stiffness_sd[j]) << j;
  }
  // Each particle, at the root's controls, shows the angles the root observed.
  for (int k = 0; k < 50; ++k) {
    const FingerProblem& q = particles.particle(k);
    const Joints shown = q.finger().neutral_rad + q.ideal_dtheta(root.p, root.t);
    EXPECT_LT((shown - mean.angles_rad(root)).cwiseAbs().maxCoeff(), 1e-12) << k;
  }
  // The root in a particle's frame: from a root off the model, particle k's step is the particle's
  // own from that reading (its θ0 already moved by the shift).
  for (int k = 0; k < 5; ++k) {
    particles.begin_iteration(k);
    const FingerProblem& q = particles.particle(k);
    const FingerState own = q.observed(root.p, root.t, mean.angles_rad(root));
    for (int a : {T_up, P2_up, P1_down}) {
      double c1 = 0, c2 = 0;
      const FingerState n1 = particles.step_mean(root, a, c1), n2 = q.step_mean(own, a, c2);
      EXPECT_LT((n1.dtheta - n2.dtheta).cwiseAbs().maxCoeff(), 1e-15) << k << " " << a;
      EXPECT_NEAR(c1, c2, 1e-12) << k << " " << a;
      if (a == T_up) {  // the tendon's work is charged from the root's deflection: there the frame tells
        EXPECT_GT(std::fabs(c1 - [&] { double c = 0; q.step_mean(root, a, c); return c; }()), 1e-3)
            << "the mapping must matter here: " << k;
      }
    }
    EXPECT_EQ(particles.is_goal(root), q.is_goal(own));
  }
  particles.begin_iteration(-1);
  // A sure belief (sd 0: every particle is the mean): the root-sampled search is certainty
  // equivalence's, action and value, from a state on the way to the goal (noise-free, so the reading
  // is the model's own). (An sd of 1e-12 already moves K0 enough to break the tree's exact ties.)
  b.stiffness_sd = Eigen::Vector3d::Zero();
  const FingerProblem sure(b);
  FingerState x = sure.start();
  for (int a : {P1_up, P1_up, T_up, T_up, T_up}) {
    StepCost c;
    x = sure.step_ideal(x, a, c);
  }
  Rng draws(3);
  const ParticleProblem one(sure, x, 16, draws);
  MctsSettings m = s.planner.mcts;
  Mcts<FingerProblem> ce(sure, m, 11);
  Mcts<ParticleProblem> rs(one, m, 11);
  const SearchStats a = ce.search(x), r = rs.search(x);
  EXPECT_EQ(a.action, r.action);
  EXPECT_EQ(a.root_value, r.root_value);
  EXPECT_EQ(a.nodes, r.nodes);
}
