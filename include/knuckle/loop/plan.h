// Whole runs in the quasi-static world: receding-horizon planning (paper Algorithm 1's outer loop,
// `knuckle plan`: the loop with Eq. 1 as the world and the MCTS as the planner), the lattice MDP's
// policy run the same way, and a scenario's exact reference (`knuckle optimal`).
#pragma once

#include <chrono>

#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The quasi-static world: Eq. 1 executes each step with the stiffness noise of `truth` (the
// scenario's finger), the planner plans on `belief` (planner_belief: finger.sigma unless the
// scenario's belief section says otherwise).
// plant.noise: per_episode makes the world's error a fixed bias (quasi_static_world.h), which
// the planner does not know: it plans on belief.sigma (else 0) and follows the bias with the
// estimator belief.estimator names (resolve_estimator, EstimatorLoop::quasi_static: auto is the
// stiffness posterior there, and none under per-action noise), as an episode does.
PlanResult plan_mcts(const Scenario& s);
// sensing: the world is read through the finger's sensors (NoisySensorWorld, streams::kSensor).
// `estimator`: belief.estimator. planner.cutoff_s counts from `started`: a caller whose run the
// plan is part of (the gripper) gives its own start, so that one cut-off bounds the whole run.
PlanResult plan_mcts(const Belief& truth, const Belief& belief, const PlannerParams& planner,
                     PlantNoise noise = PlantNoise::per_action, const Sensing& sensing = {},
                     EstimatorKind estimator = EstimatorKind::automatic,
                     std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now());


// The reference run of a scenario with per-action noise: the lattice MDP of the nominal model
// (σ = finger.sigma), its policy executed in the quasi-static world seeded as plan_mcts's is, so
// both meet the same draws while their actions agree. Method "lattice-mdp"; expected_nmm is the
// MDP's expected cost. Unreachable (with the reason) where the lattice holds no goal. Throws
// ScenarioError for σ > kMaxSigma (finger.sigma) or a box above kMaxBoxStates (the step keys).
PlanResult plan_lattice_mdp(const Scenario& s, const LatticeMdpOptions& o = {});
// The same with the MDP solved beforehand (of nominal_belief(s): one solve serves every seed);
// planning_s is then 0.
PlanResult plan_lattice_mdp(const Scenario& s, const LatticeMdp& mdp);

// The exact reference of a scenario, what `knuckle optimal` prints: without noise the lattice
// optimum (plan_optimal), with a per-episode error the oracle of the seed's draw (plan_oracle;
// `factors` gets the draw, else ones), with noise per action the lattice MDP (plan_lattice_mdp).
PlanResult plan_reference(const Scenario& s, Joints* factors = nullptr);

}  // namespace knuckle
