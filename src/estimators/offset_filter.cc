#include "knuckle/estimators/offset_filter.h"

#include <cmath>

#include "knuckle/model/equilibrium.h"

namespace knuckle {

OffsetFilter::OffsetFilter(const FingerParams& nominal, double drift_deg, double sigma)
    : Estimator(nominal.knuckles()),
      f_(nominal),
      q_(std::pow(drift_deg * M_PI / 180, 2)),
      sigma_(sigma),
      offset_(Joints::Zero(nominal.knuckles())),
      var_(Joints::Zero(nominal.knuckles())) {}

void OffsetFilter::observe(const Joints& p, double t, const Joints& theta, bool first) {
  const Joints x = model_deflection(f_, p, t);  // Eq. 1, or the balance with the plant's terms the belief holds
  const Joints dth = theta - f_.neutral_rad;
  for (int j = 0; j < knuckles(); ++j) {
    const double residual = dth[j] - x[j];
    const double r = std::pow(sigma_ * x[j], 2);
    var_[j] = first ? 0.0 : var_[j] + q_;
    const double gain = first || var_[j] + r == 0 ? 1.0 : var_[j] / (var_[j] + r);
    offset_[j] += gain * (residual - offset_[j]);
    var_[j] = first ? r : (1 - gain) * var_[j];
  }
}

}  // namespace knuckle
