// Eq. 1 as the world that executes the plan (what `knuckle plan` runs in), with its stiffness error
// per action or per episode.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "knuckle/io/rng.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/worlds/world.h"

namespace knuckle {

// Eq. 1 as the world. Per action (paper Fig. 4): the stiffness drawn afresh for every executed
// step. Per episode: each knuckle's error drawn once at construction (episode_stiffness_factors),
// the same for the whole run, and unknown to the planner (plant.noise, as in MuJoCo).
class QuasiStaticWorld final : public World {
 public:
  QuasiStaticWorld(const Belief& truth, uint64_t seed, PlantNoise noise = PlantNoise::per_action);
  Sensed start() override;
  Sensed execute(const Controls& c) override;
  const FingerParams& finger() const override { return calibrated_; }
  // "Eq. 1", or the plant's balance where the truth holds the plant's terms (belief.model: plant).
  const char* name() const override { return problem_.has_statics() ? "the quasi-static balance" : "Eq. 1"; }
  const Joints& stiffness_factors() const { return factors_; }  // per episode; else ones

 private:
  static Belief as_it_is(Belief truth, const Joints& factors);

  FingerParams calibrated_;
  PlantNoise noise_;
  Joints factors_;
  FingerProblem problem_;  // per action: the truth; per episode: the finger as it is, no noise
  Rng rng_;
  FingerState state_;
};

}  // namespace knuckle
