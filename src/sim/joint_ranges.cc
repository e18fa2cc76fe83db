#include "knuckle/sim/joint_ranges.h"

#include <mujoco/mujoco.h>

#include <string>

namespace knuckle {

std::vector<JointRange> knuckle_joint_ranges(const Plant& plant) {
  const mjModel* m = plant.model();
  // The knuckles are the actuators knuckle1, knuckle2, … (left_knuckle1, … in the gripper).
  const std::string prefix = plant.is_gripper() ? "left_knuckle" : "knuckle";
  std::vector<JointRange> out;
  for (int j = 1;; ++j) {
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, (prefix + std::to_string(j)).c_str());
    if (a < 0 || m->actuator_trntype[a] != mjTRN_JOINT) break;
    const int joint = m->actuator_trnid[2 * a];
    out.push_back({m->jnt_range[2 * joint], m->jnt_range[2 * joint + 1], m->jnt_limited[joint] != 0});
  }
  return out;
}

}  // namespace knuckle
