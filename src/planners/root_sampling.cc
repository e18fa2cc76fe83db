#include "knuckle/planners/root_sampling.h"

#include <algorithm>

namespace knuckle {

ParticleProblem::ParticleProblem(const FingerProblem& mean, const FingerState& root, int n, Rng& rng)
    : mean_(mean), root_(root) {
  const int count = std::clamp(n, 1, kMaxParticles);
  particles_.reserve(static_cast<size_t>(count));
  shift_.reserve(static_cast<size_t>(count));
  const Joints sd = mean.stiffness_sd();
  for (int k = 0; k < count; ++k) {
    Joints f(mean.knuckles());
    for (int j = 0; j < mean.knuckles(); ++j) f[j] = std::max(0.05, 1.0 + sd[j] * rng.normal());
    // Eq. 1 at the root's controls in this stiffness (the deflection r T / (K f) is the mean's / f),
    // against what the root shows.
    const Joints shift = root.dtheta - mean.ideal_dtheta(root.p, root.t).cwiseQuotient(f);
    particles_.push_back(mean.with_stiffness_factor(f, shift));
    shift_.push_back(shift);
  }
}

}  // namespace knuckle
