// Closed-loop plan-and-execute episodes: at every step the MCTS plans on the
// quasi-static model from the state observed in MuJoCo, the action is executed in the plant, and
// the settled state becomes the next root.
//
// The planner's model follows the plant: θ_model = θ0 + b + r T / (K0 f (1 + α P)). b is a per-joint
// angle offset (observed − model, Kalman-filtered: planner.offset_drift_deg), which absorbs what Eq. 1
// leaves out (gravity above all); f is a per-knuckle stiffness factor, 1 unless
// planner.adapt_stiffness fits it (Eq. 1 solved for K: ridge least squares of Δθ on r T / K(P)) or
// the stiffness posterior keeps a belief over it (planner.stiffness_posterior, and by default under a
// per-episode error: estimator_settings, estimator.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/cost.h"
#include "knuckle/loop.h"
#include "knuckle/planner.h"
#include "knuckle/scenario.h"

namespace knuckle {

// A trace row (theta_rad: MuJoCo's settled angles; costs with the map's K(P)) and what only the
// plant and the estimator know.
struct EpisodeRow : TraceRow {
  Eigen::Vector3d theta_eq1_rad = Eigen::Vector3d::Zero();   // plain Eq. 1, ideal stiffness
  double sim_time_s = 0;  // simulated time at the end of the step
  bool settled = true;
  Eigen::Vector3d offset_rad = Eigen::Vector3d::Zero();  // b after this step
  Eigen::Vector3d stiffness_factor = Eigen::Vector3d::Ones();  // f after this step
  std::vector<double> mj_state;  // time, qpos, qvel, act: enough to redraw the frame
};

struct EpisodeResult : RunSummary {
  std::vector<EpisodeRow> rows;  // row 0 is the settled start
  double wall_s = 0, sim_s = 0;
  Eigen::Vector3d plant_factor = Eigen::Vector3d::Ones();  // the plant's true per-episode factor

  int steps() const { return static_cast<int>(rows.size()) - 1; }
  const StepCost& total() const { return rows.back().cumulative; }
};

// The scenario's closed loop with its MCTS, or with `planner` if one is given (e.g. the lattice MDP's
// policy, LatticeMdpPolicy: the per-action reference of `knuckle sweep`'s noise rows).
EpisodeResult run_episode(const Scenario& s, Planner* planner = nullptr);

// What a run folder's marker says it is (files.h): an episode's, the finger's or the gripper's.
constexpr const char* kRunFolderKind = "run folder of knuckle episode";

std::string episode_csv(const EpisodeResult& r);
std::string episode_summary_json(const Scenario& s, const EpisodeResult& r);
std::string episode_summary_text(const Scenario& s, const EpisodeResult& r);
// Writes DIR/trace.csv, DIR/summary.json and DIR/scenario.yaml (the scenario as run), building
// them in a sibling temporary folder that is renamed into place when complete.
void write_run_folder(const std::string& dir, const Scenario& s, const EpisodeResult& r);

}  // namespace knuckle
