// The expected positive work of a step under per-action stiffness noise (expected_cost.h): the
// lattice MDP's step costs and the planner's (planner.expected_step_costs).
#include "knuckle/problem/expected_cost.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "knuckle/problem/quadrature.h"

namespace knuckle {

namespace {

// One joint's nodes over the factor f drawn at x: the tendon term's conditional mean and variance
// given f, with the node's weight.
struct JointNodes {
  int n = 0;
  double mu[64], var[64], w[64];
};

constexpr double kEdge = 8.0;  // ε beyond ±8 carries < 1e-15 of the mass

// Eq. 2's knuckle term of the step x → y: the pumps' work, deterministic, N·mm.
double pump_work(const FingerProblem& prob, const FingerState& x, const FingerState& y) {
  const Joints p0 = prob.pressures_psi(x), p1 = prob.pressures_psi(y);
  return (prob.gamma() * p0.cwiseProduct(p1 - p0)).cwiseMax(0.0).sum();
}

// One joint's tendon term X_j = a_j g − b_j g² f′ (g = 1 / f, the deflection at x is d g;
// a_j = r_j T′ d, b_j = K′_j d²) over f′ ~ N(1, σ²): mean a_j g − b_j g², variance σ² b_j² g⁴.
struct Moments {
  double mean, var;
};
Moments tendon_moments(double a, double b, double g, double sigma) {
  return {a * g - b * g * g, sigma * sigma * b * b * g * g * g * g};
}

// E[max(0, Σ_j X_j)] over the joints' nodes: each node's X_j Gaussian, the sum's too. The last
// joint's Gaussian is integrated in closed form, the others by their nodes (depth-first, the
// weights multiplied on the way down, each leaf's term added to `e`).
void integrate_from(const JointNodes* j, int n, int d, double mu, double var, double w, double& e) {
  if (d == n - 1) {
    double inner = 0;
    for (int a = 0; a < j[d].n; ++a) inner += j[d].w[a] * positive_part(mu + j[d].mu[a], std::sqrt(var + j[d].var[a]));
    e += w * inner;
    return;
  }
  for (int a = 0; a < j[d].n; ++a) integrate_from(j, n, d + 1, mu + j[d].mu[a], var + j[d].var[a], w * j[d].w[a], e);
}

double integrate(const JointNodes* j, int n) {
  double e = 0;
  if (n == 1) {
    integrate_from(j, n, 0, 0.0, 0.0, 1.0, e);
    return e;
  }
  // The first joint's terms start the sums as they are (no 0 + μ), so that a finger of three
  // computes exactly what the three nested loops did.
  for (int a = 0; a < j[0].n; ++a) integrate_from(j, n, 1, j[0].mu[a], j[0].var[a], j[0].w[a], e);
  return e;
}

}  // namespace

double expected_step_cost(const FingerProblem& prob, const FingerState& x_in, int a, bool unconditioned,
                          const ExpectedCostQuadrature& o) {
  const FingerState x{x_in.p, x_in.t, Joints::Zero(prob.knuckles())};
  if (a < 0 || a >= prob.num_actions() || !prob.available(x, a))
    throw std::invalid_argument("expected_step_cost: action " + std::to_string(a) + " is not available there");
  const FingerState y = prob.apply(x, a);
  const double goal_p = unconditioned ? 0.0 : prob.goal_probability(x);
  const double pump = pump_work(prob, x, y);
  const double t0 = prob.tension_n(x), t1 = prob.tension_n(y);
  // A slack tendon before (Δθ = 0) or after (the release earns nothing) leaves the pumps alone.
  if (t0 == 0 || t1 == 0) return pump * (1 - goal_p);

  const FingerParams& f = prob.finger();
  const double sigma = f.sigma;
  const Joints k0 = prob.stiffness(x), k1 = prob.stiffness(y);
  auto factor = [&](double eps) { return std::max(1.0 + sigma * eps, 0.05); };

  // Per joint (tendon_moments): X_j = a_j g − b_j g² f′ is Gaussian given the factor f = 1 / g.
  // The nodes of each joint are written (ε, weight) into out.mu / out.w first, then turned into the
  // conditional mean and variance in place (no allocation: this runs for every edge of the box).
  auto fill = [&](int j, JointNodes& out) {
    const double d = f.moment_arm_mm[j] * t0 / k0[j];
    const double aj = f.moment_arm_mm[j] * t1 * d, bj = k1[j] * d * d;
    for (int k = 0; k < out.n; ++k) {
      const Moments m = tendon_moments(aj, bj, 1.0 / factor(out.mu[k]), sigma);
      out.mu[k] = m.mean;
      out.var[k] = m.var;
    }
  };
  const int n = prob.knuckles();
  JointNodes nodes[kMaxKnuckles];
  const QuadratureRule& gh = gauss_hermite(sigma > 0 ? std::clamp(o.nodes, 1, 63) : 1);  // 1 node: ε = 0
  for (int j = 0; j < n; ++j) {
    nodes[j].n = static_cast<int>(gh.x.size());
    std::copy(gh.x.begin(), gh.x.end(), nodes[j].mu);
    std::copy(gh.w.begin(), gh.w.end(), nodes[j].w);
    fill(j, nodes[j]);
  }
  double tendon = integrate(nodes, n);

  // Subtract the part where the goal test passed at x: each joint's f within its band.
  if (goal_p > 1e-9) {  // below, the part is under 1e-9 of the cost
    if (sigma == 0) {
      tendon = 0;  // the test passed for sure (goal_p is 1)
    } else {
      for (int j = 0; j < n; ++j) {
        double f_lo, f_hi;  // goal_p > 0, so every joint has a band
        prob.factor_band(j, f.moment_arm_mm[j] * t0 / k0[j], f_lo, f_hi);
        const double e_lo = std::max(-kEdge, (f_lo - 1.0) / sigma);
        const double e_hi = std::isfinite(f_hi) ? std::min(kEdge, (f_hi - 1.0) / sigma) : kEdge;
        const double mid = 0.5 * (e_lo + e_hi), half = 0.5 * (e_hi - e_lo);
        // A band wide in ε (small σ: at 0.02 a 1° band spans ±1.5–2.5 ε) needs more nodes than
        // o.band_nodes: 4 nodes on ±2.5 miss 1.3 % of the Gaussian's mass there, and the failed-test
        // part it is subtracted from is then the small remainder (p near 1). Four per unit of ε.
        const int n_band = std::clamp(std::max(o.band_nodes, static_cast<int>(std::ceil(4.0 * half))), 1, 63);
        const QuadratureRule& gl = gauss_legendre(n_band);
        nodes[j].n = static_cast<int>(gl.x.size());
        for (int k = 0; k < nodes[j].n; ++k) {
          nodes[j].mu[k] = mid + half * gl.x[static_cast<size_t>(k)];
          nodes[j].w[k] = half * gl.w[static_cast<size_t>(k)] * normal_pdf(nodes[j].mu[k]);
        }
        fill(j, nodes[j]);
      }
      tendon -= integrate(nodes, n);
    }
  }
  return std::max(0.0, tendon) + pump * (1 - goal_p);
}

double expected_step_cost_seen(const FingerProblem& prob, const FingerState& x, int a) {
  if (a < 0 || a >= prob.num_actions() || !prob.available(x, a))
    throw std::invalid_argument("expected_step_cost_seen: action " + std::to_string(a) + " is not available there");
  const FingerState y = prob.apply(x, a);
  const double t1 = prob.tension_n(y), sigma = prob.finger().sigma;
  const Joints k1 = prob.stiffness(y);
  double mu = 0, var = 0;
  for (int j = 0; j < prob.knuckles(); ++j) {  // the deflection seen is known: d = Δθ_j, g = 1
    const double th = x.dtheta[j];
    const Moments m = tendon_moments(prob.finger().moment_arm_mm[j] * t1 * th, k1[j] * th * th, 1.0, sigma);
    mu += m.mean;
    var += m.var;
  }
  return positive_part(mu, std::sqrt(var)) + pump_work(prob, x, y);
}

}  // namespace knuckle
