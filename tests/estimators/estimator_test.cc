// Which estimator a run gets (estimator.h make_estimator, resolve_estimator): belief.estimator names
// it; `auto` lets the world's kind of error pick it.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/estimators/offset_filter.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/estimators/stiffness_posterior.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// Each belief.estimator value builds the estimator it names.
TEST(Estimators, EachValueBuildsTheEstimatorItNames) {
  const Scenario s = shipped("pinch.yaml");
  for (const EstimatorKind k : {EstimatorKind::none, EstimatorKind::offset, EstimatorKind::fit, EstimatorKind::posterior}) {
    const auto e = make_estimator(k, s.planner.offset_drift_deg, s.finger, 0.1, 0.1);
    EXPECT_STREQ(e->name(), to_string(k));
    EXPECT_EQ(e->corrects(), k != EstimatorKind::none) << to_string(k);
  }
  EXPECT_NE(dynamic_cast<NominalModel*>(make_estimator(EstimatorKind::none, 0.2, s.finger, 0).get()), nullptr);
  EXPECT_NE(dynamic_cast<OffsetFilter*>(make_estimator(EstimatorKind::offset, 0.2, s.finger, 0).get()), nullptr);
  EXPECT_NE(dynamic_cast<StiffnessFit*>(make_estimator(EstimatorKind::fit, 0.2, s.finger, 0).get()), nullptr);
  EXPECT_NE(dynamic_cast<StiffnessPosterior*>(make_estimator(EstimatorKind::posterior, 0.2, s.finger, 0, 0.1).get()), nullptr);
  EXPECT_THROW(make_estimator(EstimatorKind::automatic, 0.2, s.finger, 0), std::invalid_argument);
  // An explicit value is what every loop builds, whatever the world's error.
  for (const EstimatorKind k : {EstimatorKind::none, EstimatorKind::offset, EstimatorKind::fit, EstimatorKind::posterior})
    for (const EstimatorLoop loop : {EstimatorLoop::episode, EstimatorLoop::quasi_static, EstimatorLoop::gripper_finger})
      for (const PlantNoise noise : {PlantNoise::per_action, PlantNoise::per_episode})
        EXPECT_EQ(resolve_estimator(k, loop, noise, 0.1, 0.1), k);
}


}  // namespace
