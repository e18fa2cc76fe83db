// The hold model: what happens to a grasp when the palm lifts. Planner side: no MuJoCo.
//
// First the squeeze on the table: both fingers close on the object as their tensions rise from zero
// in steps, each contact sticking from the step after it first touches and sliding only where its
// cone binds, as the plant's links do. Without friction, and where that walk stalls or the lift
// after it carries nothing and stalls, the squeeze is the contact model's frictionless one
// (contact_model.h). Then the hold model lets the object go: the two fingers (joints as springs
// K(θ − θ0) under their tendons, the links' own weight) and the object (free to move in the
// gripper's plane and, when round, to roll) come to rest under a load that rises from zero to a
// multiple L of the object's weight, the palm's frame being the reference. Each contact is a stiff
// spring along its normal (the contact model's penalty) and along its surface, the surface spring
// capped by the friction cone |F_t| ≤ μ F_n (Coulomb: where the cap binds, the contact slides). So
// the model has what the frictionless squeeze lacks: the weight's load on the links, the fingers
// yielding under it (a fingertip dragged down opens its joints, which lowers the squeeze), friction
// that sticks or slides, and contacts that form or part as the object sinks.
//
// The object is carried at load L if the fingers and object reach rest with the object sunk by at
// most the slip limit; the grasp's capacity is the largest L carried, every lower load carried too
// (the load rises in steps, each solve starting from the last: friction makes the answer depend on
// the path). Frame: the gripper's plane, x towards the right finger, z up, origin midway between
// the finger bases (mm); each finger's own frame as in contact_model.h, the left one mirrored.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "knuckle/model/contact_model.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

struct HoldContact {
  int finger = 0, link = 0;
  double normal_n = 0;    // N, pressing the object
  double friction_n = 0;  // N, along the surface; its magnitude is at most μ × normal_n
  bool sliding = false;   // the friction cone binds
};

struct HoldPrediction {
  double capacity = 0;      // the largest multiple of the weight carried (to kCapacityResolution), ≤ max_load
  bool held() const { return capacity >= 1; }
  // Under the object's weight (load 1), or at the last load carried if that is less: how far the
  // object has sunk relative to the palm (mm), each finger's pose, each touching link's forces.
  double slip_mm = 0;
  std::array<Joints, 2> theta_rad;
  std::vector<HoldContact> contacts;
  std::string reason;       // why the load above the capacity was not carried (empty if max_load was)
  // Each finger's pose on the table after the squeeze, before the lift, and whether that squeeze
  // was the one walked with friction (else the contact model's frictionless one).
  std::array<Joints, 2> squeeze_theta_rad;
  bool squeeze_with_friction = false;
};

// The resolution of HoldPrediction::capacity (a multiple of the weight).
constexpr double kCapacityResolution = 0.01;

// Both fingers' controls as stiffness (N·mm/rad, each finger's own: a drawn error differs) and
// tension (N). `link_weight_n`: each link's weight in the medium (N), empty without gravity;
// `weight_n` the object's (N); `max_slip_mm` the sink that counts as dropped; the load rises to
// `max_load` at most. `squeeze`, if given, is each finger's frictionless contact-model rest at these
// controls (as plan_hold has it); else it is solved here.
HoldPrediction predict_hold(const FingerParams& f, const GripperParams& g, const std::array<Joints, 2>& k_nmm_per_rad,
                            const std::array<double, 2>& t_n, double weight_n, const Joints& link_weight_n,
                            double max_slip_mm, double max_load,
                            const std::array<ContactEquilibrium, 2>* squeeze = nullptr);

}  // namespace knuckle
