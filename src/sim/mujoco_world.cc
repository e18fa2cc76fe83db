#include "knuckle/sim/mujoco_world.h"

#include "knuckle/model/stiffness.h"

namespace knuckle {

MujocoWorld::MujocoWorld(Plant& plant, const FingerParams& calibrated) : plant_(plant), f_(calibrated) {}

Sensed MujocoWorld::start() {
  last_ = plant_.observe();
  Sensed s{last_.theta_rad, charged_stiffness(Joints::Zero(f_.knuckles()))};
  s.pressure_psi = last_.knuckle_pressure_psi;
  return s;
}

Sensed MujocoWorld::execute(const Controls& c) {
  last_ = plant_.execute(c.p_psi, c.t_n);  // draws the step's stiffness error first (per action)
  Sensed s{last_.theta_rad, charged_stiffness(c.p_psi)};
  s.pressure_psi = last_.knuckle_pressure_psi;
  return s;
}

Joints MujocoWorld::charged_stiffness(const Joints& p_psi) const {
  return ideal_stiffness(f_, p_psi).cwiseProduct(plant_.stiffness_factor());
}

}  // namespace knuckle
