// The estimators' tests share: what a finger of known truth shows.
#pragma once

#include <Eigen/Core>

#include "knuckle/io/rng.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle::test {

// The angles a finger shows whose stiffness is `factor` × nominal and whose pose is shifted by
// `offset` (what gravity does), with the stiffness redrawn by σ per observation.
inline Joints truth(const FingerParams& f, const Joints& p, double t, const Joints& factor,
                             const Joints& offset, double sigma, Rng& rng) {
  Joints k = ideal_stiffness(f, p).cwiseProduct(factor);
  for (int j = 0; j < 3; ++j) k[j] *= 1 + sigma * rng.normal();
  return f.neutral_rad + offset + deflection(k, f.moment_arm_mm, t);
}

}  // namespace knuckle::test
