#include "knuckle/estimators/stiffness_fit.h"

#include <algorithm>

#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {

StiffnessFit::StiffnessFit(const FingerParams& nominal)
    : Estimator(nominal.knuckles()), f_(nominal) {
  const int n = nominal.knuckles();
  offset_ = s11_ = s1x_ = sxx_ = s1y_ = sxy_ = Joints::Zero(n);
  factor_ = Joints::Ones(n);
}

void StiffnessFit::observe(const Joints& p, double t, const Joints& theta, bool) {
  const Joints x = deflection(ideal_stiffness(f_, p), f_.moment_arm_mm, t);
  const Joints dth = theta - f_.neutral_rad;
  constexpr double forget = 0.95, prior = 0.01, tiny = 1e-9;
  for (int j = 0; j < knuckles(); ++j) {
    s11_[j] = forget * s11_[j] + 1;
    s1x_[j] = forget * s1x_[j] + x[j];
    sxx_[j] = forget * sxx_[j] + x[j] * x[j];
    s1y_[j] = forget * s1y_[j] + dth[j];
    sxy_[j] = forget * sxy_[j] + x[j] * dth[j];
    const double a11 = s11_[j] + tiny, a12 = s1x_[j], a22 = sxx_[j] + prior;
    const double r1 = s1y_[j], r2 = sxy_[j] + prior * 1.0;
    const double det = a11 * a22 - a12 * a12;
    const double b = (r1 * a22 - a12 * r2) / det, g = (a11 * r2 - a12 * r1) / det;
    factor_[j] = std::clamp(1.0 / std::max(g, 1e-3), 0.5, 2.0);
    offset_[j] = b;
  }
}

}  // namespace knuckle
