// Closed-loop plan-and-execute episodes: at every step the MCTS plans on the
// quasi-static model from the state observed in MuJoCo, the action is executed in the plant, and
// the settled state becomes the next root.
//
// The planner's model follows the plant: θ_model = θ0 + b + r T / (K0 f (1 + α P)). b is a per-joint
// angle offset (observed − model, Kalman-filtered: planner.offset_drift_deg), which absorbs what Eq. 1
// leaves out (gravity above all); f is a per-knuckle stiffness factor, 1 unless the stiffness fit
// estimates it (belief.estimator: fit; Eq. 1 solved for K: ridge least squares of Δθ on r T / K(P))
// or the stiffness posterior keeps a belief over it (belief.estimator: posterior, and auto under a
// per-episode error: resolve_estimator, estimator.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/loop/loop.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/records/run_folder.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The scenario's closed loop with its MCTS, or with `planner` if one is given (e.g. the lattice MDP's
// policy, LatticeMdpPolicy: the per-action reference of `knuckle sweep`'s noise rows).
EpisodeResult run_episode(const Scenario& s, Planner* planner = nullptr);

std::string episode_summary_text(const Scenario& s, const EpisodeResult& r);

}  // namespace knuckle
