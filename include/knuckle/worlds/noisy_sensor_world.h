// A world read through a noisy joint-angle sensor (plant.sensor_noise_deg).
#pragma once

#include <cstdint>

#include "knuckle/io/rng.h"
#include "knuckle/worlds/world.h"

namespace knuckle {

// A world read through a noisy joint-angle sensor (plant.sensor_noise_deg): every reading is the
// inner world's angle plus N(0, σ²) per joint, from its own seeded stream; the truth rides along.
// At σ = 0 it is the inner world exactly (nothing drawn), so every run goes through one.
class NoisySensorWorld final : public World {
 public:
  NoisySensorWorld(World& inner, double sigma_deg, uint64_t seed);
  Sensed start() override { return read(inner_.start()); }
  Sensed execute(const Controls& c) override { return read(inner_.execute(c)); }
  const FingerParams& finger() const override { return inner_.finger(); }
  const char* name() const override { return inner_.name(); }
  bool noisy() const override { return sigma_rad_ > 0; }

 private:
  Sensed read(Sensed s);
  World& inner_;
  double sigma_rad_;
  Rng rng_;
};

}  // namespace knuckle
