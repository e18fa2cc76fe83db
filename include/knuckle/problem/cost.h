// The actuator effort of one step, paper Eq. 2, in both modes (docs/DESIGN.md §2). Unit: N·mm.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

struct StepCost {
  double eq2 = 0;            // exactly as printed: signed, releases earn negative cost
  double positive_work = 0;  // actuators that cannot recover energy: never negative

  double of(CostMode m) const { return m == CostMode::eq2 ? eq2 : positive_work; }
};

// From step i−1 to step i. Angles are deflections from neutral in rad; k_i is the (actual)
// stiffness at step i in N·mm/rad; pressures in psi; γ in N·mm/psi².
inline StepCost step_cost(const Joints& dtheta_prev, const Joints& dtheta,
                          const Joints& k_i, const Joints& p_prev,
                          const Joints& p, double gamma) {
  // Eq. 2: c_i = Σ_j (Δθ_i,j − Δθ_i−1,j) K_i,j Δθ_i−1,j  +  γ Σ_j P_i−1,j (P_i,j − P_i−1,j)
  const double tendon = ((dtheta - dtheta_prev).cwiseProduct(k_i)).dot(dtheta_prev);
  const Joints knuckle = gamma * p_prev.cwiseProduct(p - p_prev);
  // positive_work: one tendon motor, clamped as a whole; each knuckle's pump on its own.
  return {tendon + knuckle.sum(), std::max(0.0, tendon) + knuckle.cwiseMax(0.0).sum()};
}

}  // namespace knuckle
