// What the planner believes, apart from what the world is (docs/DESIGN.md §6).
//
// The world (the scenario's plant section, the stiffness error it draws, gravity, the MJCF model)
// is what executes an action. The belief is the model the planner plans on: Eq. 1 with the
// parameters it assumes (its estimate of the neutral pose and of each knuckle's stiffness), the
// noise it assumes, the goal, the lattice and cost, and its objective's extras. FingerProblem is
// built from a Belief, never from a Scenario; estimators (estimator.h) update it from what was seen.
#pragma once

#include <optional>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

struct Belief {
  FingerParams finger;  // finger.sigma: the stiffness noise the planner assumes per transition
  GoalParams goal;
  ProblemParams problem;
  double terminal_penalty_per_deg = 10.0;  // planner.terminal_penalty_per_deg
  double step_penalty_nmm = 0.01;          // planner.step_penalty_nmm (objective only)
  // planner.expected_step_costs (FingerProblem::step_mean). False for a Belief built by hand (the
  // noise-free step cost); nominal_belief copies the scenario's, whose default is true.
  bool expected_step_costs = false;
  // experimental.noise_aware_target (FingerProblem::greedy_action); false for a Belief built by hand.
  bool noise_aware_target = false;
  // How sure the planner is of each knuckle's stiffness factor: the standard deviation of its
  // belief (the stiffness posterior's); 0 when it takes finger.k0 as known. A per-episode error
  // the planner has not yet measured is what this carries; finger.sigma is the noise per transition.
  Joints stiffness_sd = Joints::Zero(3);  // one per knuckle
  // belief.aim_inside_sd: when set, under a noisy sensor the closed loop judges and plans the goal
  // on the estimator's estimate of the angles, this many of its standard deviations inside the
  // tolerance; unset, on the reading.
  std::optional<double> aim_inside_sd;
};

// The scenario's nominal model, as the world is calibrated: finger.sigma is the world's noise, and
// finger.statics the plant's terms if the resolved belief.model is `plant`.
Belief nominal_belief(const Scenario& s);
// belief.model with `auto` resolved: `plant` where the plant has stiffening, sealed knuckles or
// gravity in air (terms that move the shipped finger by more than its tolerance), else `eq1`; always
// `eq1` for the gripper, whose contact model and hold plan are Eq. 1's (validate refuses `plant` there). Under water
// the links weigh 9 % of their weight in air: the sag stays near 0.5°, inside the 1° tolerance,
// and Eq. 1's plan costs within 0.1 % in the plant (docs/sweep/plant_variants.md), so the paper's
// figures keep Eq. 1.
BeliefModel resolved_belief_model(const Scenario& s);
// The plant's terms as a quasi-static model holds them: its stiffening and sealing, and each link's
// weight less its buoyancy (the generated MJCF's capsules at kLinkDensityKgM3; water's buoyancy
// where plant.medium is water), none without gravity.
StaticTerms plant_static_terms(const Scenario& s);
// What the planner believes (the scenario's `belief:` section, else the nominal model): the noise
// it assumes is belief.sigma if given, else finger.sigma if the world redraws the error per
// action, else 0.
Belief planner_belief(const Scenario& s, bool world_redraws_per_action);

}  // namespace knuckle
