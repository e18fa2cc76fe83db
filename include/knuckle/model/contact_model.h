// The quasi-static contact model: Eq. 1 with an object in the way. Planner side: no MuJoCo.
//
// Eq. 1 is the stationary point of the finger's potential
//   U(θ) = Σ_j ½ K_j (θ_j − θ0_j)² − T Σ_j r_j θ_j        (N·mm: K in N·mm/rad, r in mm, T in N)
// With an object, the finger rests where U is least over the poses that do not pass into it:
//   min U(θ)  subject to  d_i(θ) ≥ 0 for every link i,
// d_i being the gap (mm) between link i's capsule and the object. A link that meets the object stops
// there and further tension becomes contact force: the KKT multiplier λ_i (N) of its gap is the
// normal force, and K(θ − θ0) − rT = Σ_i λ_i ∇d_i is Eq. 1's torque balance with the contact's
// torque in it. Frictionless and without gravity, like Eq. 1: friction, the weights and the lift are the hold
// model's (hold_model.h).
//
// Geometry, in one finger's own plane: origin at its base, x along its zero pose (outward, away from
// the other finger), z up; flexion θ_j turns link j down (its direction at φ_j = θ_1 + … + θ_j is
// (cos φ_j, −sin φ_j)), as in models/gripper.xml. A ball is a circle in that plane; the can and the
// box lie across it (a circle, a square of half-width r).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "knuckle/scenario/geometry.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The contacts' penalty stiffness (N/mm): a link pressed in by d carries κ d (1 N presses 1e-4 mm in).
// The hold model's stuck contacts have the same stiffness along the surface.
constexpr double kContactStiffnessNPerMm = 1e4;

struct LinkContactState {
  bool touching = false;
  double normal_n = 0;                                  // the contact force, N (λ_i)
  double gap_mm = 0;                                    // at the solution (≈ 0 when touching)
  Eigen::Vector2d point_mm = Eigen::Vector2d::Zero();   // on the link, in the finger's frame
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();     // from the link into the object
};

struct ContactEquilibrium {
  Joints theta_rad;
  std::array<LinkContactState, kMaxKnuckles> link{};
  bool converged = false;
  // Eq. 1's torque balance left over (N·mm), the largest over the joints: K(θ − θ0) − rT − Σ λ ∇d.
  double residual_nmm = 0;
  bool any_touching() const {
    for (const LinkContactState& c : link)
      if (c.touching) return true;
    return false;
  }
};

// The finger at rest under stiffness `k_nmm_per_rad` and tension `t_n` with the object in the way.
// Solved by continuation in the tension from T = 0 (the finger closes onto the object from outside,
// so the solution is the pose the real finger reaches), each stage by Gauss–Newton on a stiff
// penalty of the gaps (penetration below 1e-3 mm at 1 N), with a backtracking line search.
// `from`, if given, is the solution at the lower tension `from_t_n` (same stiffness) to continue
// from: a walk up the tension solves each step from the last.
ContactEquilibrium contact_equilibrium(const FingerParams& f, const Joints& k_nmm_per_rad, double t_n,
                                       const FingerGeometry& geo, const PlanarObject& obj,
                                       const ContactEquilibrium* from = nullptr, double from_t_n = 0);

// The object's weight (N) in air from the gripper's section (shape, size, density).
double object_weight_n(const GripperParams& g);

}  // namespace knuckle
