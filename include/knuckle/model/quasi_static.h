// The quasi-static finger (paper Eq. 1) and what its stiffness range can reach.
#pragma once

#include <Eigen/Core>
#include <string>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

// Eq. 1, K Δθ + J_aᵀ f_a = 0 with the tendon flexing the finger: Δθ_j = r_j T / K_j (rad).
// r in mm, T in N, K in N·mm/rad.
inline Joints deflection(const Joints& k_nmm_per_rad, const Joints& r_mm,
                                  double tension_n) {
  return (r_mm * tension_n).cwiseQuotient(k_nmm_per_rad);
}

// θ = θ0 + Δθ, rad: Eq. 1, or the finger's static balance if it holds the plant's terms
// (FingerParams::statics, equilibrium.h).
Joints joint_angles(const FingerParams& f, const Joints& p_psi, double tension_n);

struct Reachability {
  bool reachable = true;
  std::string reason;   // empty when reachable
  double t_min_n = 0;   // tensions that can put every joint within tolerance (continuous controls)
  double t_max_n = 0;
};

// Closed-form verdict with continuous controls. Because Δθ_j / Δθ_k = (r_j/r_k) K_k / K_j, a goal
// is reachable only if a tension T ≤ T_max exists with r_j T / K_max,j ≤ hi_j and
// r_j T / K_min,j ≥ lo_j for every joint, [lo_j, hi_j] being the goal's tolerance band on Δθ_j.
// The reason names the joint pair whose needed ratio exceeds K_max / K_min, a goal below the
// neutral angle (the tendon only flexes), or a tension above T_max.
Reachability check_reachability(const FingerParams& f, const GoalParams& g);

}  // namespace knuckle
