// The quasi-static finger with the plant's terms beyond Eq. 1 (StaticTerms, docs/physics.md): the
// model a belief holds when belief.model is `plant`. Still quasi-static, no longer closed form.
//
// Joint j balances its knuckle's torque against the tendon's and the links' weight:
//   f_j K_j(P̃_j) S(Δθ_j) Δθ_j = r_j T + G_j(θ),   P̃_j = max(0, P_j + c Δθ_j),   S(x) = 1 + s |x| / 90°,
// K_j the knuckle's map (K0 (1 + α P) or its table) at the knuckle's own pressure P̃ (sealed: it
// follows the angle by c psi per degree; pump-held, c = 0: P̃ = P), f_j the stiffness factor, and
// G_j(θ) = Σ_{i ≥ j} w_i (x_i − X_j) the torque about joint j of the links' net weights w_i (weight
// less buoyancy) at their centres x_i, X_j joint j's horizontal place. Positive angles flex the
// finger downwards (+x towards −z), so a horizontal link's weight flexes it. With no term this is
// Eq. 1 exactly: Δθ_j = r_j T / (f_j K_j(P_j)). Units: K N·mm/rad, r and lengths mm, T and w N.
#pragma once

#include <string>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

struct Equilibrium {
  Joints dtheta_rad;         // Δθ from neutral, rad
  int iterations = 0;        // Newton steps taken
  bool converged = false;    // every joint's torque balance within kEquilibriumTolNmm
  double residual_nmm = 0;   // the largest torque left unbalanced, N·mm
};

// What converged means: every joint's balance within this (N·mm; 1e-9 of a typical 10 N·mm torque).
constexpr double kEquilibriumTolNmm = 1e-8;

// The weight's torque G_j(θ) about each joint (N·mm) at joint angles θ (rad); zero without weights.
Joints gravity_torque_nmm(const FingerParams& f, const Joints& theta_rad);

// Knuckle j's torque f K_j(P̃) S Δθ at deflection x (rad) under control pressure p (psi), N·mm, and
// its derivative in x (N·mm/rad) if `slope` is given.
double knuckle_torque_nmm(const FingerParams& f, int j, double p_psi, double x_rad, double factor, double* slope = nullptr);

// The knuckle's own pressure P̃_j at deflection Δθ (psi): the control pressure, or for a sealed
// knuckle what its sealed volume reaches at that angle.
Joints knuckle_pressure_psi(const FingerParams& f, const Joints& p_psi, const Joints& dtheta_rad);

// Newton's method on the balance above (with halving steps: the residual's largest entry must
// fall), from `guess` (Δθ, rad) or Eq. 1's deflection without the weight. `factors` scale each
// knuckle's stiffness (1 for the ideal finger). Never throws; `converged` says whether it met
// kEquilibriumTolNmm within 50 steps.
Equilibrium solve_equilibrium(const FingerParams& f, const Joints& p_psi, double t_n, const Joints& factors,
                              const Joints* guess = nullptr);

// Joint j's balance alone, the other joints' pose given through the load G_j (N·mm) it carries:
// the Δθ_j (rad) with f K_j(P̃) S Δθ_j = r_j T + load. What the per-joint tables of a finger problem
// take (the weight's torque taken at the goal pose). Bisection-safeguarded Newton; exact for Eq. 1.
// `converged`, if given, says whether the balance was met within kEquilibriumTolNmm.
double joint_equilibrium_rad(const FingerParams& f, int j, double p_psi, double t_n, double load_nmm, double factor = 1,
                             bool* converged = nullptr);

// What a solve that did not converge says: the controls, the steps taken, the torque left.
std::string equilibrium_failure(const Equilibrium& e, const Joints& p_psi, double t_n);

// Δθ of the finger's quasi-static model: Eq. 1 if f.statics holds no term, else the equilibrium
// (factor 1). Throws std::runtime_error naming the controls if the solve does not converge.
Joints model_deflection(const FingerParams& f, const Joints& p_psi, double t_n);

}  // namespace knuckle
