// How the planner's belief follows what the world shows (docs/DESIGN.md §6): an estimator sees
// every settled observation (the controls applied and the joint angles) and keeps an estimate of
// what Eq. 1 leaves out. Each estimator is a file of its own under estimators/, tested on its own.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "knuckle/scenario/belief.h"

namespace knuckle {

class Estimator {
 public:
  virtual ~Estimator() = default;
  // One settled observation: controls (psi, N) and joint angles (rad); `first` marks the start pose.
  virtual void observe(const Eigen::Vector3d& p_psi, double t_n, const Eigen::Vector3d& theta_rad, bool first) = 0;
  // The per-joint angle offset, observed − Eq. 1 (gravity above all), rad.
  virtual Eigen::Vector3d offset_rad() const = 0;
  // Each knuckle's stiffness as a factor of the nominal K(P).
  virtual Eigen::Vector3d stiffness_factor() const = 0;
  // How uncertain each knuckle's stiffness factor still is (the belief's standard deviation); 0 for
  // an estimator that keeps no belief over it (the fit's point estimate, the offset filter).
  virtual Eigen::Vector3d factor_sd() const { return Eigen::Vector3d::Zero(); }
  // Where the planner's root stands (run_loop, run_grasp; why: docs/DESIGN.md §6). True: in the
  // corrected model's frame, its deflection the reading less θ0 + b, like every state the model
  // predicts after it (the posterior). False: its deflection is the world's, b included, so the
  // root's first step sees a jump of −b (the offset filter and the fit, measured to need it).
  virtual bool root_in_model_frame() const { return false; }
  // False if the estimate is always the nominal model (then the planner may keep its tree).
  virtual bool corrects() const { return true; }

  // The nominal belief corrected by the estimate: θ_model = θ0 + b + r T / (K0 f (1 + α P)), and
  // the factors' uncertainty (Belief::stiffness_sd).
  Belief corrected(const Belief& nominal) const;
};

// No estimate: the nominal model as it is (offset 0, factor 1).
class NominalModel final : public Estimator {
 public:
  void observe(const Eigen::Vector3d&, double, const Eigen::Vector3d&, bool) override {}
  Eigen::Vector3d offset_rad() const override { return Eigen::Vector3d::Zero(); }
  Eigen::Vector3d stiffness_factor() const override { return Eigen::Vector3d::Ones(); }
  bool corrects() const override { return false; }
};

// The estimator the planner settings ask for: planner.stiffness_posterior → StiffnessPosterior
// (prior σ `prior_sigma`, the sensor's `sensor_noise_deg`), else planner.adapt_stiffness →
// StiffnessFit, else planner.offset_drift_deg > 0 → OffsetFilter, else NominalModel. `nominal` is
// the finger the estimate is relative to; `sigma` the measurement noise the filter assumes
// (fraction of K).
std::unique_ptr<Estimator> make_estimator(const PlannerParams& p, const FingerParams& nominal, double sigma,
                                          double prior_sigma = 0, double sensor_noise_deg = 0);

// The planner settings a closed loop's estimator is made from, for a world whose stiffness error is
// `noise` with σ `world_sigma`, planned on a belief of σ `belief_sigma` (PlannerParams'
// offset_under_action_noise and posterior_under_episode_noise say why): per action, with a noisy
// belief, no offset is followed; per episode, with an error, the estimator is the stiffness posterior.
// The episode and the Eq. 1 world's loop both use it; the gripper's fingers do not.
PlannerParams estimator_settings(const PlannerParams& p, PlantNoise noise, double belief_sigma, double world_sigma);

}  // namespace knuckle
