#include "knuckle/estimators/distributions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace knuckle::stats {
namespace {

constexpr double kEps = 1e-15;
constexpr double kTiny = 1e-300;

// The continued fraction of I_x(a, b) by the modified Lentz method (converges for x < (a+1)/(a+b+2)).
double beta_fraction(double a, double b, double x) {
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < kEps) break;
  }
  return h;
}

// The x in [lo, hi] where an increasing `cdf` reaches p, by bisection (hi doubled until it brackets).
template <class Cdf>
double invert(const Cdf& cdf, double p, double lo, double hi) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("a quantile needs p in (0, 1)");
  for (int k = 0; k < 2000 && cdf(hi) < p; ++k) lo = hi, hi *= 2;
  for (int k = 0; k < 400 && hi - lo > 1e-14 * std::max(1.0, std::fabs(hi)); ++k) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_fraction(a, b, x) / a;
  return 1 - front * beta_fraction(b, a, 1 - x) / b;
}

double incomplete_gamma(double a, double x) {
  if (x <= 0) return 0;
  const double log_front = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1) {  // the series
    double ap = a, sum = 1 / a, del = sum;
    for (int n = 0; n < 10000 && std::fabs(del) > std::fabs(sum) * kEps; ++n) {
      ap += 1;
      del *= x / ap;
      sum += del;
    }
    return sum * std::exp(log_front);
  }
  // The continued fraction of the upper part, modified Lentz.
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i <= 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < kEps) break;
  }
  return 1 - std::exp(log_front) * h;
}

double student_t_cdf(double t, double dof) {
  const double tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0 ? 1 - tail : tail;
}

double chi_square_cdf(double x, double dof) { return x <= 0 ? 0 : incomplete_gamma(0.5 * dof, 0.5 * x); }

double f_cdf(double x, double dof1, double dof2) {
  if (x <= 0) return 0;
  if (std::isinf(x)) return 1;
  return incomplete_beta(0.5 * dof1, 0.5 * dof2, dof1 * x / (dof1 * x + dof2));
}

double student_t_quantile(double p, double dof) {
  if (p == 0.5) return 0;
  if (p < 0.5) return -student_t_quantile(1 - p, dof);
  return invert([dof](double t) { return student_t_cdf(t, dof); }, p, 0, 1);
}

double chi_square_quantile(double p, double dof) {
  return invert([dof](double x) { return chi_square_cdf(x, dof); }, p, 0, std::max(1.0, dof));
}

double f_quantile(double p, double dof1, double dof2) {
  return invert([=](double x) { return f_cdf(x, dof1, dof2); }, p, 0, 1);
}

}  // namespace knuckle::stats
