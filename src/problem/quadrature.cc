#include "knuckle/problem/quadrature.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <mutex>

namespace knuckle {

namespace {

// The nodes are the eigenvalues of the Jacobi matrix of the orthogonal polynomials' recurrence,
// the weights the squared first components of its eigenvectors times the total mass.
QuadratureRule golub_welsch(int n, double (*offdiag)(int), double mass) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) j(k - 1, k) = j(k, k - 1) = offdiag(k);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(j);
  QuadratureRule r;
  for (int k = 0; k < n; ++k) {
    r.x.push_back(es.eigenvalues()[k]);
    r.w.push_back(mass * es.eigenvectors()(0, k) * es.eigenvectors()(0, k));
  }
  return r;
}

const QuadratureRule& cached(std::array<QuadratureRule, 64>& cache, std::once_flag (&once)[64], int n,
                             double (*offdiag)(int), double mass) {
  const size_t i = static_cast<size_t>(std::clamp(n, 1, 63));
  std::call_once(once[i], [&] { cache[i] = golub_welsch(static_cast<int>(i), offdiag, mass); });
  return cache[i];
}

}  // namespace

const QuadratureRule& gauss_hermite(int n) {
  static std::array<QuadratureRule, 64> cache;
  static std::once_flag once[64];
  return cached(cache, once, n, [](int k) { return std::sqrt(static_cast<double>(k)); }, 1.0);
}

const QuadratureRule& gauss_legendre(int n) {
  static std::array<QuadratureRule, 64> cache;
  static std::once_flag once[64];
  return cached(cache, once, n, [](int k) { return k / std::sqrt(4.0 * k * k - 1.0); }, 2.0);
}

double normal_pdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2 * M_PI); }
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double positive_part(double mu, double s) {
  if (s <= 0) return std::max(0.0, mu);
  const double z = mu / s;
  if (z > 9) return mu;
  if (z < -9) return 0.0;
  return mu * normal_cdf(z) + s * normal_pdf(z);
}

}  // namespace knuckle
