#include "knuckle/worlds/noisy_sensor_world.h"

#include <cmath>

namespace knuckle {

NoisySensorWorld::NoisySensorWorld(World& inner, double sigma_deg, uint64_t seed)
    : inner_(inner), sigma_rad_(sigma_deg * M_PI / 180), rng_(seed) {}

Sensed NoisySensorWorld::read(Sensed s) {
  if (sigma_rad_ <= 0) return s;
  s.theta_true_rad = s.true_theta();
  for (int j = 0; j < s.theta_rad.size(); ++j) s.theta_rad[j] = s.theta_true_rad[j] + sigma_rad_ * rng_.normal();
  s.noisy = true;
  return s;
}

}  // namespace knuckle
