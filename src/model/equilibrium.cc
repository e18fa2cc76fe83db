#include "knuckle/model/equilibrium.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {
namespace {

constexpr int kMaxNewtonSteps = 50;
constexpr double kQuarterTurnRad = M_PI / 2;

// The map's slope dK/dP at p (N·mm/rad per psi): K0 α, or a table's by central difference.
double map_slope(const FingerParams& f, int j, double p_psi) {
  if (j < static_cast<int>(f.tables.size()) && !f.tables[j].empty()) {
    constexpr double h = 1e-4;  // psi
    const double lo = std::max(0.0, p_psi - h);
    return (table_stiffness(f.tables[j], p_psi + h) - table_stiffness(f.tables[j], lo)) / (p_psi + h - lo);
  }
  return f.k0_nmm_per_rad[j] * f.alpha_per_psi[j];
}

double sealed_psi_per_rad(const FingerParams& f) { return f.statics.sealed_psi_per_deg * 180.0 / M_PI; }

bool has_weights(const FingerParams& f) { return f.statics.link_weight_n.size() == f.knuckles(); }

// c_m of G_j(θ) = Σ_{m ≥ j} c_m cos φ_m (φ_m = θ_0 + … + θ_m, link m's direction): link m's lever
// L_m carries every link beyond it, and half of it its own weight.
Joints gravity_levers_nmm(const FingerParams& f) {
  const int n = f.knuckles();
  Joints c = Joints::Zero(n);
  double beyond = 0;
  for (int m = n - 1; m >= 0; --m) {
    c[m] = f.link_length_mm[m] * (beyond + 0.5 * f.statics.link_weight_n[m]);
    beyond += f.statics.link_weight_n[m];
  }
  return c;
}

}  // namespace

Joints gravity_torque_nmm(const FingerParams& f, const Joints& theta_rad) {
  const int n = f.knuckles();
  Joints g = Joints::Zero(n);
  if (!has_weights(f)) return g;
  const Joints c = gravity_levers_nmm(f);
  double phi = 0, tail = 0;
  Joints term(n);
  for (int m = 0; m < n; ++m) phi += theta_rad[m], term[m] = c[m] * std::cos(phi);
  for (int j = n - 1; j >= 0; --j) tail += term[j], g[j] = tail;
  return g;
}

double knuckle_torque_nmm(const FingerParams& f, int j, double p_psi, double x, double factor, double* slope) {
  const double c = sealed_psi_per_rad(f);
  const double pk = p_psi + c * x;
  const double p_own = std::max(0.0, pk);
  const double k = knuckle_stiffness(f, j, p_own);
  const double s = f.statics.stiffening_at_90deg / kQuarterTurnRad;
  const double stiffen = 1 + s * std::fabs(x);
  if (slope) {
    const double dk = pk > 0 ? map_slope(f, j, p_own) * c : 0.0;
    const double ds = x > 0 ? s : x < 0 ? -s : 0.0;
    *slope = factor * (dk * stiffen * x + k * ds * x + k * stiffen);
  }
  return factor * k * stiffen * x;
}

Joints knuckle_pressure_psi(const FingerParams& f, const Joints& p_psi, const Joints& dtheta_rad) {
  const double c = sealed_psi_per_rad(f);
  return (p_psi + c * dtheta_rad).cwiseMax(0.0);
}

Equilibrium solve_equilibrium(const FingerParams& f, const Joints& p_psi, double t_n, const Joints& factors,
                              const Joints* guess) {
  const int n = f.knuckles();
  Equilibrium e;
  if (guess) e.dtheta_rad = *guess;
  else e.dtheta_rad = deflection(ideal_stiffness(f, p_psi).cwiseProduct(factors), f.moment_arm_mm, t_n);
  const bool weights = has_weights(f);
  const Joints levers = weights ? gravity_levers_nmm(f) : Joints::Zero(n);
  Joints slope(n), r(n);
  // The balance's residual at x; its largest entry.
  auto residual = [&](const Joints& x, Joints* d) {
    const Joints g = gravity_torque_nmm(f, f.neutral_rad + x);
    double worst = 0;
    for (int j = 0; j < n; ++j) {
      r[j] = knuckle_torque_nmm(f, j, p_psi[j], x[j], factors[j], d ? &(*d)[j] : nullptr) - f.moment_arm_mm[j] * t_n - g[j];
      // A NaN compares false with everything: it must not pass for a balance.
      worst = std::isfinite(r[j]) ? std::max(worst, std::fabs(r[j])) : std::numeric_limits<double>::infinity();
    }
    return worst;
  };
  double worst = residual(e.dtheta_rad, &slope);
  JointMatrix jac(n, n);
  while (worst > kEquilibriumTolNmm && e.iterations < kMaxNewtonSteps) {
    // dR_j/dx_k = δ_jk τ'_j − dG_j/dθ_k, with dG_j/dθ_k = −Σ_{m ≥ max(j,k)} c_m sin φ_m.
    jac.setZero();
    if (weights) {
      Joints tail_sin(n);
      double phi = 0;
      Joints sn(n);
      for (int m = 0; m < n; ++m) phi += f.neutral_rad[m] + e.dtheta_rad[m], sn[m] = levers[m] * std::sin(phi);
      double tail = 0;
      for (int m = n - 1; m >= 0; --m) tail += sn[m], tail_sin[m] = tail;
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) jac(j, k) = tail_sin[std::max(j, k)];
    }
    for (int j = 0; j < n; ++j) jac(j, j) += slope[j];
    const Joints step = jac.partialPivLu().solve(-r);
    if (!step.allFinite()) break;
    // Halve the step until the residual falls (at most 30 halvings).
    double t = 1;
    Joints x = e.dtheta_rad + step;
    Joints next_slope(n);
    double next = residual(x, &next_slope);
    for (int h = 0; h < 30 && !(next < worst); ++h) {
      t *= 0.5;
      x = e.dtheta_rad + t * step;
      next = residual(x, &next_slope);
    }
    ++e.iterations;
    if (!(next < worst)) break;  // no descent: stuck (reported as not converged)
    e.dtheta_rad = x;
    slope = next_slope;
    worst = next;
  }
  e.residual_nmm = worst;
  e.converged = worst <= kEquilibriumTolNmm;
  return e;
}

double joint_equilibrium_rad(const FingerParams& f, int j, double p_psi, double t_n, double load_nmm, double factor,
                             bool* converged) {
  if (converged) *converged = true;
  const double target = f.moment_arm_mm[j] * t_n + load_nmm;
  if (target == 0) return 0;
  auto g = [&](double x, double* d) { return knuckle_torque_nmm(f, j, p_psi, x, factor, d) - target; };
  // g(0) = −target. Bracket the root between 0 and Eq. 1's guess, doubled until g changes sign
  // (τ rises with |x| wherever the map does not soften faster than 1/|x|: every physical map).
  const double eq1 = target / (factor * knuckle_stiffness(f, j, p_psi));
  double neg = 0, pos = eq1;  // g(neg) < 0 < g(pos), as target > 0 has it; swapped below otherwise
  if (target < 0) std::swap(neg, pos);
  double far = eq1;
  for (int i = 0; i < 60 && (g(far, nullptr) > 0) != (target > 0); ++i) far *= 2;
  (target > 0 ? pos : neg) = far;
  double x = eq1;
  for (int i = 0; i < 200; ++i) {
    double d;
    const double v = g(x, &d);
    if (std::fabs(v) <= kEquilibriumTolNmm || std::fabs(pos - neg) < 1e-15) return x;
    (v < 0 ? neg : pos) = x;
    double nx = d != 0 ? x - v / d : 0.5 * (neg + pos);
    if (!(nx > std::min(neg, pos) && nx < std::max(neg, pos))) nx = 0.5 * (neg + pos);
    x = nx;
  }
  if (converged) *converged = std::isfinite(x) && std::fabs(g(x, nullptr)) <= kEquilibriumTolNmm;
  return x;
}

std::string equilibrium_failure(const Equilibrium& e, const Joints& p_psi, double t_n) {
  char b[256];
  std::snprintf(b, sizeof b,
                "the quasi-static equilibrium did not converge at P = [%s] psi, T = %.3g N (%d Newton steps, "
                "%.3g N·mm left unbalanced)",
                joined(p_psi, "%.3g").c_str(), t_n, e.iterations, e.residual_nmm);
  return b;
}

Joints model_deflection(const FingerParams& f, const Joints& p_psi, double t_n) {
  if (!f.statics.any()) return deflection(ideal_stiffness(f, p_psi), f.moment_arm_mm, t_n);
  const Equilibrium e = solve_equilibrium(f, p_psi, t_n, Joints::Ones(f.knuckles()));
  if (!e.converged) throw std::runtime_error(equilibrium_failure(e, p_psi, t_n));
  return e.dtheta_rad;
}

}  // namespace knuckle
