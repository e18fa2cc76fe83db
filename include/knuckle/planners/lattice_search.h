// The exact optimum on the planner's lattice: Dijkstra over (P1, P2, P3, T) with the noise-free
// model and the positive_work cost (never negative, so Dijkstra is exact), and the same goal test.
// It is the yardstick every planner figure is compared with.
#pragma once

#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// Status reached with the optimal path as its trace (both costs of that path reported), or
// unreachable with the reason. `iterations` counts the states settled.
PlanResult plan_optimal(const Scenario& s);

// The oracle of the per-episode stiffness error (plant.noise: per_episode) in the quasi-static
// world: the exact optimum for the stiffness that world draws for planner.seed (stiffness.h
// episode_stiffness_factors), as if the planner knew it. The reference a planner that does not
// know it is measured against; `factors` gets the draw. A draw whose lattice holds no goal is
// unreachable (counted apart, never averaged in).
PlanResult plan_oracle(const Scenario& s, Joints* factors = nullptr);

// The exact optimum for the finger with its knuckles' stiffness scaled by `factors` (a draw the
// caller knows: e.g. the MuJoCo plant's, EpisodeResult::plant_factor). Method "oracle".
PlanResult plan_optimal_for(const Scenario& s, const Joints& factors);

}  // namespace knuckle
