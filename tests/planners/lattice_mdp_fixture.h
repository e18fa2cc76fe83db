// The lattice MDP's tests share (tests/planners/, tests/loop/): a shipped grasp at a σ, and the
// lattice point near the target where the goal test passes most often.
#pragma once

#include <algorithm>
#include <string>

#include <Eigen/Core>

#include "fixture.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle::test {

inline Scenario grasp(const std::string& name, double sigma) {
  Scenario s = shipped(name + ".yaml");
  s.finger.sigma = sigma;
  return s;
}

// The lattice point near the noise-free target where the goal test passes most often.
inline FingerState likeliest_goal_point(const FingerProblem& prob) {
  const FingerProblem::Target& t = prob.target();
  FingerState best{t.p, t.t, Eigen::Vector3d::Zero()};
  for (int a = 0; a <= t.p[0] + 3; ++a)
    for (int b = std::max(0, t.p[1] - 3); b <= t.p[1] + 3; ++b)
      for (int c = std::max(0, t.p[2] - 3); c <= t.p[2] + 3; ++c)
        for (int k = std::max(1, t.t - 15); k <= t.t + 15; ++k) {
          const FingerState x{{a, b, c}, k, Eigen::Vector3d::Zero()};
          if (prob.goal_probability(x) > prob.goal_probability(best)) best = x;
        }
  return best;
}

}  // namespace knuckle::test
