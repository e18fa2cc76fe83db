// The stiffness fit (stiffness_fit.h) on its own: fed Eq. 1 observations of a finger whose
// stiffness and offset are known, it must find both.
#include <gtest/gtest.h>

#include "estimators/estimator_fixture.h"
#include "fixture.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

TEST(StiffnessFit, ItConvergesToADrawnStiffnessAfterAFewTensionedSteps) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d factor(1.12, 0.91, 1.05), offset(0.01, 0.0, -0.005);
  StiffnessFit est(f);
  Rng rng(3);
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, factor, offset, 0, rng), true);
  // A pinch-like path: pressures first, then the tension in steps of 5 N.
  const Joints p = Eigen::Vector3d(0, 1.25, 2.25);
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

}  // namespace
