// What executes an action: the World interface, the controls it takes and what it shows.
// The loop (loop.h) runs in any world; the worlds are here and, for MuJoCo, in sim/mujoco_world.h.
#pragma once

#include <Eigen/Core>
#include <array>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

// One lattice point of the controls, as indices and in the paper's units.
struct Controls {
  JointIndices p_idx{};
  int t_idx = 0;
  Joints p_psi;
  double t_n = 0;
  int action = -1;  // the action that led here (−1: the start)
};

// What the world shows after the controls settle.
struct Sensed {
  Joints theta_rad;
  // The stiffness Eq. 2 charges this step with (N·mm/rad): the drawn K, the map's K(P) times the
  // world's stiffness error (the quasi-static world's draw; the MuJoCo plant's).
  Joints k_cost_nmm_per_rad;
  // With sensor noise, theta_rad is the reading and this the true angle (costs are charged on it).
  Joints theta_true_rad = Joints();
  // Each knuckle's own pressure where the world knows it (MuJoCo: a sealed knuckle's P + c Δθ),
  // psi; empty otherwise (NoisySensorWorld then computes it from the angle).
  Joints pressure_psi = Joints();
  bool noisy = false;
  const Joints& true_theta() const { return noisy ? theta_true_rad : theta_rad; }
};

// What really executes an action. Its own randomness is its own (seeded) stream.
class World {
 public:
  virtual ~World() = default;
  virtual Sensed start() = 0;  // the start pose at P = 0, T = 0
  virtual Sensed execute(const Controls& c) = 0;
  // The finger as calibrated: costs are deflections from its neutral pose.
  virtual const FingerParams& finger() const = 0;
  virtual const char* name() const = 0;  // for messages: "MuJoCo", "Eq. 1"
  // Its readings are noisy (a sensor's noise): a goal point's reading can still pass, so the loop
  // gives no "unreachable in the plant" verdict.
  virtual bool noisy() const { return false; }
};

}  // namespace knuckle
