// A per-joint angle offset b, observed − Eq. 1 at the current controls, followed by a scalar
// Kalman filter: b is a random walk (process noise: drift_deg per step) measured with the model's
// own noise, R = (σ x_j)² for the ideal deflection x_j (Δθ = x / (1 + σ ε) ≈ x (1 − σ ε)). At σ = 0
// it follows the residual at once, which is what absorbs gravity; under noise it averages.
#pragma once

#include "knuckle/estimators/estimator.h"

namespace knuckle {

class OffsetFilter final : public Estimator {
 public:
  OffsetFilter(const FingerParams& nominal, double drift_deg, double sigma);
  void observe(const Joints& p_psi, double t_n, const Joints& theta_rad, bool first) override;
  Joints offset_rad() const override { return offset_; }
  const char* name() const override { return "offset"; }
  Joints stiffness_factor() const override { return Joints::Ones(knuckles()); }
  const Joints& variance() const { return var_; }  // of the offset, rad²

 private:
  FingerParams f_;
  double q_, sigma_;
  Joints offset_, var_;
};

}  // namespace knuckle
