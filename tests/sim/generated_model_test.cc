// The plant on the model written from the finger description (plant.model: generated): the paper's
// finger as the shipped file computes it, fingers of other knuckle counts as Eq. 1 predicts, and a
// user's MJCF that does not match its description refused in one line.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/sim/mjcf_writer.h"
#include "knuckle/sim/model_file.h"
#include "knuckle/sim/plant.h"
#include "sim_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// The shipped pinch on the generated model and on models/finger.xml: the same settled angles for
// a grid of controls (both grasps' neutral poses, air and water, gravity on).
TEST(GeneratedModel, ThePapersFingerSettlesAsTheShippedFileDoes) {
  for (const char* g : {"pinch", "wrap"})
    for (Medium medium : {Medium::water, Medium::air}) {
      Scenario gen = grasp(g);
      gen.plant.medium = medium;
      ASSERT_EQ(gen.plant.model, "generated");
      Scenario file = gen;
      file.plant.model = file.plant.model_path = model("finger.xml");
      Plant a(plant_world(gen)), b(plant_world(file));
      EXPECT_EQ(a.reset().theta_rad, b.reset().theta_rad) << g;
      for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 30.0}, std::pair{Eigen::Vector3d(1, 2.5, 5), 60.0},
                                 std::pair{Eigen::Vector3d(5, 0, 2.5), 120.0}}) {
        const Observation oa = a.execute(p, t), ob = b.execute(p, t);
        EXPECT_EQ(oa.theta_rad, ob.theta_rad) << g << " T " << t;
        EXPECT_EQ(oa.settled, ob.settled);
      }
    }
}

// A finger of four knuckles, no gravity: every joint settles where Eq. 1 puts it.
TEST(GeneratedModel, AFourKnuckleFingerSettlesAsEqOnePredicts) {
  Scenario s = shipped("finger4.yaml");
  s.plant.gravity = false;
  s.plant.medium = Medium::air;
  Plant plant(plant_world(s));
  ASSERT_EQ(plant.reset().theta_rad.size(), 4);
  const Joints p = (Joints(4) << 1, 2, 3, 4).finished();
  const Observation o = plant.execute(p, 50.0);
  ASSERT_TRUE(o.settled);
  const Joints eq1 = joint_angles(s.finger, p, 50.0);  // the distal knuckle's table included
  EXPECT_LT((o.theta_rad - eq1).cwiseAbs().maxCoeff(), 1e-4) << o.theta_rad.transpose() << " vs " << eq1.transpose();
}

class UserModel : public ScratchTest {};

// A user's MJCF of four hinges for a scenario of three knuckles: refused, naming both counts.
TEST_F(UserModel, AModelOfAnotherKnuckleCountIsRefusedNamingBoth) {
  FingerDescription four;
  four.link_length_mm = {45, 35, 28, 20};
  four.link_radius_mm = {8, 7, 6, 5};
  four.range_lo_deg = {-20, -20, -20, -20};
  four.range_hi_deg = {120, 115, 110, 100};
  four.moment_arm_mm = {1, 1, 1, 1};
  const std::string path = (dir_ / "four.xml").string();
  write_file(path, finger_mjcf(four));
  Scenario s = grasp("pinch");
  s.plant.model = s.plant.model_path = path;
  try {
    Plant plant(plant_world(s));
    FAIL() << "a 4-hinge model ran a 3-knuckle scenario";
  } catch (const PlantError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("four.xml"), std::string::npos) << why;
    EXPECT_NE(why.find("4 hinge"), std::string::npos) << why;
    EXPECT_NE(why.find("3 knuckles"), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
}

}  // namespace
