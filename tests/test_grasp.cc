// The gripper: its model, its fingers against the single finger, grasps that hold and one that drops.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/grasp.h"
#include "knuckle/plant.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario gripper(const std::string& g) { return shipped("gripper_" + g + ".yaml"); }
double deg(double r) { return r * 180 / M_PI; }
}  // namespace

TEST(Gripper, LoadsWithoutWarningAndWithoutAnObjectBothFingersMatchTheSingleFinger) {
  Scenario s = gripper("pinch");
  s.gripper.object = "none";
  Plant g(plant_world(s));  // a MuJoCo warning on load or in any step throws
  EXPECT_TRUE(g.is_gripper());
  EXPECT_EQ(g.finger_count(), 2);
  Scenario single = s;
  single.gripper.enabled = false;
  single.plant.model_path = KNUCKLE_MODELS "/finger.xml";
  Plant f(plant_world(single));
  for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 0.0}, std::pair{Eigen::Vector3d(0, 1.25, 2.25), 60.0},
                             std::pair{Eigen::Vector3d(2, 0, 1), 90.0}}) {
    const Observation a = g.execute(p, t), b = f.execute(p, t);
    ASSERT_TRUE(a.settled && b.settled);
    for (int k = 0; k < 2; ++k)
      EXPECT_LT(deg((a.finger_theta_rad[k] - b.theta_rad).cwiseAbs().maxCoeff()), 0.01) << "finger " << k;
    EXPECT_TRUE(g.object_contacts().empty());
    EXPECT_FALSE(g.fingers_touch());
  }
}

class GripperGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(GripperGrasp, HoldsItsObjectThroughTheLiftAtSigmaZero) {
  const Scenario s = gripper(GetParam());
  const GraspResult r = run_grasp(s);
  ASSERT_EQ(r.plan_status, PlanStatus::reached);
  EXPECT_TRUE(r.held) << grasp_summary_text(s, r);
  EXPECT_GT(r.object_rise_m, 0.04);
  EXPECT_LT(r.slip_m, s.gripper.max_slip_mm * 1e-3);
  // Both fingers touch the object, and contact is reported with the angle error it causes.
  EXPECT_GE(r.first_contact_step[2], 0);  // left distal
  EXPECT_GE(r.first_contact_step[5], 0);  // right distal
  EXPECT_GT(r.max_contact_error_rad().maxCoeff(), 0.0);
  // The fingers never touch each other, in any step or in the lift.
  EXPECT_FALSE(r.fingers_ever_touch);
  for (const GraspRow& w : r.rows) EXPECT_FALSE(w.fingers_touch) << "step " << w.step;
}

INSTANTIATE_TEST_SUITE_P(Grasps, GripperGrasp, ::testing::Values("pinch", "wrap"));

TEST(Gripper, AnOpenGripperLiftedDropsTheObject) {
  const Scenario s = gripper("pinch");
  Plant g(plant_world(s));
  const double obj0 = g.object_pos()[2], palm0 = g.palm_z();
  g.lift(0.05, 1.0, 0.5);
  EXPECT_GT(g.palm_z() - palm0, 0.045);
  EXPECT_LT(std::fabs(g.object_pos()[2] - obj0), 0.002);  // it stays on the table
  EXPECT_TRUE(g.object_contacts().empty());
}

TEST(Gripper, WrapContactStopsTheFingersShortOfTheFreeFinger) {
  // The can blocks the fingers before their quasi-static pose: the left finger ends behind the
  // free finger (negative error) — the quasi-static model's validity ends at contact.
  const GraspResult r = run_grasp(gripper("wrap"));
  EXPECT_LT(deg(r.contact_error_rad()[0]), -0.5);
  EXPECT_LT(deg(r.contact_error_rad()[1]), -0.5);
}
