#include "knuckle/estimators/stiffness_posterior.h"

#include <algorithm>
#include <cmath>

#include "knuckle/model/equilibrium.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {
namespace {
constexpr double kDeg = M_PI / 180;
constexpr double kFactorFloor = 0.05;  // the plant's floor on a drawn factor (stiffness.h)
constexpr double kOffsetPriorDeg = 5;
}  // namespace

StiffnessPosterior::StiffnessPosterior(const FingerParams& nominal, double prior_sigma, double sensor_noise_deg,
                                       double drift_deg)
    : Estimator(nominal.knuckles()),
      f_(nominal),
      offset_(Joints::Zero(nominal.knuckles())),
      mean_(Joints::Ones(nominal.knuckles())),
      sd_(Joints::Zero(nominal.knuckles())) {
  const double sy = std::max(sensor_noise_deg, kFloorDeg) * kDeg;
  var_y_ = sy * sy;
  drift_var_ = drift_deg * kDeg * drift_deg * kDeg;
  if (prior_sigma > 0) {
    const double lo = std::max(kFactorFloor, 1 - 5 * prior_sigma), hi = 1 + 5 * prior_sigma;
    for (int i = 0; i < kGrid; ++i) grid_.push_back(lo + (hi - lo) * i / (kGrid - 1));
  } else {
    grid_.push_back(1.0);
  }
  for (int j = 0; j < knuckles(); ++j) {
    logw_[j].resize(grid_.size());
    for (size_t i = 0; i < grid_.size(); ++i) {
      const double z = prior_sigma > 0 ? (grid_[i] - 1) / prior_sigma : 0;
      logw_[j][i] = -0.5 * z * z;
    }
    m_[j].assign(grid_.size(), 0.0);
    last_[j].assign(grid_.size(), 0.0);
    p_[j].assign(grid_.size(), kOffsetPriorDeg * kDeg * kOffsetPriorDeg * kDeg);
  }
  summarise();
}

void StiffnessPosterior::observe(const Joints& p, double t, const Joints& theta, bool first) {
  const Joints x = deflection(ideal_stiffness(f_, p), f_.moment_arm_mm, t);
  const Joints y = theta - f_.neutral_rad;
  // With the plant's terms (belief.model: plant) a factor's deflection is its joint's balance, the
  // weight's torque taken at the pose read; under Eq. 1 it is x / f.
  const bool statics = f_.statics.any();
  const Joints load = statics ? gravity_torque_nmm(f_, theta) : Joints::Zero(knuckles());
  for (int j = 0; j < knuckles(); ++j)
    for (size_t i = 0; i < grid_.size(); ++i) {
      double& m = m_[j][i];
      double& v = p_[j][i];
      if (!first) v += drift_var_;  // b drifts between steps
      const double predicted = statics ? joint_equilibrium_rad(f_, j, p[j], t, load[j], grid_[i]) : x[j] / grid_[i];
      last_[j][i] = predicted;
      const double s = v + var_y_, r = y[j] - m - predicted;
      logw_[j][i] += -0.5 * (r * r / s + std::log(s));
      const double gain = v / s;  // the Kalman update of b given this f
      m += gain * r;
      v *= 1 - gain;
    }
  summarise();
}

bool StiffnessPosterior::angle_estimate(Joints& mean_rad, Joints& sd_rad) const {
  mean_rad = Joints::Zero(knuckles());
  sd_rad = Joints::Zero(knuckles());
  for (int j = 0; j < knuckles(); ++j) {
    // Given grid point i the angle is Gaussian, mean θ0 + m_i + deflection_i, variance p_i (b's).
    double w = 0, m1 = 0, m2 = 0;
    for (size_t i = 0; i < grid_.size(); ++i) {
      const double wi = std::exp(logw_[j][i]), mi = m_[j][i] + last_[j][i];
      w += wi, m1 += wi * mi, m2 += wi * (p_[j][i] + mi * mi);
    }
    m1 /= w;
    mean_rad[j] = f_.neutral_rad[j] + m1;
    sd_rad[j] = std::sqrt(std::max(0.0, m2 / w - m1 * m1));
  }
  return true;
}

void StiffnessPosterior::summarise() {
  for (int j = 0; j < knuckles(); ++j) {
    const double top = *std::max_element(logw_[j].begin(), logw_[j].end());
    double w = 0, fm = 0, f2 = 0, bm = 0;
    for (size_t i = 0; i < grid_.size(); ++i) {
      logw_[j][i] -= top;  // keeps the weights finite however many readings
      const double wi = std::exp(logw_[j][i]);
      w += wi, fm += wi * grid_[i], f2 += wi * grid_[i] * grid_[i], bm += wi * m_[j][i];
    }
    mean_[j] = fm / w;
    sd_[j] = std::sqrt(std::max(0.0, f2 / w - mean_[j] * mean_[j]));
    offset_[j] = bm / w;
  }
}

}  // namespace knuckle
