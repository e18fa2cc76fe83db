#include "knuckle/estimators/offset_filter.h"

#include <cmath>

#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {

OffsetFilter::OffsetFilter(const FingerParams& nominal, double drift_deg, double sigma)
    : f_(nominal), q_(std::pow(drift_deg * M_PI / 180, 2)), sigma_(sigma) {}

void OffsetFilter::observe(const Eigen::Vector3d& p, double t, const Eigen::Vector3d& theta, bool first) {
  const Eigen::Vector3d x = deflection(ideal_stiffness(f_, p), f_.moment_arm_mm, t);
  const Eigen::Vector3d dth = theta - f_.neutral_rad;
  for (int j = 0; j < 3; ++j) {
    const double residual = dth[j] - x[j];
    const double r = std::pow(sigma_ * x[j], 2);
    var_[j] = first ? 0.0 : var_[j] + q_;
    const double gain = first || var_[j] + r == 0 ? 1.0 : var_[j] / (var_[j] + r);
    offset_[j] += gain * (residual - offset_[j]);
    var_[j] = first ? r : (1 - gain) * var_[j];
  }
}

}  // namespace knuckle
