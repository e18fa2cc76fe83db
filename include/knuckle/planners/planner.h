// The Planner interface: what the loop asks for one step's action. Every planner implements it:
// mcts_planner.h (the MCTS, paper Algorithm 1), replay_planner.h (a plan made beforehand),
// lattice_mdp.h (the exact MDP's policy, the per-action reference).
#pragma once

#include <Eigen/Core>

#include "knuckle/io/deadline.h"
#include "knuckle/mcts/mcts.h"
#include "knuckle/problem/finger_problem.h"

namespace knuckle {

// Chooses the action for one step.
class Planner {
 public:
  virtual ~Planner() = default;
  // `prob` is the belief at this step, `root` the observed state in its frame; `step` counts from 0.
  // SearchStats::action is −1 if there is none. A search stops at `deadline` (the run's cut-off)
  // and says so (SearchStats::cut_off); a planner that does not search may ignore it.
  virtual SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) = 0;
  // After the chosen step was executed: the angles the belief's Eq. 1 predicted for it and those the
  // world showed (rad). run_loop tells every planner; the default ignores it.
  virtual void outcome(const Joints& /*predicted_rad*/, const Joints& /*seen_rad*/) {}
};

}  // namespace knuckle
