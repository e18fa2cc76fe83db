#include "knuckle/worlds/noisy_sensor_world.h"

#include <algorithm>
#include <cmath>

namespace knuckle {

NoisySensorWorld::NoisySensorWorld(World& inner, const Sensing& sensing, uint64_t seed)
    : inner_(inner), sensing_(sensing), rng_(seed) {}

Sensed NoisySensorWorld::read(Sensed s, const Joints& p_psi) {
  const double deg = M_PI / 180;
  const double angle_sd = sensing_.angle_sd_deg * deg;
  if (sensing_.sensors == PlantSensors::angles || sensing_.sealed_psi_per_deg <= 0) {
    if (angle_sd <= 0) return s;
    s.theta_true_rad = s.true_theta();
    for (int j = 0; j < s.theta_rad.size(); ++j) s.theta_rad[j] = s.theta_true_rad[j] + angle_sd * rng_.normal();
    s.noisy = true;
    return s;
  }
  const Joints truth = s.true_theta();
  const Joints& neutral = inner_.finger().neutral_rad;
  const double c = sensing_.sealed_psi_per_deg / deg;  // psi per rad
  const double via_pressure_sd = sensing_.pressure_sd_psi / c;  // rad
  const bool both = sensing_.sensors == PlantSensors::angles_and_pressures;
  Joints reading(truth.size());
  for (int j = 0; j < truth.size(); ++j) {
    const double encoder = both ? truth[j] + (angle_sd > 0 ? angle_sd * rng_.normal() : 0.0) : 0.0;
    const double pressure = s.pressure_psi.size() == truth.size()
                                ? s.pressure_psi[j]
                                : std::max(0.0, p_psi[j] + c * (truth[j] - neutral[j]));
    const double read_psi = pressure + (sensing_.pressure_sd_psi > 0 ? sensing_.pressure_sd_psi * rng_.normal() : 0.0);
    const double implied = neutral[j] + (read_psi - p_psi[j]) / c;
    if (!both) reading[j] = implied;
    else if (angle_sd == 0) reading[j] = encoder;
    else if (via_pressure_sd == 0) reading[j] = implied;
    else {
      const double wa = 1 / (angle_sd * angle_sd), wp = 1 / (via_pressure_sd * via_pressure_sd);
      reading[j] = (wa * encoder + wp * implied) / (wa + wp);
    }
  }
  s.theta_true_rad = truth;
  s.theta_rad = reading;
  s.noisy = true;
  return s;
}

}  // namespace knuckle
