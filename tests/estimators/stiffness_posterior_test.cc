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

}  // namespace
