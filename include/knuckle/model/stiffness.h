// The knuckle's stiffness map (paper Fig. 4, docs/DESIGN.md §1).
#pragma once

#include <Eigen/Core>

#include "knuckle/io/rng.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// Ideal stiffness K_j(P) = K0_j (1 + α P_j), N·mm/rad.
inline Eigen::Vector3d ideal_stiffness(const FingerParams& f, const Eigen::Vector3d& p_psi) {
  return f.k0_nmm_per_rad.cwiseProduct((Eigen::Vector3d::Ones() + f.alpha_per_psi * p_psi));
}

// The factor (1 + σ ε) that turns ideal into actual stiffness, ε ~ N(0, 1) (Fig. 4).
// Floored at 0.05: a σ near the validated maximum of 0.5 could otherwise draw a zero or negative
// stiffness, which no knuckle has.
inline double stiffness_factor(double sigma, Rng& rng) {
  if (sigma == 0.0) return 1.0;
  const double f = 1.0 + sigma * rng.normal();
  return f < 0.05 ? 0.05 : f;
}

inline Eigen::Vector3d noisy_stiffness(const FingerParams& f, const Eigen::Vector3d& p_psi, Rng& rng) {
  Eigen::Vector3d k = ideal_stiffness(f, p_psi);
  for (int j = 0; j < 3; ++j) k[j] *= stiffness_factor(f.sigma, rng);
  return k;
}

// The per-episode stiffness error of the quasi-static world seeded `seed`: each knuckle's factor
// (1 + σ ε), drawn once (the first draws of the world's stream). What the oracle plans on.
inline Eigen::Vector3d episode_stiffness_factors(double sigma, uint64_t seed) {
  Rng rng(seed);
  Eigen::Vector3d f;
  for (int j = 0; j < 3; ++j) f[j] = stiffness_factor(sigma, rng);
  return f;
}
// `finger` with its stiffness scaled by those factors and no noise left: the finger as it is.
inline FingerParams with_stiffness_factors(FingerParams finger, const Eigen::Vector3d& factors) {
  finger.k0_nmm_per_rad = finger.k0_nmm_per_rad.cwiseProduct(factors);
  finger.sigma = 0;
  return finger;
}

}  // namespace knuckle
