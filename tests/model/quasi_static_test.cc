// Eq. 1 and the reachability verdict (quasi_static.h) against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "knuckle/model/quasi_static.h"
#include "model/model_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(QuasiStatic, Eq1DeflectionIsTensionOverStiffness) {
  // Δθ_j = r_j T / K_j: T = 50 N, r = 1 mm, K = (100, 175, 250) N·mm/rad.
  const Joints d = deflection(Eigen::Vector3d(100, 175, 250), Eigen::Vector3d::Ones(), 50.0);
  EXPECT_DOUBLE_EQ(d[0], 0.5);
  EXPECT_DOUBLE_EQ(d[1], 50.0 / 175.0);
  EXPECT_DOUBLE_EQ(d[2], 0.2);
  // Moment arms scale the deflection: r = 2 mm doubles it.
  EXPECT_DOUBLE_EQ(deflection(Eigen::Vector3d(100, 100, 100), Eigen::Vector3d(2, 1, 1), 10.0)[0], 0.2);
  // With neutral angles: θ = θ0 + Δθ.
  const Joints th = joint_angles(defaults(50, 0, 0), Eigen::Vector3d(0, 2.5, 5), 50.0);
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
