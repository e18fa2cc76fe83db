#include "knuckle/belief.h"

namespace knuckle {

Belief nominal_belief(const Scenario& s) {
  Belief b;
  b.finger = s.finger;
  b.goal = s.goal;
  b.problem = s.problem;
  b.terminal_penalty_per_deg = s.planner.terminal_penalty_per_deg;
  b.step_penalty_nmm = s.planner.step_penalty_nmm;
  return b;
}

}  // namespace knuckle
