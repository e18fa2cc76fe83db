// A plan made beforehand as the loop's planner (open loop).
#pragma once

#include <vector>

#include "knuckle/planners/planner.h"

namespace knuckle {

// A plan made beforehand, executed as it is (open loop: the gripper).
class ReplayPlanner final : public Planner {
 public:
  explicit ReplayPlanner(std::vector<int> actions) : actions_(std::move(actions)) {}
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) override;

 private:
  std::vector<int> actions_;
};

}  // namespace knuckle
