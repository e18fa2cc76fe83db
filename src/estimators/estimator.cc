#include "knuckle/estimators/estimator.h"

#include <algorithm>

#include "knuckle/estimators/offset_filter.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/estimators/stiffness_posterior.h"

namespace knuckle {

Belief Estimator::corrected(const Belief& nominal) const {
  Belief b = nominal;
  b.finger.neutral_rad += offset_rad();
  b.finger.k0_nmm_per_rad = b.finger.k0_nmm_per_rad.cwiseProduct(stiffness_factor());
  b.stiffness_sd = factor_sd();
  return b;
}

std::unique_ptr<Estimator> make_estimator(const PlannerParams& p, const FingerParams& nominal, double sigma,
                                          double prior_sigma, double sensor_noise_deg) {
  // The posterior's offset drifts at most 0.05° a step: with the stiffness in its model, the offset
  // is only what is left (gravity's remainder). At the offset filter's 0.2° it absorbed the
  // stiffness instead, and one gravity-off pinch in ten at σ = 0.05 cycled P2 to the step cap.
  if (p.stiffness_posterior)
    return std::make_unique<StiffnessPosterior>(nominal, prior_sigma, sensor_noise_deg,
                                                std::min(p.offset_drift_deg, StiffnessPosterior::kMaxDriftDeg));
  if (p.adapt_stiffness) return std::make_unique<StiffnessFit>(nominal);
  if (p.offset_drift_deg > 0) return std::make_unique<OffsetFilter>(nominal, p.offset_drift_deg, sigma);
  return std::make_unique<NominalModel>();
}

PlannerParams estimator_settings(const PlannerParams& p, PlantNoise noise, double belief_sigma, double world_sigma) {
  PlannerParams e = p;
  if (noise == PlantNoise::per_action && belief_sigma > 0 && !p.offset_under_action_noise && !p.stiffness_posterior)
    e.offset_drift_deg = 0;  // → NominalModel (or the fit, if asked)
  if (noise == PlantNoise::per_episode && world_sigma > 0 && p.posterior_under_episode_noise && !p.adapt_stiffness)
    e.stiffness_posterior = true;
  return e;
}

}  // namespace knuckle
