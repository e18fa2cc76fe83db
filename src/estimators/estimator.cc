#include "knuckle/estimators/estimator.h"

#include <algorithm>
#include <stdexcept>

#include "knuckle/estimators/offset_filter.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/estimators/stiffness_posterior.h"

namespace knuckle {

Belief Estimator::corrected(const Belief& nominal) const {
  Belief b = nominal;
  b.finger.neutral_rad += offset_rad();
  b.finger = scaled_stiffness(b.finger, stiffness_factor());
  b.stiffness_sd = factor_sd();
  return b;
}

std::unique_ptr<Estimator> make_estimator(EstimatorKind kind, double offset_drift_deg, const FingerParams& nominal,
                                          double sigma, double prior_sigma, double sensor_noise_deg) {
  switch (kind) {
    case EstimatorKind::none:
      return std::make_unique<NominalModel>(nominal.knuckles());
    case EstimatorKind::offset:
      return std::make_unique<OffsetFilter>(nominal, offset_drift_deg, sigma);
    case EstimatorKind::fit:
      return std::make_unique<StiffnessFit>(nominal);
    case EstimatorKind::posterior:
      // The posterior's offset drifts at most 0.05° a step: with the stiffness in its model, the
      // offset is only what is left (gravity's remainder); at the offset filter's 0.2° it absorbed
      // the stiffness instead (docs/uncertainty.md). On the plant's balance (nominal.statics) gravity
      // and the seal are in the model too, and it drifts at most 0.01° a step: a faster offset would
      // take up the factor's error as the tendon rises, and move the plan's pressures with it.
      return std::make_unique<StiffnessPosterior>(
          nominal, prior_sigma, sensor_noise_deg,
          std::min(offset_drift_deg, nominal.statics.any() ? StiffnessPosterior::kMaxDriftOnBalanceDeg
                                                           : StiffnessPosterior::kMaxDriftDeg));
    case EstimatorKind::automatic:
      break;
  }
  throw std::invalid_argument("make_estimator: belief.estimator 'auto' must be resolved first (resolve_estimator)");
}

EstimatorKind resolve_estimator(EstimatorKind asked, EstimatorLoop loop, PlantNoise noise, double belief_sigma,
                                double world_sigma) {
  if (asked != EstimatorKind::automatic) return asked;
  if (loop == EstimatorLoop::gripper_finger) return EstimatorKind::offset;
  if (loop == EstimatorLoop::quasi_static && noise == PlantNoise::per_action) return EstimatorKind::none;
  if (noise == PlantNoise::per_episode && world_sigma > 0) return EstimatorKind::posterior;
  if (noise == PlantNoise::per_action && belief_sigma > 0) return EstimatorKind::none;
  return EstimatorKind::offset;
}

std::unique_ptr<Estimator> loop_estimator(EstimatorKind asked, EstimatorLoop loop, PlantNoise noise,
                                          const FingerParams& truth, double belief_sigma, double offset_drift_deg,
                                          double sensor_noise_deg) {
  const EstimatorKind kind = resolve_estimator(asked, loop, noise, belief_sigma, truth.sigma);
  // Per episode the prior of a stiffness posterior is the world's σ, whatever the planner's belief
  // assumes for its transitions. Per action the world redraws the stiffness every step: a posterior
  // has no fixed factor to learn there, so its prior is σ = 0 (f stays 1; it follows the offset).
  return make_estimator(kind, offset_drift_deg, truth, belief_sigma, noise == PlantNoise::per_episode ? truth.sigma : 0.0,
                        sensor_noise_deg);
}

}  // namespace knuckle
