// Receding-horizon planning of a whole trajectory (paper Algorithm 1's outer loop): at every real
// step the MCTS plans from the current state, the best action is executed, and the executed
// transition draws its own stiffness noise. The exact lattice optimum lives in lattice_search.h.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "knuckle/cost.h"
#include "knuckle/finger_problem.h"
#include "knuckle/scenario.h"

namespace knuckle {

enum class PlanStatus { reached, cut_off, unreachable };
const char* to_string(PlanStatus s);

// One executed step as every run records it (the loop's trace row; an episode adds what only
// MuJoCo knows).
struct TraceRow {
  int step = 0;
  int action = -1;  // −1 for the start row
  Eigen::Vector3d p_psi = Eigen::Vector3d::Zero();
  double t_n = 0;
  Eigen::Vector3d theta_rad = Eigen::Vector3d::Zero();       // observed (settled; a sensor's reading)
  Eigen::Vector3d theta_true_rad = Eigen::Vector3d::Zero();  // the true angles (= theta_rad without sensor noise)
  Eigen::Vector3d theta_pred_rad = Eigen::Vector3d::Zero();  // the planner's model before the step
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
  int probe_steps = 0;          // steps the probe rule chose (planner.probe_sd, loop.h ProbeRule)
};

struct PlanResult : RunSummary {
  std::string method;  // "mcts", "optimal", "oracle" or "lattice-mdp"
  double expected_nmm = std::nan("");  // lattice-mdp: the MDP's expected cost over the noise, N·mm
  std::vector<TraceRow> trace;  // row 0 is the start

  int steps() const { return static_cast<int>(trace.size()) - 1; }
  const StepCost& total() const { return trace.back().cumulative; }
};

// Appends the executed step to a result's trace and counts reversals.
void record_step(PlanResult& r, const FingerProblem& prob, const FingerState& next, int action,
                 const StepCost& cost, double plan_s);
// Starts a result: the start row.
PlanResult begin_result(const std::string& method, const FingerProblem& prob, const FingerState& start);

// Returns a reason if the goal cannot be reached (closed form, then the lattice), else "".
std::string unreachable_reason(const FingerProblem& prob);

// The quasi-static world: Eq. 1 executes each step with the stiffness noise of `truth` (the
// scenario's finger), the planner plans on `belief` (planner_belief: finger.sigma unless the
// scenario's belief section says otherwise).
// plant.noise: per_episode makes the world's error a fixed bias (loop.h QuasiStaticWorld), which
// the planner does not know: it plans on belief.sigma (else 0) and follows the bias with the
// estimator estimator_settings picks (the stiffness posterior by default, the fit with
// planner.adapt_stiffness, the offset filter with posterior_under_episode_noise false), as an episode does.
PlanResult plan_mcts(const Scenario& s);
// sensor_noise_deg: the world is read through a noisy sensor (NoisySensorWorld, streams::kSensor).
// planner.cutoff_s counts from `started`: a caller whose run the plan is part of (the gripper) gives
// its own start, so that one cut-off bounds the whole run.
PlanResult plan_mcts(const Belief& truth, const Belief& belief, const PlannerParams& planner,
                     PlantNoise noise = PlantNoise::per_action, double sensor_noise_deg = 0,
                     std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now());

}  // namespace knuckle
