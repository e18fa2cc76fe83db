// The exact optimum on the planner's lattice: Dijkstra over (P1, P2, P3, T) with the noise-free
// model and the positive_work cost (never negative, so Dijkstra is exact), and the same goal test.
// It is the yardstick every planner figure is compared with.
#pragma once

#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// How the exact optimum is searched: Dijkstra over the whole lattice in arrays (its states up to
// kMaxLatticeStates), or A* over the states it reaches (a hash table), guided by a lower bound on
// the positive work still to come that never overestimates it and never drops by more than a
// step's cost (so A* settles each state once, at its optimum): every knuckle below the lowest
// pressure any goal point has must pump up to it (γ ΔP² i per step from index i), and the tension
// must climb to the lowest a goal point has (a T+ step at index k does at least
// k ΔT² Σ_j r_j² / K_max,j of tendon work). `automatic`: Dijkstra where it fits, else A*.
enum class ExactSearch { automatic, dijkstra, astar };

// Status reached with the optimal path as its trace (both costs of that path reported), or
// unreachable with the reason. `iterations` counts the states settled.
PlanResult plan_optimal(const Scenario& s, ExactSearch how = ExactSearch::automatic);

// The lower bound A* is guided by, from `x` (N·mm; 0 at a goal point's controls and beyond).
double remaining_work_bound(const FingerProblem& prob, const FingerState& x);

// The oracle of the per-episode stiffness error (plant.noise: per_episode) in the quasi-static
// world: the exact optimum for the stiffness that world draws for planner.seed (stiffness.h
// episode_stiffness_factors), as if the planner knew it. The reference a planner that does not
// know it is measured against; `factors` gets the draw. A draw whose lattice holds no goal is
// unreachable (counted apart, never averaged in).
PlanResult plan_oracle(const Scenario& s, Joints* factors = nullptr, ExactSearch how = ExactSearch::automatic);

// The exact optimum for the finger with its knuckles' stiffness scaled by `factors` (a draw the
// caller knows: e.g. the MuJoCo plant's, EpisodeResult::plant_factor). Method "oracle".
PlanResult plan_optimal_for(const Scenario& s, const Joints& factors, ExactSearch how = ExactSearch::automatic);

}  // namespace knuckle
