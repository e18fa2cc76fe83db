// Eq. 1 solved for K: per joint, a ridge least-squares fit of Δθ = b + x g (x = r T / K(P) the
// ideal deflection, g = 1/f the inverse stiffness factor) over the observed steps, with forgetting
// (0.95 per step: the offset drifts with the pose) and a prior g = 1 worth one observation at
// x = 0.1 rad, so that low-tension steps cannot make it wild. The factor is kept in [0.5, 2].
#pragma once

#include "knuckle/estimators/estimator.h"

namespace knuckle {

class StiffnessFit final : public Estimator {
 public:
  explicit StiffnessFit(const FingerParams& nominal);
  void observe(const Joints& p_psi, double t_n, const Joints& theta_rad, bool first) override;
  Joints offset_rad() const override { return offset_; }
  const char* name() const override { return "fit"; }
  Joints stiffness_factor() const override { return factor_; }

 private:
  FingerParams f_;
  Joints offset_, factor_;
  // Discounted sums of 1, x, x², y, x y per joint (y = Δθ observed).
  Joints s11_, s1x_, sxx_,
                  s1y_, sxy_;
};

}  // namespace knuckle
