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
  explicit Estimator(int knuckles) : n_(knuckles) {}
  virtual ~Estimator() = default;
  int knuckles() const { return n_; }
  // One settled observation: controls (psi, N) and joint angles (rad); `first` marks the start pose.
  virtual void observe(const Joints& p_psi, double t_n, const Joints& theta_rad, bool first) = 0;
  // The per-joint angle offset, observed − Eq. 1 (gravity above all), rad.
  virtual Joints offset_rad() const = 0;
  // Each knuckle's stiffness as a factor of the nominal K(P).
  virtual Joints stiffness_factor() const = 0;
  // How uncertain each knuckle's stiffness factor still is (the belief's standard deviation); 0 for
  // an estimator that keeps no belief over it (the fit's point estimate, the offset filter).
  virtual Joints factor_sd() const { return Joints::Zero(n_); }
  // The belief's estimate of the true joint angles at the controls of the last observation (rad),
  // and each one's standard deviation: every reading so far through the model, not the last one
  // alone. False for an estimator that keeps no such belief (then the reading is the estimate).
  virtual bool angle_estimate(Joints& /*mean_rad*/, Joints& /*sd_rad*/) const { return false; }
  // Where the planner's root stands (run_loop, run_grasp; why: docs/DESIGN.md §6). True: in the
  // corrected model's frame, its deflection the reading less θ0 + b, like every state the model
  // predicts after it (the posterior). False: its deflection is the world's, b included, so the
  // root's first step sees a jump of −b (the offset filter and the fit, measured to need it).
  virtual bool root_in_model_frame() const { return false; }
  // False if the estimate is always the nominal model (then the planner may keep its tree).
  virtual bool corrects() const { return true; }
  // The belief.estimator value that builds this estimator: "none", "offset", "fit", "posterior".
  virtual const char* name() const = 0;

  // The nominal belief corrected by the estimate: θ_model = θ0 + b + r T / (K0 f (1 + α P)), and
  // the factors' uncertainty (Belief::stiffness_sd).
  Belief corrected(const Belief& nominal) const;

 private:
  int n_;
};

// No estimate: the nominal model as it is (offset 0, factor 1).
class NominalModel final : public Estimator {
 public:
  explicit NominalModel(int knuckles) : Estimator(knuckles) {}
  void observe(const Joints&, double, const Joints&, bool) override {}
  Joints offset_rad() const override { return Joints::Zero(knuckles()); }
  Joints stiffness_factor() const override { return Joints::Ones(knuckles()); }
  bool corrects() const override { return false; }
  const char* name() const override { return "none"; }
};

// The estimator `kind` names (not EstimatorKind::automatic: resolve_estimator first):
// none → NominalModel, offset → OffsetFilter (drift `offset_drift_deg` a step, measurement noise
// `sigma`, a fraction of K), fit → StiffnessFit, posterior → StiffnessPosterior (prior σ
// `prior_sigma`, the sensor's `sensor_noise_deg`, drift min(offset_drift_deg, kMaxDriftDeg), or
// kMaxDriftOnBalanceDeg where `nominal` holds the plant's terms).
// `nominal` is the finger the estimate is relative to. Throws std::invalid_argument for automatic.
std::unique_ptr<Estimator> make_estimator(EstimatorKind kind, double offset_drift_deg, const FingerParams& nominal,
                                          double sigma, double prior_sigma = 0, double sensor_noise_deg = 0);

// The closed loop an estimator serves: an episode in MuJoCo, the quasi-static world of `knuckle
// plan`, or one finger of the gripper.
enum class EstimatorLoop { episode, quasi_static, gripper_finger };

// The estimator belief.estimator asks for in `loop`; `automatic` is chosen from the world's error (σ
// `world_sigma`, drawn as `noise`) and the belief's σ (`belief_sigma`), in this order:
//   a gripper finger                                   → offset
//   the quasi-static world, per-action noise            → none
//   per-episode error with world_sigma > 0              → posterior
//   per-action noise with belief_sigma > 0              → none
//   otherwise (per action with belief_sigma 0,
//              per episode with world_sigma 0)          → offset
// Any other value is returned as it is (docs/planner.md, "Which estimator").
EstimatorKind resolve_estimator(EstimatorKind asked, EstimatorLoop loop, PlantNoise noise, double belief_sigma,
                                double world_sigma);

// The estimator of a closed loop (`loop`), as `asked` (belief.estimator, resolved here): relative to
// the world's finger `truth` (its sigma is the world's error, drawn as `noise`), for a planner whose
// belief has σ `belief_sigma`. What `knuckle plan`, `knuckle episode` and the Python agent use.
std::unique_ptr<Estimator> loop_estimator(EstimatorKind asked, EstimatorLoop loop, PlantNoise noise,
                                          const FingerParams& truth, double belief_sigma, double offset_drift_deg,
                                          double sensor_noise_deg);

}  // namespace knuckle
