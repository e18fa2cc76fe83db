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
  void observe(const Eigen::Vector3d& p_psi, double t_n, const Eigen::Vector3d& theta_rad, bool first) override;
  Eigen::Vector3d offset_rad() const override { return offset_; }
  const char* name() const override { return "fit"; }
  Eigen::Vector3d stiffness_factor() const override { return factor_; }

 private:
  FingerParams f_;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero(), factor_ = Eigen::Vector3d::Ones();
  // Discounted sums of 1, x, x², y, x y per joint (y = Δθ observed).
  Eigen::Vector3d s11_ = Eigen::Vector3d::Zero(), s1x_ = Eigen::Vector3d::Zero(), sxx_ = Eigen::Vector3d::Zero(),
                  s1y_ = Eigen::Vector3d::Zero(), sxy_ = Eigen::Vector3d::Zero();
};

}  // namespace knuckle
