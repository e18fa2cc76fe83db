// The stiffness posterior (stiffness_posterior.h) on its own: fed readings of a drawn stiffness
// through a noisy sensor, it must find it.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/estimator_fixture.h"
#include "fixture.h"
#include "knuckle/estimators/stiffness_posterior.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// The stiffness posterior: fed readings of a drawn stiffness through a noisy sensor, its mean
// converges to the drawn stiffness after a few tensioned steps and its spread shrinks from the
// prior's σ.
TEST(StiffnessPosterior, ItConvergesToADrawnStiffnessAndItsVarianceShrinks) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d factor(0.88, 1.12, 1.05), offset(0.008, -0.005, 0.003);  // rad: 0.46°, −0.29°, 0.17°
  const double sensor_deg = 0.2, prior = 0.10;
  StiffnessPosterior est(f, prior, sensor_deg, 0.0);  // a fixed offset here (no drift)
  Rng rng(5);
  auto read = [&](const Joints& p, double t) {
    Joints th = truth(f, p, t, factor, offset, 0, rng);
    for (int j = 0; j < 3; ++j) th[j] += sensor_deg * M_PI / 180 * rng.normal();
    return th;
  };
  est.observe(Eigen::Vector3d::Zero(), 0, read(Eigen::Vector3d::Zero(), 0), true);
  // At T = 0 nothing is learnt of the stiffness (Δθ = 0 whatever K): the prior stands.
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(est.factor_sd()[j], prior, 0.01) << j;
  const Joints p = Eigen::Vector3d(0, 1.25, 2.25);
  Joints sd_after2;
  for (int t = 5, n = 1; t <= 60; t += 5, ++n) {
    est.observe(p, t, read(p, t), false);
    if (n == 2) sd_after2 = est.factor_sd();
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT(sd_after2[j], 0.75 * prior) << j;  // two small steps (5, 10 N) already tell
    EXPECT_LT(est.factor_sd()[j], sd_after2[j]) << j;
    EXPECT_LT(est.factor_sd()[j], 0.02) << j;
    EXPECT_NEAR(est.stiffness_factor()[j], factor[j], std::max(0.02, 3 * est.factor_sd()[j])) << j;
    EXPECT_NEAR(est.offset_rad()[j], offset[j], 0.3 * M_PI / 180) << j;
  }
  // σ = 0: no belief to move, the factor stays 1 and the offset is still followed.
  StiffnessPosterior none(f, 0.0, sensor_deg);
  none.observe(Eigen::Vector3d::Zero(), 0, read(Eigen::Vector3d::Zero(), 0), true);
  EXPECT_EQ(none.stiffness_factor(), Eigen::Vector3d::Ones());
  EXPECT_NEAR(none.offset_rad()[0], offset[0], 0.5 * M_PI / 180);
}

// Its estimate of the angles at the last controls (what the loop judges the goal on under a noisy
// sensor): every reading through the model, so far closer to the truth than one reading of a 1°
// encoder, and its standard deviation says how close (the drift keeps it from falling to 0).
TEST(StiffnessPosterior, ItsAngleEstimateIsCloserThanAReadingAndItsDeviationSaysHowClose) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d factor(1.09, 0.93, 1.11), offset(0.004, -0.006, 0.002);  // rad
  const double sensor_deg = 1.0, prior = 0.10;
  StiffnessPosterior est(f, prior, sensor_deg, StiffnessPosterior::kMaxDriftDeg);
  Rng rng(8);
  Joints mean, sd;
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, factor, offset, 0, rng), true);
  ASSERT_TRUE(est.angle_estimate(mean, sd));
  // One reading: the estimate is that reading, as uncertain as the sensor.
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(sd[j], sensor_deg * M_PI / 180, 0.05 * M_PI / 180) << j;
  const Joints p = Eigen::Vector3d(0, 1.25, 2.25);
  double se_estimate = 0, se_reading = 0, worst_z = 0;
  int judged = 0;
  for (int t = 2; t <= 60; t += 2) {
    const Joints exact = truth(f, p, t, factor, offset, 0, rng);
    Joints reading = exact;
    for (int j = 0; j < 3; ++j) reading[j] += sensor_deg * M_PI / 180 * rng.normal();
    est.observe(p, t, reading, false);
    ASSERT_TRUE(est.angle_estimate(mean, sd));
    if (t < 30) continue;  // judged once the stiffness is learnt
    for (int j = 0; j < 3; ++j, ++judged) {
      se_estimate += (mean[j] - exact[j]) * (mean[j] - exact[j]);
      se_reading += (reading[j] - exact[j]) * (reading[j] - exact[j]);
      worst_z = std::max(worst_z, std::fabs(mean[j] - exact[j]) / sd[j]);
      EXPECT_LT(sd[j], 0.6 * sensor_deg * M_PI / 180) << j << " at T " << t;
    }
  }
  const double rms_estimate = std::sqrt(se_estimate / judged), rms_reading = std::sqrt(se_reading / judged);
  EXPECT_LT(rms_estimate, 0.6 * rms_reading);
  EXPECT_GT(rms_reading, 0.7 * sensor_deg * M_PI / 180);  // the readings themselves stray as the sensor's noise says
  EXPECT_LT(worst_z, 3.5);
}

}  // namespace
