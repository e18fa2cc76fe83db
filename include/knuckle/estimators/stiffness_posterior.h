// A belief over each knuckle's stiffness: per joint, the posterior over its factor f
// (K = K0 f (1 + α P)) given every reading so far, on a grid of factors, with the angle offset b
// (what Eq. 1 leaves out: gravity) integrated out exactly for each grid point.
//
// Per joint j and reading k: y_k = Δθ_k = b + x_k / f + ε_k, x_k = r T / K(P) the ideal deflection
// (with the plant's terms, belief.model: plant, x_k / f is the joint's balance at factor f instead),
// ε_k ~ N(0, σ_y²) with σ_y the sensor's noise (floored at kFloorDeg: Eq. 1 is never exact), b a
// random walk (drift `drift_deg` a step, at most kMaxDriftDeg from make_estimator; prior N(0, (5°)²)). Given f this is linear and Gaussian, so
// each grid point carries a scalar Kalman filter on b and its predictive likelihood reweights the
// point: a Rao-Blackwellised grid filter, exact for the model up to the grid. The prior over f is the
// plant's: N(1, σ²), floored at 0.05, on 1 ± 5σ (401 points). σ = 0 leaves f = 1.
//
// The planner plans on the posterior mean (certainty equivalence: the error is a bias, not redrawn).
#pragma once

#include <array>
#include <vector>

#include "knuckle/estimators/estimator.h"

namespace knuckle {

class StiffnessPosterior final : public Estimator {
 public:
  static constexpr double kFloorDeg = 0.05;
  static constexpr int kGrid = 401;
  static constexpr double kMaxDriftDeg = 0.05;  // make_estimator caps planner.offset_drift_deg at this, deg
  static constexpr double kMaxDriftOnBalanceDeg = 0.01;  // … at this on the plant's balance (FingerParams::statics), deg
  StiffnessPosterior(const FingerParams& nominal, double prior_sigma, double sensor_noise_deg, double drift_deg = 0.2);
  void observe(const Joints& p_psi, double t_n, const Joints& theta_rad, bool first) override;
  Joints offset_rad() const override { return offset_; }
  const char* name() const override { return "posterior"; }
  Joints stiffness_factor() const override { return mean_; }
  // The posterior's standard deviation of each factor.
  Joints factor_sd() const override { return sd_; }
  bool root_in_model_frame() const override { return true; }
  // The mixture over the grid of θ0 + b + the factor's deflection at the last controls.
  bool angle_estimate(Joints& mean_rad, Joints& sd_rad) const override;

 private:
  void summarise();
  FingerParams f_;
  double var_y_, drift_var_;
  std::vector<double> grid_;                  // factor values
  std::array<std::vector<double>, kMaxKnuckles> logw_, m_, p_;  // per joint and grid point: log weight, b's mean, b's variance
  std::array<std::vector<double>, kMaxKnuckles> last_;  // per joint and grid point: the deflection at the last controls
  Joints offset_, mean_, sd_;
};

}  // namespace knuckle
