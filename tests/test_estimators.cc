// The estimators on their own (estimator.h): fed Eq. 1 observations of a finger whose truth is
// known, they must find it.
#include <cmath>

#include "fixture.h"
#include "knuckle/estimator.h"
#include "knuckle/estimators/offset_filter.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/quasi_static.h"
#include "knuckle/rng.h"
#include "knuckle/stiffness.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// The angles a finger shows whose stiffness is `factor` × nominal and whose pose is shifted by
// `offset` (what gravity does), with the stiffness redrawn by σ per observation.
Eigen::Vector3d truth(const FingerParams& f, const Eigen::Vector3d& p, double t, const Eigen::Vector3d& factor,
                      const Eigen::Vector3d& offset, double sigma, Rng& rng) {
  Eigen::Vector3d k = ideal_stiffness(f, p).cwiseProduct(factor);
  for (int j = 0; j < 3; ++j) k[j] *= 1 + sigma * rng.normal();
  return f.neutral_rad + offset + deflection(k, f.moment_arm_mm, t);
}

TEST(OffsetFilter, WithoutNoiseItFollowsTheResidualAtOnce) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d offset(0.03, -0.01, 0.002);
  OffsetFilter est(f, 0.2, 0.0);
  Rng rng(1);
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, Eigen::Vector3d::Ones(), offset, 0, rng), true);
  EXPECT_LT((est.offset_rad() - offset).norm(), 1e-12);
  const Eigen::Vector3d p(1, 2, 3);
  est.observe(p, 40, truth(f, p, 40, Eigen::Vector3d::Ones(), offset, 0, rng), false);
  EXPECT_LT((est.offset_rad() - offset).norm(), 1e-12);
  EXPECT_EQ(est.stiffness_factor(), Eigen::Vector3d::Ones());
}

TEST(OffsetFilter, UnderNoiseItAveragesAndItsVarianceShrinks) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d offset(0.02, 0.01, -0.01), p(1, 1, 1);
  const double sigma = 0.1, t = 50;
  OffsetFilter est(f, 0.0, sigma);  // no drift: the offset is a constant, so the filter averages
  Rng rng(7);
  est.observe(p, t, truth(f, p, t, Eigen::Vector3d::Ones(), offset, sigma, rng), true);
  const Eigen::Vector3d var0 = est.variance();
  for (int k = 0; k < 400; ++k) est.observe(p, t, truth(f, p, t, Eigen::Vector3d::Ones(), offset, sigma, rng), false);
  // One observation's error is σ x ≈ 0.1 × 0.4 rad; 400 of them average to about a 20th of it.
  const Eigen::Vector3d x = deflection(ideal_stiffness(f, p), f.moment_arm_mm, t);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(est.offset_rad()[j], offset[j] + 0.01 * x[j] /* E[1/(1+σε)] − 1 ≈ σ² */, 4 * sigma * x[j] / 20) << j;
    EXPECT_LT(est.variance()[j], var0[j] / 100) << j;
  }
}

TEST(StiffnessFit, ItConvergesToADrawnStiffnessAfterAFewTensionedSteps) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d factor(1.12, 0.91, 1.05), offset(0.01, 0.0, -0.005);
  StiffnessFit est(f);
  Rng rng(3);
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, factor, offset, 0, rng), true);
  // A pinch-like path: pressures first, then the tension in steps of 5 N.
  const Eigen::Vector3d p(0, 1.25, 2.25);
  for (int t = 5; t <= 60; t += 5) est.observe(p, t, truth(f, p, t, factor, offset, 0, rng), false);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(est.stiffness_factor()[j], factor[j], 0.01 * factor[j]) << j;
    EXPECT_NEAR(est.offset_rad()[j], offset[j], 2e-3) << j;
  }
  // The corrected belief predicts what the finger shows.
  Belief b;
  b.finger = f;
  const Belief c = est.corrected(b);
  EXPECT_LT((joint_angles(c.finger, p, 60) - truth(f, p, 60, factor, offset, 0, rng)).cwiseAbs().maxCoeff(), 2e-3);
}

TEST(Estimators, ThePlannerSettingsPickTheEstimator) {
  Scenario s = shipped("pinch.yaml");
  EXPECT_NE(dynamic_cast<OffsetFilter*>(make_estimator(s.planner, s.finger, 0).get()), nullptr);
  s.planner.adapt_stiffness = true;
  EXPECT_NE(dynamic_cast<StiffnessFit*>(make_estimator(s.planner, s.finger, 0).get()), nullptr);
  s.planner.adapt_stiffness = false;
  s.planner.offset_drift_deg = 0;
  EXPECT_NE(dynamic_cast<NominalModel*>(make_estimator(s.planner, s.finger, 0).get()), nullptr);
}

}  // namespace
