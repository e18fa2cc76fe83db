// The MuJoCo plant as a World of the one loop (loop.h, docs/DESIGN.md §6): the episodes layer's,
// used by run_episode and by the Python environment (src/python/bindings.cc).
#pragma once

#include "knuckle/loop.h"
#include "knuckle/plant.h"

namespace knuckle {

// MuJoCo as the world of the loop (loop.h): an action settles in the plant; Eq. 2 charges the
// knuckles' map K(P), what the knuckle is calibrated to (the plant's own error stays unseen).
class MujocoWorld final : public World {
 public:
  MujocoWorld(Plant& plant, const FingerParams& calibrated);
  Sensed start() override;
  Sensed execute(const Controls& c) override;
  const FingerParams& finger() const override { return f_; }
  const char* name() const override { return "MuJoCo"; }
  const Observation& last() const { return last_; }

 private:
  Plant& plant_;
  const FingerParams& f_;
  Observation last_;
};

}  // namespace knuckle
