// The offset filter (offset_filter.h) on its own: fed Eq. 1 observations of a finger whose offset
// is known, it must find it.
#include <gtest/gtest.h>

#include "estimators/estimator_fixture.h"
#include "fixture.h"
#include "knuckle/estimators/offset_filter.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

TEST(OffsetFilter, WithoutNoiseItFollowsTheResidualAtOnce) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Joints offset = Eigen::Vector3d(0.03, -0.01, 0.002);
  OffsetFilter est(f, 0.2, 0.0);
  Rng rng(1);
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, Eigen::Vector3d::Ones(), offset, 0, rng), true);
  EXPECT_LT((est.offset_rad() - offset).norm(), 1e-12);
  const Joints p = Eigen::Vector3d(1, 2, 3);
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
  const Joints var0 = est.variance();
  for (int k = 0; k < 400; ++k) est.observe(p, t, truth(f, p, t, Eigen::Vector3d::Ones(), offset, sigma, rng), false);
  // One observation's error is σ x ≈ 0.1 × 0.4 rad; 400 of them average to about a 20th of it.
  const Joints x = deflection(ideal_stiffness(f, p), f.moment_arm_mm, t);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(est.offset_rad()[j], offset[j] + 0.01 * x[j] /* E[1/(1+σε)] − 1 ≈ σ² */, 4 * sigma * x[j] / 20) << j;
    EXPECT_LT(est.variance()[j], var0[j] / 100) << j;
  }
}

}  // namespace
