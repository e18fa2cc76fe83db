#include "knuckle/sim/mujoco_world.h"

#include "knuckle/model/stiffness.h"

namespace knuckle {

MujocoWorld::MujocoWorld(Plant& plant, const FingerParams& calibrated) : plant_(plant), f_(calibrated) {}

Sensed MujocoWorld::start() {
  last_ = plant_.observe();
  return {last_.theta_rad, ideal_stiffness(f_, Joints::Zero(f_.knuckles()))};
}

Sensed MujocoWorld::execute(const Controls& c) {
  last_ = plant_.execute(c.p_psi, c.t_n);
  return {last_.theta_rad, ideal_stiffness(f_, c.p_psi)};
}

}  // namespace knuckle
