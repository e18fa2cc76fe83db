#include "knuckle/scenario/belief.h"

namespace knuckle {

Belief nominal_belief(const Scenario& s) {
  Belief b;
  b.finger = s.finger;
  b.goal = s.goal;
  b.problem = s.problem;
  b.terminal_penalty_per_deg = s.planner.terminal_penalty_per_deg;
  b.step_penalty_nmm = s.planner.step_penalty_nmm;
  b.expected_step_costs = s.planner.expected_step_costs;
  b.noise_aware_target = s.planner.experimental.noise_aware_target;
  b.stiffness_sd = Joints::Zero(s.finger.knuckles());
  return b;
}

Belief planner_belief(const Scenario& s, bool world_redraws_per_action) {
  Belief b = nominal_belief(s);
  b.finger.sigma = s.belief.sigma ? *s.belief.sigma : world_redraws_per_action ? s.finger.sigma : 0.0;
  return b;
}

}  // namespace knuckle
