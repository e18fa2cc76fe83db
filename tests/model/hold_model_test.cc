// The hold model (hold_model.h) against closed forms: a rigid one-link finger on each side of a ball,
// where the grasp's capacity follows from the contact's springs and Coulomb's cone alone.
#include <gtest/gtest.h>

#include <cmath>

#include "knuckle/model/contact_model.h"
#include "knuckle/model/hold_model.h"
#include "knuckle/scenario/geometry.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;

namespace {

// One straight link per finger, 100 mm long, 5 mm in radius, at `angle_deg` (100°: down and a little
// inwards, so the ball's side is met below its centre; 80°: a little outwards, above it), so stiff
// that it barely yields (1e10 N·mm/rad); a ball centred `depth_mm` below the bases pressed 0.01 mm in.
struct RigidPinch {
  FingerParams f;
  GripperParams g;
  Eigen::Vector2d normal;  // from the right finger's link into the ball, in the gripper's plane
  double n0 = 0;           // each contact's normal force on the table, N
  RigidPinch(double depth_mm, double friction, double angle_deg = 100) {
    f.neutral_rad = Joints::Constant(1, angle_deg * M_PI / 180);
    f.k0_nmm_per_rad = Joints::Constant(1, 1e10);
    f.alpha_per_psi = Joints::Zero(1);
    f.moment_arm_mm = Joints::Constant(1, 1);
    f.link_length_mm = Joints::Constant(1, 100);
    f.link_radius_mm = Joints::Constant(1, 5);
    g.object = "ball";
    g.gap_mm = 75;
    g.object_depth_mm = depth_mm;
    g.friction = friction;
    g.object_radius_mm = 10;
    // The radius that leaves the link 0.01 mm inside the ball.
    const double gap = link_gap_mm(f.neutral_rad, FingerGeometry(f), object_for_finger(g, 1), 0);
    g.object_radius_mm += gap + 1e-2;
    Eigen::Vector2d pt, n;
    const double d = link_gap_mm(f.neutral_rad, FingerGeometry(f), object_for_finger(g, 1), 0, &pt, &n);
    normal = n;  // the right finger's frame is the gripper's, shifted
    n0 = -kContactStiffnessNPerMm * d;
  }
  HoldPrediction predict(double weight_n) const {
    const Joints k = f.k0_nmm_per_rad;
    return predict_hold(f, g, {k, k}, {0.0, 0.0}, weight_n, Joints(), 10, 5);
  }
};

}  // namespace

TEST(HoldModel, ParallelFingersCarryTwiceFrictionTimesTheSqueeze) {
  // Links straight down (90°) meet the ball at its equator: the normals are horizontal, so only
  // friction carries the weight. Each contact sticks until its friction reaches μ N0, then slides
  // with N0 unchanged and the ball falls: the capacity is 2 μ N0 / W.
  for (double mu : {0.0, 0.2, 0.5, 1.0}) {
    const RigidPinch p(60, mu, 90);
    ASSERT_NEAR(p.normal[1], 0, 1e-9);
    ASSERT_NEAR(p.n0, 100, 1e-6);
    const double w = 50, expected = std::min(5.0, 2 * mu * p.n0 / w);
    const HoldPrediction h = p.predict(w);
    // The links back off by under 0.1 % of the press (their 1e10 N·mm/rad).
    EXPECT_NEAR(h.capacity, expected, 1.5 * kCapacityResolution + 0.01 * expected) << "friction " << mu;
    if (h.held()) {
      ASSERT_EQ(h.contacts.size(), 2u);
      for (const HoldContact& c : h.contacts) {
        EXPECT_NEAR(c.normal_n, p.n0, 0.01 * p.n0);
        // Each carries half the weight (the links' back-off tilts the normals by ~1e-6 rad).
        EXPECT_NEAR(std::fabs(c.friction_n), 0.5 * w, 1e-3 * w);
        EXPECT_FALSE(c.sliding);
      }
    } else {  // the load above the capacity slides the ball out, or finds no rest (either: not carried)
      EXPECT_NE(h.reason.find("x its weight"), std::string::npos) << h.reason;
    }
  }
}

TEST(HoldModel, AGraspAskedForExactlyItsWeightCarriesIt) {
  // Parallel links carrying 2 μ N0 = 4 × the weight, asked for 1 ×: the load's steps reach the
  // weight itself (ten steps of 0.1 summed would be 0.999…, which held() does not count).
  const RigidPinch p(60, 1.0, 90);
  const Joints k = p.f.k0_nmm_per_rad;
  const HoldPrediction h = predict_hold(p.f, p.g, {k, k}, {0.0, 0.0}, 50, Joints(), 10, 1.0);
  EXPECT_EQ(h.capacity, 1.0);
  EXPECT_TRUE(h.held());
  EXPECT_TRUE(h.reason.empty()) << h.reason;
}

TEST(HoldModel, AFrictionlessWedgeHoldsTheBallWhereItsNormalsCarryTheWeight) {
  // Links at 100° close in below the ball: a wedge. Without friction each normal force settles at
  // N = W / (2 n_z), the ball sunk by (N − N0) / (κ n_z) from where the table left it.
  const RigidPinch p(60, 0.0, 100);
  const double nz = p.normal[1], w = 50;
  ASSERT_GT(nz, 0.1);
  const HoldPrediction h = p.predict(w);
  EXPECT_NEAR(h.capacity, 5, 1e-9);  // the most the test asks
  const double n = w / (2 * nz);
  ASSERT_GT(n, p.n0);
  EXPECT_NEAR(h.slip_mm, (n - p.n0) / (kContactStiffnessNPerMm * nz), 0.05 * (n - p.n0) / (kContactStiffnessNPerMm * nz));
  for (const HoldContact& c : h.contacts) EXPECT_NEAR(c.normal_n, n, 0.01 * n);
}

TEST(HoldModel, AFrictionlessGraspAboveTheBallsCentreCarriesNothing) {
  const RigidPinch p(60, 0.0, 80);
  ASSERT_LT(p.normal[1], 0) << "the contact should lie above the ball's centre";
  const HoldPrediction h = p.predict(1);
  EXPECT_EQ(h.capacity, 0);
  EXPECT_FALSE(h.held());
}

TEST(HoldModel, AnObjectNeitherFingerReachesIsNotHeld) {
  RigidPinch p(60, 1.0);
  p.g.object_depth_mm = 150;  // below the links' reach
  const HoldPrediction h = p.predict(1);
  EXPECT_EQ(h.capacity, 0);
  EXPECT_NE(h.reason.find("neither finger"), std::string::npos) << h.reason;
}
