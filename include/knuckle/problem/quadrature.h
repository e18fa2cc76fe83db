// Gaussian quadrature rules (Golub–Welsch) and the normal positive part, for
// the expected step costs (expected_cost.h) of the per-action reference (lattice_mdp.h) and of the
// planner's steps (FingerProblem::step_mean).
#pragma once

#include <vector>

namespace knuckle {

struct QuadratureRule {
  std::vector<double> x, w;
};
// Probabilists' Gauss–Hermite: ∫ h(ε) φ(ε) dε ≈ Σ w_k h(x_k) (weights sum to 1). n in [1, 63].
const QuadratureRule& gauss_hermite(int n);
// Gauss–Legendre on [−1, 1] (weights sum to 2). n in [1, 63].
const QuadratureRule& gauss_legendre(int n);

double normal_pdf(double x);
double normal_cdf(double x);
// E[max(0, X)] for X ~ N(mu, s²) (s = 0: max(0, mu)).
double positive_part(double mu, double s);

}  // namespace knuckle
