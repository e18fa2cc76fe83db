// The finger's and the gripper's MJCF written from a description of the finger, for 1 to 6
// knuckles (docs/DESIGN.md §3, "The generated model"). MuJoCo 2.2.2 has no model-editing API, so
// the model is XML text, which the caller loads (mj_loadXML from a file, or the virtual file system).
// No MuJoCo here: the text is the whole product.
//
// With the default description the text is models/finger.xml and models/gripper.xml in everything
// MuJoCo computes (tests/sim/mjcf_writer_test.cc compares every array of the compiled models).
#pragma once

#include <string>
#include <vector>

#include "knuckle/scenario/joints.h"

namespace knuckle {

constexpr int kMinKnuckles = 1;  // kMaxKnuckles: scenario/joints.h

// One finger; index j = 0 is the proximal knuckle and its link, the last the distal. Millimetres
// and degrees as a scenario gives them; the writer converts to MuJoCo's metres (angles stay in
// degrees: the model says <compiler angle="degree"/>).
struct FingerDescription {
  std::vector<double> link_length_mm{50, 35, 25}, link_radius_mm{8, 7, 6};  // size N, N in 1..6
  std::vector<double> range_lo_deg{-20, -20, -20}, range_hi_deg{120, 115, 100};  // the hinges' limits
  std::vector<double> moment_arm_mm{1, 1, 1};  // the fixed tendon's coefficients −r_j (the plant writes them too)
  double pressure_max_psi = 5, tension_max_n = 150, fill_time_s = 0.05;  // the actuators' ranges, the knuckles' filter
  int knuckles() const { return static_cast<int>(link_length_mm.size()); }
};

// The name of knuckle j's hinge, link body and geom in an n-knuckle finger: n = 1 "proximal";
// n = 2 proximal, distal; n = 3 proximal, middle, distal; n ≥ 4 proximal, middle1 … middle{n−2},
// distal. Its actuator is "knuckle{j+1}". Throws std::out_of_range unless 0 ≤ j < n.
std::string knuckle_joint_name(int j, int n);

// "" if the writer can build the description, else one line naming the field, the value and what
// was expected (e.g. "link_radius_mm[2] = 0: expected > 0 and at most 40 mm").
std::string finger_description_error(const FingerDescription& d);

// The single finger (the layout of models/finger.xml) and the gripper (models/gripper.xml: two
// fingers "left_"/"right_" on a lifting palm, objects on a table), each finger with the
// description's N links. Throw std::invalid_argument with finger_description_error's line.
std::string finger_mjcf(const FingerDescription& d);
std::string gripper_mjcf(const FingerDescription& d);

}  // namespace knuckle
