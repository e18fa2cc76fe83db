// The MuJoCo plant as a World of the one loop (loop.h, docs/DESIGN.md §6), used by run_episode and
// by the Python environment. The other worlds are in worlds/; this one is here because it needs
// MuJoCo, which the core (everything below sim/) never links.
#pragma once

#include "knuckle/worlds/world.h"
#include "knuckle/sim/plant.h"

namespace knuckle {

// MuJoCo as the world of the loop (loop.h): an action settles in the plant; Eq. 2 charges the
// knuckles' map K(P) times the stiffness error the plant drew for the step (per action) or the run
// (per episode), as the quasi-static world charges its drawn K: the work the tendon did against the
// knuckles as they are (docs/deviations.md). The map's stiffening and sealing terms are not charged.
class MujocoWorld final : public World {
 public:
  MujocoWorld(Plant& plant, const FingerParams& calibrated);
  Sensed start() override;
  Sensed execute(const Controls& c) override;
  const FingerParams& finger() const override { return f_; }
  const char* name() const override { return "MuJoCo"; }
  const Observation& last() const { return last_; }

 private:
  Joints charged_stiffness(const Joints& p_psi) const;  // what Eq. 2 charges, N·mm/rad
  Plant& plant_;
  const FingerParams& f_;
  Observation last_;
};

}  // namespace knuckle
