// The stiffness map (stiffness.h) against hand-computed values: linear in pressure, noise relative.
#include <gtest/gtest.h>

#include <cmath>

#include "knuckle/io/rng.h"
#include "knuckle/model/stiffness.h"
#include "model/model_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(Stiffness, IdealMapIsLinearInPressure) {
  const Joints k = ideal_stiffness(defaults(), Eigen::Vector3d(0, 2.5, 5));
  EXPECT_DOUBLE_EQ(k[0], 100.0);  // K0
  EXPECT_DOUBLE_EQ(k[1], 175.0);  // 100 (1 + 0.3 · 2.5)
  EXPECT_DOUBLE_EQ(k[2], 250.0);  // 100 (1 + 0.3 · 5)
}

TEST(Stiffness, NoiseIsRelativeGaussianWithSigma) {
  FingerParams f = defaults();
  f.sigma = 0.1;
  Rng rng(7);
  const int n = 200000;
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double k = noisy_stiffness(f, Eigen::Vector3d(0, 0, 5), rng)[2];
    sum += k;
    sq += k * k;
  }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 250.0, 0.3);      // 3 standard errors of 25/sqrt(n)
  EXPECT_NEAR(sd, 25.0, 0.25);        // σ × ideal
  f.sigma = 0;
  EXPECT_EQ(noisy_stiffness(f, Eigen::Vector3d(1, 2, 3), rng), ideal_stiffness(f, Eigen::Vector3d(1, 2, 3)));
}
