// The plant's gripper (plant.h on gripper.xml): it loads without warning, without an object both
// fingers are the single finger, and an open gripper lifted leaves the object on the table.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "fixture.h"
#include "knuckle/sim/plant.h"
#include "sim/sim_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(Gripper, LoadsWithoutWarningAndWithoutAnObjectBothFingersMatchTheSingleFinger) {
  Scenario s = gripper("pinch");
  s.gripper.object = "none";
  Plant g(plant_world(s));  // a MuJoCo warning on load or in any step throws
  EXPECT_TRUE(g.is_gripper());
  EXPECT_EQ(g.finger_count(), 2);
  Scenario single = s;
  single.gripper.enabled = false;
  single.plant.model = single.plant.model_path = KNUCKLE_MODELS "/finger.xml";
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

TEST(Gripper, AnOpenGripperLiftedDropsTheObject) {
  const Scenario s = gripper("pinch");
  Plant g(plant_world(s));
  const double obj0 = g.object_pos()[2], palm0 = g.palm_z();
  g.lift(0.05, 1.0, 0.5);
  EXPECT_GT(g.palm_z() - palm0, 0.045);
  EXPECT_LT(std::fabs(g.object_pos()[2] - obj0), 0.002);  // it stays on the table
  EXPECT_TRUE(g.object_contacts().empty());
}
