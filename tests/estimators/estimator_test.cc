// Which estimator a run gets (estimator.h make_estimator, resolve_estimator): belief.estimator names
// it; `auto` lets the world's kind of error pick it.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/estimators/offset_filter.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/estimators/stiffness_posterior.h"
#include "knuckle/scenario/belief.h"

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

// The posterior's offset drifts at most kMaxDriftDeg a step on Eq. 1 and kMaxDriftOnBalanceDeg on the
// plant's balance (a finger holding the plant's terms): fed the same readings, a posterior that
// make_estimator builds from the offset filter's 0.2° follows them as one built with that cap does.
TEST(Estimators, ThePosteriorsOffsetDriftsLessOnThePlantsBalance) {
  Scenario s = shipped("pinch.yaml");
  s.plant.sealed_psi_per_deg = 0.02;
  const FingerParams balance = nominal_belief(s).finger;
  ASSERT_TRUE(balance.statics.any());
  const FingerParams eq1 = shipped("pinch.yaml").finger;
  ASSERT_FALSE(eq1.statics.any());
  auto feed = [](Estimator& e) {
    const Joints p = Joints::Zero(3);
    for (int k = 0; k <= 20; ++k) {
      // A reading that walks away from the model: an offset for the filter to follow.
      const Joints th = Eigen::Vector3d(50, 0, 0) * M_PI / 180 + Joints::Constant(3, 0.002 * k);
      e.observe(p, 0.5 * k, th, k == 0);
    }
    return e.offset_rad();
  };
  auto built = [&](const FingerParams& f) {
    const auto e = make_estimator(EstimatorKind::posterior, 0.2, f, 0, 0.1, 0.5);
    return feed(*e);
  };
  auto capped = [&](const FingerParams& f, double drift_deg) {
    StiffnessPosterior e(f, 0.1, 0.5, drift_deg);
    return feed(e);
  };
  EXPECT_LT((built(balance) - capped(balance, StiffnessPosterior::kMaxDriftOnBalanceDeg)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT((built(balance) - capped(balance, StiffnessPosterior::kMaxDriftDeg)).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((built(eq1) - capped(eq1, StiffnessPosterior::kMaxDriftDeg)).cwiseAbs().maxCoeff(), 1e-15);
}


}  // namespace
