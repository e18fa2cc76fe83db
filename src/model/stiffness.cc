#include "knuckle/model/stiffness.h"

#include <algorithm>
#include <cmath>

namespace knuckle {
namespace {

// The interval [p_i, p_{i+1}] that holds p (the table has at least two points).
size_t interval(const std::vector<double>& p, double x) {
  const auto it = std::upper_bound(p.begin(), p.end(), x);
  const size_t i = it == p.begin() ? 0 : static_cast<size_t>(it - p.begin()) - 1;
  return std::min(i, p.size() - 2);
}

// Fritsch–Carlson tangents at the table's points: the harmonic-mean-like three-point slopes,
// zero where the data is flat or turns, limited so the cubic stays monotone between points.
double tangent(const StiffnessTable& m, size_t i) {
  const std::vector<double>& p = m.p_psi;
  const std::vector<double>& k = m.k_nmm_per_rad;
  const size_t n = p.size();
  auto slope = [&](size_t a) { return (k[a + 1] - k[a]) / (p[a + 1] - p[a]); };
  if (i == 0) return slope(0);
  if (i == n - 1) return slope(n - 2);
  const double s0 = slope(i - 1), s1 = slope(i);
  if (s0 * s1 <= 0) return 0.0;
  // Fritsch–Butland: the weighted harmonic mean keeps the tangent within 3 × either slope.
  const double h0 = p[i] - p[i - 1], h1 = p[i + 1] - p[i];
  const double w0 = 2 * h1 + h0, w1 = h1 + 2 * h0;
  return (w0 + w1) / (w0 / s0 + w1 / s1);
}

}  // namespace

double table_stiffness(const StiffnessTable& m, double x) {
  const std::vector<double>& p = m.p_psi;
  const std::vector<double>& k = m.k_nmm_per_rad;
  if (x <= p.front()) return k.front();
  if (x >= p.back()) return k.back();
  const size_t i = interval(p, x);
  const double h = p[i + 1] - p[i], t = (x - p[i]) / h;
  if (!m.monotone_spline) return k[i] + t * (k[i + 1] - k[i]);
  // Cubic Hermite on [p_i, p_{i+1}] with the limited tangents.
  const double d0 = tangent(m, i), d1 = tangent(m, i + 1);
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * k[i] + (t3 - 2 * t2 + t) * h * d0 + (-2 * t3 + 3 * t2) * k[i + 1] + (t3 - t2) * h * d1;
}

double table_sigma(const StiffnessTable& m, double x) {
  if (m.sigma.empty()) return 0.0;
  if (m.sigma.size() == 1) return m.sigma[0];
  const std::vector<double>& p = m.p_psi;
  if (x <= p.front()) return m.sigma.front();
  if (x >= p.back()) return m.sigma.back();
  const size_t i = interval(p, x);
  const double t = (x - p[i]) / (p[i + 1] - p[i]);
  return m.sigma[i] + t * (m.sigma[i + 1] - m.sigma[i]);
}

FingerParams scaled_stiffness(FingerParams finger, const Joints& factors) {
  for (int j = 0; j < finger.knuckles(); ++j) {
    finger.k0_nmm_per_rad[j] *= factors[j];
    if (j < static_cast<int>(finger.tables.size()))
      for (double& k : finger.tables[j].k_nmm_per_rad) k *= factors[j];
  }
  return finger;
}

}  // namespace knuckle
