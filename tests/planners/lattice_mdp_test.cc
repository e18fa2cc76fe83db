// The exact reference for per-action noise (lattice_mdp.h) on its own: its expected step costs
// against Monte Carlo, its value independent of the box, what `optimal` prints of it and refuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "fixture.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"
#include "planners/lattice_mdp_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
struct Sample {
  double mean, se;
};

// E[positive work of x → x' · 1{goal test failed at x}] (or unconditioned) by drawing both
// stiffness factors as the quasi-static world does.
Sample monte_carlo(const FingerProblem& prob, const FingerState& at, int a, bool unconditioned, int n, uint64_t seed) {
  Rng rng(seed);
  const FingerParams& f = prob.finger();
  const FingerState y = prob.apply(at, a);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    Joints k0 = prob.stiffness(at), k1 = prob.stiffness(y);
    for (int j = 0; j < 3; ++j) k0[j] *= stiffness_factor(f.sigma, rng);
    for (int j = 0; j < 3; ++j) k1[j] *= stiffness_factor(f.sigma, rng);
    FingerState x = at;
    x.dtheta = deflection(k0, f.moment_arm_mm, prob.tension_n(at));
    const Joints d1 = deflection(k1, f.moment_arm_mm, prob.tension_n(y));
    double c = step_cost(x.dtheta, d1, k1, prob.pressures_psi(at), prob.pressures_psi(y), prob.gamma()).positive_work;
    if (!unconditioned && prob.is_goal(x)) c = 0;
    sum += c;
    sum2 += c * c;
  }
  const double m = sum / n;
  return {m, std::sqrt(std::max(0.0, sum2 / n - m * m) / n)};
}
}  // namespace

TEST(LatticeMdp, ExpectedStepCostsMatchMonteCarlo) {
  // Where the goal test passes most often near the pinch's target (so the conditioning matters),
  // at half its tension, at σ = 0.20 and at 0.02, where that point passes most of the time and the
  // failed-test part is the small remainder of a band wide in ε (4 nodes a joint missed it).
  for (const double sigma : {0.02, 0.10, 0.20}) {
    const FingerProblem prob(nominal_belief(grasp("pinch", sigma)));
    const FingerState target = likeliest_goal_point(prob);
    FingerState half = target;
    half.t /= 2;
    ASSERT_GT(prob.goal_probability(target), 0.003);
    int checked = 0;
    for (const FingerState& at : {target, half})
      for (int a = 0; a < 8; ++a) {
        if (!prob.available(at, a)) continue;
        for (const bool unconditioned : {false, true}) {
          const double exact = expected_step_cost(prob, at, a, unconditioned);
          const Sample mc = monte_carlo(prob, at, a, unconditioned, 200000, 7 + a);
          EXPECT_NEAR(exact, mc.mean, 4 * mc.se + 1e-3 * std::fabs(mc.mean))
              << "sigma " << sigma << " T " << at.t << " " << action_name(a, 3) << (unconditioned ? "" : " | not goal");
          ++checked;
        }
      }
    EXPECT_GE(checked, 2 * 2 * 7);  // P1− is unavailable at P1 = 0
  }
}

TEST(LatticeMdp, TheCostOfAStepFromSeenAnglesMatchesMonteCarlo) {
  // Given the angles observed at x only the factor drawn at x' is unknown: the closed form against
  // draws of it, from angles a drawn factor of 0.85 (soft) and 1.2 (stiff) put there.
  const FingerProblem prob(nominal_belief(grasp("pinch", 0.10)));
  const FingerParams& f = prob.finger();
  FingerState x = likeliest_goal_point(prob);
  int checked = 0;
  for (const double g : {0.85, 1.2}) {
    x.dtheta = deflection(prob.stiffness(x) * g, f.moment_arm_mm, prob.tension_n(x));
    for (int a = 0; a < 8; ++a) {
      if (!prob.available(x, a)) continue;
      const FingerState y = prob.apply(x, a);
      Rng rng(11 + a);
      double sum = 0, sum2 = 0;
      const int n = 200000;
      for (int i = 0; i < n; ++i) {
        Joints k1 = prob.stiffness(y);
        for (int j = 0; j < 3; ++j) k1[j] *= stiffness_factor(f.sigma, rng);
        const Joints d1 = deflection(k1, f.moment_arm_mm, prob.tension_n(y));
        const double c = step_cost(x.dtheta, d1, k1, prob.pressures_psi(x), prob.pressures_psi(y), prob.gamma()).positive_work;
        sum += c;
        sum2 += c * c;
      }
      const double m = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - m * m) / n);
      EXPECT_NEAR(expected_step_cost_seen(prob, x, a), m, 4 * se + 1e-3 * std::fabs(m)) << g << " " << action_name(a, 3);
      ++checked;
    }
  }
  EXPECT_GE(checked, 2 * 7);
}

TEST(LatticeMdp, ALargerBoxGivesTheSameValue) {
  for (const char* g : {"pinch", "wrap"}) {
    const FingerProblem prob(nominal_belief(grasp(g, 0.10)));
    LatticeMdpOptions small, large;
    small.nodes = large.nodes = 3;  // the box is what is compared, not the quadrature
    large.pressure_margin = 2 * small.pressure_margin;
    large.tension_margin = 2 * small.tension_margin;
    const LatticeMdp a(prob, small), b(prob, large);
    EXPECT_GT(b.states(), 2 * a.states());
    EXPECT_NEAR(a.start_value(), b.start_value(), 1e-9) << g;
  }
}

TEST(LatticeMdp, OptimalPrintsTheReferenceOfEachNoiseModel) {
  const CliRun per_action = cli("optimal " + model("pinch.yaml") + " --sigma 0.05 --seed 3");
  EXPECT_EQ(per_action.status, 0) << per_action.output;
  EXPECT_NE(per_action.output.find("method           lattice-mdp"), std::string::npos) << per_action.output;
  EXPECT_NE(per_action.output.find("expected cost"), std::string::npos) << per_action.output;
  const CliRun exact = cli("optimal " + model("pinch.yaml"));
  EXPECT_NE(exact.output.find("method           optimal"), std::string::npos) << exact.output;
  EXPECT_EQ(exact.output.find("expected cost"), std::string::npos) << exact.output;
}

TEST(LatticeMdp, RefusesWhatItCannotAnswer) {
  // Above σ = 0.2 its quadrature's model (no floor on the next factor) does not hold; a box above
  // 2·10⁶ states would take minutes and gigabytes; both exit 2 naming the key. An unavailable
  // action has no expected cost.
  const CliRun wide = cli("optimal " + model("pinch.yaml") + " --sigma 0.3");
  EXPECT_EQ(wide.status, 2) << wide.output;
  EXPECT_NE(wide.output.find("finger.sigma"), std::string::npos) << wide.output;
  const CliRun fine = cli("optimal " + model("pinch.yaml") + " --sigma 0.1 --set problem.tension_step_n=0.01");
  EXPECT_EQ(fine.status, 2) << fine.output;
  EXPECT_NE(fine.output.find("problem.tension_step_n"), std::string::npos) << fine.output;
  const FingerProblem prob(nominal_belief(grasp("pinch", 0.1)));
  EXPECT_THROW(expected_step_cost(prob, FingerState{}, P1_down), std::invalid_argument);
}
