// What every run records, whichever planner chose its steps: the trace rows, how it ended
// (PlanStatus, RunSummary) and a planned trajectory (PlanResult); the reachability verdict.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

enum class PlanStatus { reached, cut_off, unreachable };
const char* to_string(PlanStatus s);

// One executed step as every run records it (the loop's trace row; an episode adds what only
// MuJoCo knows).
struct TraceRow {
  int step = 0;
  int action = -1;  // −1 for the start row
  Joints p_psi;
  double t_n = 0;
  Joints theta_rad;       // observed (settled; a sensor's reading)
  Joints theta_true_rad;  // the true angles (= theta_rad without sensor noise)
  Joints theta_pred_rad;  // the planner's model before the step
  StepCost cost;        // of this step, Eq. 2 on the observed angles
  StepCost cumulative;  // up to and including this step
  double plan_s = 0;    // time spent choosing this step's action
};

// How a run ended and what its planning took: the same for a plan, an episode and the loop.
struct RunSummary {
  PlanStatus status = PlanStatus::cut_off;
  std::string reason;           // why it is unreachable or was cut off
  double planning_s = 0;        // wall time of the whole trajectory's planning
  long iterations = 0;          // MCTS iterations, or states the exact search settled
  size_t nodes = 0;             // largest tree
  int max_depth = 0;            // deepest selection path
  int reversals = 0;            // steps that undo the previous step
  int pressure_reversals = 0;   // … of which on a knuckle pressure
  int free_reversals = 0;       // … of which both steps cost nothing (FingerProblem::is_free_reversal)
  int probe_steps = 0;          // steps the probe rule chose (planner.probe_sd, mcts_planner.h ProbeRule)
};

struct PlanResult : RunSummary {
  std::string method;  // "mcts", "optimal", "oracle" or "lattice-mdp"
  double expected_nmm = std::nan("");  // lattice-mdp: the MDP's expected cost over the noise, N·mm
  std::vector<TraceRow> trace;  // row 0 is the start

  int steps() const { return static_cast<int>(trace.size()) - 1; }
  const StepCost& total() const { return trace.back().cumulative; }
  // The finger's knuckle count, from the start row's controls.
  int knuckles() const { return trace.empty() ? 0 : static_cast<int>(trace.front().p_psi.size()); }
};

// Appends the executed step to a result's trace and counts reversals.
void record_step(PlanResult& r, const FingerProblem& prob, const FingerState& next, int action,
                 const StepCost& cost, double plan_s);
// Starts a result: the start row.
PlanResult begin_result(const std::string& method, const FingerProblem& prob, const FingerState& start);

// Returns a reason if the goal cannot be reached (closed form, then the lattice), else "".
std::string unreachable_reason(const FingerProblem& prob);

}  // namespace knuckle

