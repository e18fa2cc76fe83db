// The model's tests share: the default finger from a neutral pose and a goal, in degrees.
#pragma once

#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle::test {

inline FingerParams defaults(double n1 = 0, double n2 = 0, double n3 = 0) {
  FingerParams f;
  f.neutral_rad = Eigen::Vector3d(deg2rad(n1), deg2rad(n2), deg2rad(n3));
  return f;
}
inline GoalParams goal_deg(double a, double b, double c) {
  GoalParams g;
  g.angles_rad = Eigen::Vector3d(deg2rad(a), deg2rad(b), deg2rad(c));
  return g;
}

}  // namespace knuckle::test
