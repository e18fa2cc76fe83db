// The hinge range of each knuckle's joint as the loaded model has it: what a calibration protocol
// (experiments/calibration_protocol.h) keeps its deflections inside, without including MuJoCo.
#pragma once

#include <vector>

#include "knuckle/sim/plant.h"

namespace knuckle {

struct JointRange {
  double lo_rad = 0, hi_rad = 0;
  bool limited = false;  // false: the joint turns freely (lo, hi mean nothing)
};

// Per knuckle of the first finger, in the plant's order (the joint each actuator knuckle<j> drives).
std::vector<JointRange> knuckle_joint_ranges(const Plant& plant);

}  // namespace knuckle
