// Which estimator a run gets (estimator.h make_estimator, estimator_settings): the planner's
// settings and the world's kind of error pick it.
#include <gtest/gtest.h>

#include <string>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/estimators/offset_filter.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/estimators/stiffness_posterior.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

TEST(Estimators, ThePlannerSettingsPickTheEstimator) {
  Scenario s = shipped("pinch.yaml");
  EXPECT_NE(dynamic_cast<OffsetFilter*>(make_estimator(s.planner, s.finger, 0).get()), nullptr);
  s.planner.adapt_stiffness = true;
  EXPECT_NE(dynamic_cast<StiffnessFit*>(make_estimator(s.planner, s.finger, 0).get()), nullptr);
  s.planner.stiffness_posterior = true;  // before the fit
  EXPECT_NE(dynamic_cast<StiffnessPosterior*>(make_estimator(s.planner, s.finger, 0, 0.1).get()), nullptr);
  s.planner.stiffness_posterior = false;
  s.planner.adapt_stiffness = false;
  s.planner.offset_drift_deg = 0;
  EXPECT_NE(dynamic_cast<NominalModel*>(make_estimator(s.planner, s.finger, 0).get()), nullptr);
}

// What a closed loop's estimator is made from (estimator_settings): the world's kind of error picks
// it. Per action, with a noisy belief, no offset is followed (unless asked, or the posterior is);
// per episode, with an error, the posterior is the estimator (unless switched off, or the fit is
// asked for); at σ = 0 the settings are the scenario's.
TEST(Estimators, TheWorldsErrorPicksTheClosedLoopsEstimator) {
  const Scenario s = shipped("pinch.yaml");
  auto kind = [&](const PlannerParams& p, PlantNoise noise, double belief_sigma, double world_sigma) -> std::string {
    const auto e = make_estimator(estimator_settings(p, noise, belief_sigma, world_sigma), s.finger, belief_sigma,
                                  noise == PlantNoise::per_episode ? world_sigma : 0.0);
    if (dynamic_cast<StiffnessPosterior*>(e.get())) return "posterior";
    if (dynamic_cast<StiffnessFit*>(e.get())) return "fit";
    if (dynamic_cast<OffsetFilter*>(e.get())) return "offset";
    return dynamic_cast<NominalModel*>(e.get()) ? "nominal" : "?";
  };
  PlannerParams p = s.planner;
  EXPECT_EQ(kind(p, PlantNoise::per_action, 0, 0), "offset");
  EXPECT_EQ(kind(p, PlantNoise::per_episode, 0, 0), "offset");
  EXPECT_EQ(kind(p, PlantNoise::per_action, 0.1, 0.1), "nominal");
  EXPECT_EQ(kind(p, PlantNoise::per_episode, 0, 0.1), "posterior");
  p.offset_under_action_noise = true;
  EXPECT_EQ(kind(p, PlantNoise::per_action, 0.1, 0.1), "offset");
  p.posterior_under_episode_noise = false;
  EXPECT_EQ(kind(p, PlantNoise::per_episode, 0, 0.1), "offset");
  p.posterior_under_episode_noise = true;
  p.adapt_stiffness = true;
  EXPECT_EQ(kind(p, PlantNoise::per_episode, 0, 0.1), "fit");
  EXPECT_EQ(kind(p, PlantNoise::per_action, 0.1, 0.1), "fit");
}

}  // namespace
