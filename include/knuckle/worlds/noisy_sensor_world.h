// A world read through the finger's sensors (plant.sensors, plant.sensor_noise_deg,
// plant.pressure_sensor_noise_psi): noisy joint encoders, the sealed knuckles' pressures, or both.
#pragma once

#include <cstdint>

#include "knuckle/io/rng.h"
#include "knuckle/worlds/world.h"

namespace knuckle {

// Every reading is drawn from its own seeded stream; the truth rides along. Per joint:
//   angles     the encoder: θ + σ_θ ε (the inner world's angle exactly at σ_θ = 0, nothing drawn);
//   pressures  no encoder: the sealed knuckle's pressure reading P̃ + σ_P ε turned into the angle it
//              implies, θ0 + (reading − P) / c (P the control pressure, c psi per rad, θ0 the
//              calibrated neutral pose);
//   both       the two readings fused by their inverse variances (the encoder's draw first).
// P̃ is the inner world's (Sensed::pressure_psi: MuJoCo's sealed knuckle) or, for a world without
// one, P + c (θ − θ0) at the true angle, floored at 0. Sensing::reading_sd_deg is the noise of the
// angle this gives.
class NoisySensorWorld final : public World {
 public:
  NoisySensorWorld(World& inner, const Sensing& sensing, uint64_t seed);
  // An encoder of noise σ_θ (deg) alone.
  NoisySensorWorld(World& inner, double angle_sd_deg, uint64_t seed)
      : NoisySensorWorld(inner, Sensing{angle_sd_deg}, seed) {}
  Sensed start() override { return read(inner_.start(), Joints::Zero(inner_.finger().knuckles())); }
  Sensed execute(const Controls& c) override { return read(inner_.execute(c), c.p_psi); }
  const FingerParams& finger() const override { return inner_.finger(); }
  const char* name() const override { return inner_.name(); }
  bool noisy() const override { return sensing_.reading_sd_deg() > 0; }

 private:
  Sensed read(Sensed s, const Joints& p_psi);
  World& inner_;
  Sensing sensing_;
  Rng rng_;
};

}  // namespace knuckle
