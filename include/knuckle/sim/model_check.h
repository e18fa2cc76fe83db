// A user's MJCF held against the finger a scenario describes, before the plant relies on its names:
// the N knuckles' hinges, their actuators, the tendon and its motor (docs/DESIGN.md §3, "The
// generated model"). The plant's own checks then take the rest (actuator order, the gripper).
#pragma once

#include <string>

struct mjModel_;

namespace knuckle {

// "" if the finger named by `prefix` ("" for the single finger, "left_"/"right_" in a gripper)
// has exactly `knuckles` hinges, named prefix + knuckle_joint_name(j, knuckles) in a chain from
// the proximal outward; one general actuator prefix + "knuckle{j+1}" per hinge on that hinge, with
// filter dynamics and affine gain and bias; a tendon prefix + "flexor" over all of the hinges and
// nothing else; and a motor prefix + "tension" on it that flexes every hinge under positive
// tension. Otherwise ONE line saying what does not match and what was expected.
// The finger's hinges are those whose names start with `prefix` and any under its proximal link;
// the gripper's slide and free joints are not hinges and do not count.
std::string finger_model_mismatch(const mjModel_* m, int knuckles, const std::string& prefix);

}  // namespace knuckle
