#include "knuckle/worlds/quasi_static_world.h"

#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {

Belief QuasiStaticWorld::as_it_is(Belief truth, const Joints& factors) {
  truth.finger = with_stiffness_factors(truth.finger, factors);
  return truth;
}

QuasiStaticWorld::QuasiStaticWorld(const Belief& truth, uint64_t seed, PlantNoise noise)
    : calibrated_(truth.finger),
      noise_(noise),
      factors_(noise == PlantNoise::per_episode
                   ? episode_stiffness_factors(truth.finger.sigma, seed, truth.finger.knuckles())
                   : Joints::Ones(truth.finger.knuckles())),
      problem_(noise == PlantNoise::per_episode ? as_it_is(truth, factors_) : truth),
      rng_(seed) {}

Sensed QuasiStaticWorld::start() {
  state_ = problem_.start();
  return {problem_.angles_rad(state_), problem_.stiffness(state_)};
}

Sensed QuasiStaticWorld::execute(const Controls& c) {
  Joints k;
  if (noise_ == PlantNoise::per_episode) {  // the finger as it is, the same every step
    StepCost unused;
    state_ = problem_.step_ideal(state_, c.action, unused);
    return {problem_.angles_rad(state_), problem_.stiffness(state_)};
  }
  state_ = problem_.draw_step(state_, c.action, rng_, k);  // the executed step draws its own noise
  return {problem_.angles_rad(state_), k};
}

}  // namespace knuckle
