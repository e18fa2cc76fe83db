// The exact optimum on the planner's lattice: Dijkstra over (P1, P2, P3, T) with the noise-free
// model and the positive_work cost (never negative, so Dijkstra is exact), and the same goal test.
// It is the yardstick every planner figure is compared with.
#pragma once

#include "knuckle/planner.h"
#include "knuckle/scenario.h"

namespace knuckle {

// Status reached with the optimal path as its trace (both costs of that path reported), or
// unreachable with the reason. `iterations` counts the states settled.
PlanResult plan_optimal(const Scenario& s);

}  // namespace knuckle
