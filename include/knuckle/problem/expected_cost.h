// The expected positive work of one step under per-action stiffness noise: what the
// lattice MDP charges its transitions (lattice_mdp.h) and the planner its steps with
// planner.expected_step_costs (FingerProblem::step_mean). Its own header so that the problem does
// not include the MDP built on it. How it is integrated: lattice_mdp.h's header comment.
#pragma once

#include "knuckle/problem/finger_problem.h"

namespace knuckle {

// The quadrature: Gauss–Hermite nodes per joint over the factor drawn at x, Gauss–Legendre nodes
// per joint on its goal band (at least 4 per unit of ε, whatever is asked). At σ = 0.10, 6 and 10
// Hermite nodes give the pinch's MDP value within 0.002 N·mm.
struct ExpectedCostQuadrature {
  int nodes = 6;
  int band_nodes = 4;
};

// E[positive work of the step x → x' · 1{goal test failed at x}] (or unconditioned, E[c], if
// `unconditioned`), N·mm, for the lattice point of x (its angles are ignored) and action a. Both
// factors drawn as FingerProblem's noise model says (σ of its belief). std::invalid_argument for an
// action not available at x.
double expected_step_cost(const FingerProblem& prob, const FingerState& x, int a, bool unconditioned = false,
                          const ExpectedCostQuadrature& q = {});

// E[positive work of the step x → x'] given the deflections observed at x (x.dtheta, rad), N·mm:
// only the factor f' drawn at x' is unknown (σ of the belief), so the tendon's sum
// X = Σ_j (r_j T' Δθ_j − K'_j f'_j Δθ_j²) is Gaussian and E[max(0, X)] is closed form. What a step
// from an observed state costs on average (lattice_mdp.h advantage_excess).
double expected_step_cost_seen(const FingerProblem& prob, const FingerState& x, int a);

}  // namespace knuckle
