#include "knuckle/planners/replay_planner.h"



namespace knuckle {

SearchStats ReplayPlanner::choose(const FingerProblem&, const FingerState&, int step, const Deadline&) {
  SearchStats st;
  st.action = step < static_cast<int>(actions_.size()) ? actions_[static_cast<size_t>(step)] : -1;
  return st;
}

}  // namespace knuckle
