// The knuckles' stiffness maps (paper Fig. 4, docs/DESIGN.md §1): K0 (1 + α P) per knuckle, or a
// measured table.
#pragma once

#include <Eigen/Core>

#include "knuckle/io/rng.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// A measured table's K at pressure p (psi): linear between its points or, with monotone_spline,
// the Fritsch–Carlson monotone cubic through them (never overshoots, so a non-decreasing table
// gives a non-decreasing map). Constant beyond the ends. N·mm/rad.
double table_stiffness(const StiffnessTable& m, double p_psi);

// The table's uncertainty (fraction of K) at p: its own σ per point (interpolated linearly), the
// knuckle's single σ, or 0 if it gives none.
double table_sigma(const StiffnessTable& m, double p_psi);

// Knuckle j's ideal stiffness K_j(P), N·mm/rad.
inline double knuckle_stiffness(const FingerParams& f, int j, double p_psi) {
  if (j < static_cast<int>(f.tables.size()) && !f.tables[j].empty()) return table_stiffness(f.tables[j], p_psi);
  return f.k0_nmm_per_rad[j] * (1.0 + f.alpha_per_psi[j] * p_psi);
}

// Ideal stiffness of every knuckle at pressures p, N·mm/rad.
inline Joints ideal_stiffness(const FingerParams& f, const Joints& p_psi) {
  Joints k(f.knuckles());
  for (int j = 0; j < f.knuckles(); ++j) k[j] = knuckle_stiffness(f, j, p_psi[j]);
  return k;
}

// The factor (1 + σ ε) that turns ideal into actual stiffness, ε ~ N(0, 1) (Fig. 4).
// Floored at 0.05: a σ near the validated maximum of 0.5 could otherwise draw a zero or negative
// stiffness, which no knuckle has.
inline double stiffness_factor(double sigma, Rng& rng) {
  if (sigma == 0.0) return 1.0;
  const double f = 1.0 + sigma * rng.normal();
  return f < 0.05 ? 0.05 : f;
}

inline Joints noisy_stiffness(const FingerParams& f, const Joints& p_psi, Rng& rng) {
  Joints k = ideal_stiffness(f, p_psi);
  for (int j = 0; j < f.knuckles(); ++j) k[j] *= stiffness_factor(f.sigma, rng);
  return k;
}

// The per-episode stiffness error of the quasi-static world seeded `seed`: each knuckle's factor
// (1 + σ ε), drawn once (the first draws of the world's stream). What the oracle plans on.
inline Joints episode_stiffness_factors(double sigma, uint64_t seed, int knuckles) {
  Rng rng(seed);
  Joints f(knuckles);
  for (int j = 0; j < knuckles; ++j) f[j] = stiffness_factor(sigma, rng);
  return f;
}

// `finger` with every knuckle's map scaled by its factor (K0 and a table's K alike).
FingerParams scaled_stiffness(FingerParams finger, const Joints& factors);

// `finger` with its stiffness scaled by those factors and no noise left: the finger as it is.
inline FingerParams with_stiffness_factors(FingerParams finger, const Joints& factors) {
  finger = scaled_stiffness(std::move(finger), factors);
  finger.sigma = 0;
  return finger;
}

}  // namespace knuckle
