// The quasi-static contact model (contact_model.h: Eq. 1 with an object in the way) on its own:
// without the object, or far from it, it is Eq. 1; a contact's support and an object's weight.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/model/contact_model.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/scenario/geometry.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(ContactModel, WithoutTheObjectItIsEquationOne) {
  const Scenario s = gripper("pinch");
  PlanarObject none = object_for_finger(s.gripper, 1);
  none.present = false;
  const Joints p = Eigen::Vector3d(1, 2, 0.5);
  const ContactEquilibrium e = contact_equilibrium(s.finger, ideal_stiffness(s.finger, p), 70, FingerGeometry{}, none);
  EXPECT_LT((e.theta_rad - joint_angles(s.finger, p, 70)).cwiseAbs().maxCoeff(), 1e-9);
  // And far from the object (T small), the same with it.
  const ContactEquilibrium near =
      contact_equilibrium(s.finger, ideal_stiffness(s.finger, p), 10, FingerGeometry{}, object_for_finger(s.gripper, 1));
  EXPECT_FALSE(near.any_touching());
  EXPECT_LT((near.theta_rad - joint_angles(s.finger, p, 10)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(GripperClosedLoop, AnObjectsWeightIsItsVolumeTimesItsDensityTimesG) {
  GripperParams g;
  g.object = "ball";
  g.object_radius_mm = 10;
  g.object_density = 100;
  EXPECT_NEAR(object_weight_n(g), 100 * 4.0 / 3.0 * M_PI * 1e-6 * 9.81, 1e-12);
}
