// Eq. 1, the stiffness map and the reachability verdict against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "knuckle/problem/finger_problem.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

using namespace knuckle;

namespace {
FingerParams defaults(double n1 = 0, double n2 = 0, double n3 = 0) {
  FingerParams f;
  f.neutral_rad = Eigen::Vector3d(deg2rad(n1), deg2rad(n2), deg2rad(n3));
  return f;
}
GoalParams goal_deg(double a, double b, double c) {
  GoalParams g;
  g.angles_rad = Eigen::Vector3d(deg2rad(a), deg2rad(b), deg2rad(c));
  return g;
}
}  // namespace

TEST(Stiffness, IdealMapIsLinearInPressure) {
  const Eigen::Vector3d k = ideal_stiffness(defaults(), Eigen::Vector3d(0, 2.5, 5));
  EXPECT_DOUBLE_EQ(k[0], 100.0);  // K0
  EXPECT_DOUBLE_EQ(k[1], 175.0);  // 100 (1 + 0.3 · 2.5)
  EXPECT_DOUBLE_EQ(k[2], 250.0);  // 100 (1 + 0.3 · 5)
}

TEST(Stiffness, NoiseIsRelativeGaussianWithSigma) {
  FingerParams f = defaults();
  f.sigma = 0.1;
  Rng rng(7);
  const int n = 200000;
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double k = noisy_stiffness(f, Eigen::Vector3d(0, 0, 5), rng)[2];
    sum += k;
    sq += k * k;
  }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 250.0, 0.3);      // 3 standard errors of 25/sqrt(n)
  EXPECT_NEAR(sd, 25.0, 0.25);        // σ × ideal
  f.sigma = 0;
  EXPECT_EQ(noisy_stiffness(f, Eigen::Vector3d(1, 2, 3), rng), ideal_stiffness(f, Eigen::Vector3d(1, 2, 3)));
}

TEST(QuasiStatic, Eq1DeflectionIsTensionOverStiffness) {
  // Δθ_j = r_j T / K_j: T = 50 N, r = 1 mm, K = (100, 175, 250) N·mm/rad.
  const Eigen::Vector3d d = deflection(Eigen::Vector3d(100, 175, 250), Eigen::Vector3d::Ones(), 50.0);
  EXPECT_DOUBLE_EQ(d[0], 0.5);
  EXPECT_DOUBLE_EQ(d[1], 50.0 / 175.0);
  EXPECT_DOUBLE_EQ(d[2], 0.2);
  // Moment arms scale the deflection: r = 2 mm doubles it.
  EXPECT_DOUBLE_EQ(deflection(Eigen::Vector3d(100, 100, 100), Eigen::Vector3d(2, 1, 1), 10.0)[0], 0.2);
  // With neutral angles: θ = θ0 + Δθ.
  const Eigen::Vector3d th = joint_angles(defaults(50, 0, 0), Eigen::Vector3d(0, 2.5, 5), 50.0);
  EXPECT_NEAR(th[0], deg2rad(50) + 0.5, 1e-15);
  EXPECT_NEAR(th[2], 0.2, 1e-15);
}

TEST(Reachability, PaperGraspsFromTheirNeutralsAreReachable) {
  EXPECT_TRUE(check_reachability(defaults(50, 0, 0), goal_deg(85, 25, 20)).reachable);
  EXPECT_TRUE(check_reachability(defaults(30, 0, 0), goal_deg(60, 40, 25)).reachable);
}

TEST(Reachability, EachSideOfTheRatioBound) {
  // Δθ3 = 20°, tolerance 1°: the proximal joint may need at most (20 + 1) · 2.5 + 1 = 53.5°.
  const Reachability in = check_reachability(defaults(), goal_deg(53.4, 25, 20));
  const Reachability out = check_reachability(defaults(), goal_deg(53.6, 25, 20));
  EXPECT_TRUE(in.reachable) << in.reason;
  ASSERT_FALSE(out.reachable);
  EXPECT_NE(out.reason.find("joint 1 (proximal)"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("joint 3 (distal)"), std::string::npos) << out.reason;
  EXPECT_NE(out.reason.find("K_max/K_min = 2.50"), std::string::npos) << out.reason;
}

TEST(Reachability, PaperFig7BoundariesFollowFromTheRatio) {
  // Paper §V: pinch fails below 35° neutral, wrap above 45°.
  EXPECT_TRUE(check_reachability(defaults(35, 0, 0), goal_deg(85, 25, 20)).reachable);
  EXPECT_FALSE(check_reachability(defaults(30, 0, 0), goal_deg(85, 25, 20)).reachable);
  EXPECT_FALSE(check_reachability(defaults(25, 0, 0), goal_deg(85, 25, 20)).reachable);
  EXPECT_TRUE(check_reachability(defaults(45, 0, 0), goal_deg(60, 40, 25)).reachable);
  EXPECT_FALSE(check_reachability(defaults(50, 0, 0), goal_deg(60, 40, 25)).reachable);
}

TEST(Reachability, BelowNeutralAndTensionLimit) {
  const Reachability below = check_reachability(defaults(50, 0, 0), goal_deg(40, 10, 10));
  ASSERT_FALSE(below.reachable);
  EXPECT_NE(below.reason.find("only flexes"), std::string::npos) << below.reason;
  // 90° at the softest joint needs T ≥ (90 − 1)° · 100 N·mm/rad / 1 mm = 155 N > 150 N.
  const Reachability far = check_reachability(defaults(), goal_deg(90, 90, 90));
  ASSERT_FALSE(far.reachable);
  EXPECT_NE(far.reason.find("tension_max_n"), std::string::npos) << far.reason;
}

TEST(GoalProbability, MatchesMonteCarloOfTheNoisyGoalTest) {
  Scenario s;
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(50), 0, 0);
  s.goal.angles_rad = Eigen::Vector3d(deg2rad(85), deg2rad(25), deg2rad(20));
  s.finger.sigma = 0.1;
  const FingerProblem prob(nominal_belief(s));
  const FingerState at{{0, 5, 9}, 60, Eigen::Vector3d::Zero()};
  Rng rng(3);
  const int n = 400000;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    FingerState x = at;
    x.dtheta = deflection(noisy_stiffness(s.finger, prob.pressures_psi(at), rng), s.finger.moment_arm_mm,
                          prob.tension_n(at));
    hits += prob.is_goal(x);
  }
  const double p = prob.goal_probability(at), mc = static_cast<double>(hits) / n;
  EXPECT_GT(p, 0.01);
  EXPECT_NEAR(mc, p, 4 * std::sqrt(p * (1 - p) / n));
  // σ = 0: the probability is the deterministic goal test.
  s.finger.sigma = 0;
  const FingerProblem exact(nominal_belief(s));
  EXPECT_EQ(exact.goal_probability(at), exact.ideal_is_goal(at.p, at.t) ? 1.0 : 0.0);
  EXPECT_EQ(exact.goal_probability(FingerState{}), 0.0);
}
