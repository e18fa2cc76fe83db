// The decision problem of paper §III on the control lattice (docs/DESIGN.md §2).
//
// A state is a lattice point of the controls (pressure and tension indices; control changes are
// exact, paper §III) plus the joint deflections observed there. Only the deflections are noisy,
// so the lattice point alone keys the planner's tree.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "knuckle/scenario/belief.h"
#include "knuckle/problem/cost.h"
#include "knuckle/io/rng.h"

namespace knuckle {

struct FingerState {
  JointIndices p{};  // pressure indices: P_j = p_j ΔP (0 past the knuckle count)
  int t = 0;         // tension index: T = t ΔT
  Joints dtheta;     // Δθ from neutral, rad, one per knuckle (observed or sampled)

  bool same_controls(const FingerState& o) const { return p == o.p && t == o.t; }
};

// The 2N + 2 actions of an N-knuckle finger: ±ΔP on knuckle j (2j, 2j + 1), then ±ΔT on the
// tendon (2N, 2N + 1).
inline int tension_up(int knuckles) { return 2 * knuckles; }
inline int tension_down(int knuckles) { return 2 * knuckles + 1; }
inline bool is_pressure_action(int a, int knuckles) { return a >= 0 && a < 2 * knuckles; }
// The paper's three-knuckle finger's action numbers, for tests and examples of that finger.
enum Action : int { P1_up, P1_down, P2_up, P2_down, P3_up, P3_down, T_up, T_down };
// "P1+", "P2-", "T+" …; "start" for −1 (a trace's first row).
std::string action_name(int a, int knuckles);
inline int reverse_of(int a) { return a ^ 1; }
// Does `a` undo the previous step `prev` (−1: there was none)? Counted in every summary.
inline bool is_reversal(int prev, int a) { return prev >= 0 && a == reverse_of(prev); }

class FingerProblem {
 public:
  using State = FingerState;
  // The most actions any finger has (fixed-size tables); num_actions() is this finger's.
  static constexpr int kMaxActions = knuckle::kMaxActions;
  int num_actions() const { return knuckle::num_actions(n_); }
  int knuckles() const { return n_; }
  int t_up() const { return tension_up(n_); }
  int t_down() const { return tension_down(n_); }

  // The problem as the planner believes it (belief.h): never the world's parameters directly.
  explicit FingerProblem(const Belief& b);

  // The same problem with every knuckle's K0 scaled by `factor` and known (stiffness_sd 0), and θ0
  // moved by `offset_rad`: one particle of a root-sampled search (root_sampling.h).
  FingerProblem with_stiffness_factor(const Joints& factor, const Joints& offset_rad) const;
  FingerProblem with_stiffness_factor(const Joints& factor) const {
    return with_stiffness_factor(factor, Joints::Zero(n_));
  }

  // Start of paper §III: P = 0, T = 0, θ = θ0 (under the plant's terms the balance there: the
  // weight's sag).
  State start() const { return State{JointIndices{}, 0, statics_ ? ideal_dtheta(JointIndices{}, 0) : Joints::Zero(n_)}; }

  // A state from known controls and measured angles (closed loop; rad).
  State observed(const JointIndices& p, int t, const Joints& theta_rad) const;

  bool available(const State& s, int a) const;
  // Transition of the planner's model: exact control change, stiffness drawn afresh
  // (1 + σ ε) for this transition, Eq. 1 for the deflection. `cost` gets the planner's objective:
  // the cost mode's step cost plus planner.step_penalty_nmm.
  State step(const State& s, int a, Rng& rng, double& cost) const;
  // The same, returning both costs (what summaries report).
  State step(const State& s, int a, Rng& rng, StepCost& cost) const;
  // The noise-free transition with the planner's objective (certainty-equivalent rollouts). Its
  // cost is the noise-free step's, or with planner.expected_step_costs (Belief) under a noisy
  // belief (σ > 0, positive work) the step's expected positive work over both draws given that the
  // goal test failed at s (expected_step_cost / (1 − p(s)), expected_cost.h; cached per lattice
  // point and action), the root's too: its angles are not looked at (an angle-aware root,
  // expected_step_cost_seen, was measured worse; docs/DESIGN.md §6). Positive work is convex in the
  // draws, so the noise-free cost understates every step near the goal, the free-looking ones most.
  State step_mean(const State& s, int a, double& cost) const;
  // The world's transition (the quasi-static world, quasi_static_world.h): as step(), returning the drawn
  // stiffness that Eq. 2 charges instead of the costs.
  State draw_step(const State& s, int a, Rng& rng, Joints& k_nmm_per_rad) const;
  // The ideal stiffness at a state's pressures, N·mm/rad.
  Joints stiffness(const State& s) const;
  // The noise-free transition (σ ignored): what the exact lattice search walks.
  State step_ideal(const State& s, int a, StepCost& cost) const;
  bool is_goal(const State& s) const;
  // The largest joint's distance from the goal's angle, rad (is_goal: at most the tolerance).
  double goal_error_rad(const State& s) const;
  // Probability that the goal test passes on arriving at this lattice point, in closed form: with
  // K = K_ideal (1 + σ ε_j), Δθ_j = Δθ_ideal,j / (1 + σ ε_j), so each joint's band on Δθ is a band
  // on ε_j, and the joints' draws are independent. 0 or 1 when σ = 0 (on the plant's balance the
  // goal test itself on the state's angles). (The 0.05 floor on the
  // stiffness factor is ignored; it matters only for σ near the validated maximum.)
  double goal_probability(const State& s) const;
  // Joint j's goal band as a band on its stiffness factor f: with the ideal deflection d > 0 (rad),
  // Δθ_j = d / f is within the tolerance iff f ∈ [f_lo, f_hi] (f_hi = +∞ where the band reaches
  // the neutral pose). False if no f > 0 gives it (the band lies below neutral).
  bool factor_band(int j, double d, double& f_lo, double& f_hi) const;

  // Tree key: the lattice point, which the action determines exactly.
  uint64_t key(const State& s) const { return key_of(s.p, s.t); }
  // The exact control change of an available action (paper §III); the angles are left as they were.
  State apply(const State& s, int a) const;
  uint64_t successor_key(const State& s, int a) const;

  // The default policy "greedy toward the goal": heads for the cheapest goal lattice point of
  // the noise-free model (pressures first, then tension), then dithers the tension when noise
  // keeps the goal test failing. With Belief::noise_aware_target and σ > 0 the point is the one
  // whose path plus expected redraws is cheapest (find_noisy_target); target() stays the noise-free one. Angle-greedy would be blind here: with a slack tendon no
  // pressure change moves any joint (Eq. 1, T = 0), so it pulls first and pays for it later.
  int greedy_action(const State& s) const;
  // Can a real run that stood on this lattice point gain by coming back to it? Not at zero
  // tension when costs are never negative (positive_work): Eq. 1 gives Δθ = 0 there whatever the
  // stiffness, so a return observes nothing new, and cutting the cycle out of any plan through it
  // costs no more (less, by the step penalty). At T = 0 the first pressure step up from 0 and
  // every release are free (the pump is charged γ P_{i−1} ΔP, clamped at zero), so without this
  // rule a tie the planner's estimates cannot break (progress against a free detour) made it dither
  // there (docs/DESIGN.md §2, "No free dithering"). Elsewhere a
  // return redraws the stiffness (a new chance at the goal test); and the signed eq2 is left free
  // to farm its cycles, as documented.
  bool revisit_is_useless(const State& s) const { return s.t == 0 && cost_mode_ == CostMode::positive_work; }
  // Did a reversal that came back to `back_at` (a lattice point; its angles are ignored) undo a
  // step `prev_action` that, like its undoing, costs nothing in the noise-free model (positive
  // work)? Counted apart in every summary: the free dithering the planner must never do.
  bool is_free_reversal(const State& back_at, int prev_action) const;
  // Charged when a rollout stops short: N·mm per degree outside the tolerance, summed over joints.
  double terminal_penalty(const State& s) const;

  // Noise-free model: Eq. 1, or under the plant's terms (finger().statics, model/equilibrium.h) the
  // static balance, solved once per lattice point and kept (copies share what was solved).
  Joints ideal_dtheta(const JointIndices& p, int t) const;
  // The model holds terms beyond Eq. 1 (belief.model: plant). Then the per-joint tables (goal
  // probabilities, target(), goal_miss_rad) take each joint's balance alone with the weight's
  // torque at the goal pose, and target() is checked on the whole balance: exact at σ = 0 for the
  // goal test and the goal probability (then the goal test itself), an estimate for the goal
  // probabilities under noise and the target's cost_nmm (Eq. 1's form).
  bool has_statics() const { return statics_; }
  bool ideal_is_goal(const JointIndices& p, int t) const;

  struct Target {
    bool exists = false;
    JointIndices p{};
    int t = 0;
    double cost_nmm = 0;  // cost of the monotone path start → target (pressures, then tension)
  };
  // The goal lattice point whose monotone path from the start is cheapest, and its cost in closed
  // form: raising P_j from 0 to pΔP at T = 0 costs γΔP² p(p−1)/2 (the tendon is slack), then
  // raising T to tΔT costs Σ_j r_j² ΔT² t(t−1) / (2 K_j). Exists iff the lattice holds a goal.
  const Target& target() const { return target_; }
  // How far the lattice is from holding the goal (rad): the least, over its points, of the largest
  // joint error beyond the tolerance. ≤ 0 exactly when target() exists (then minus the depth of the
  // deepest point inside the tolerance), and continuous in the finger's parameters, so a design study
  // hands it to an optimiser as the constraint "the goal is reachable". `path_nmm` gets the
  // closed-form cost of the monotone path (as Target's) to the point of least miss.
  double goal_miss_rad(double* path_nmm = nullptr) const;
  // What greedy_action heads for: target(), or with Belief::noise_aware_target under σ > 0 the point
  // minimising its monotone path's cost plus (1 − p)/p redraws (T− free, T+ back), p its goal
  // probability. Its cost_nmm is the path's alone.
  const Target& rollout_target() const { return rollout_target_; }

  Joints pressures_psi(const State& s) const;
  double tension_n(const State& s) const { return s.t * tension_step_; }
  Joints angles_rad(const State& s) const { return finger_.neutral_rad + s.dtheta; }
  double pressure_step_psi() const { return pressure_step_; }  // ΔP of one action
  double tension_step_n() const { return tension_step_; }      // ΔT of one action
  int pressure_steps(int j) const { return n_p_[j]; }  // knuckle j's index range [0, n_p,j]
  int tension_steps() const { return n_t_; }   // index range [0, n_t]
  CostMode cost_mode() const { return cost_mode_; }
  double gamma() const { return gamma_; }  // Eq. 2's γ, N·mm/psi²
  double step_penalty() const { return step_penalty_; }  // planner.step_penalty_nmm
  const FingerParams& finger() const { return finger_; }
  const GoalParams& goal() const { return goal_; }
  // The belief's uncertainty over each knuckle's stiffness factor (Belief::stiffness_sd).
  const Joints& stiffness_sd() const { return stiffness_sd_; }

  // Mixed radix: knuckle 0's index most significant, the tension's least.
  uint64_t key_of(const JointIndices& p, int t) const {
    uint64_t k = 0;
    for (int j = 0; j < n_; ++j) k = k * static_cast<uint64_t>(n_p_[j] + 1) + static_cast<uint64_t>(p[j]);
    return k * static_cast<uint64_t>(n_t_ + 1) + static_cast<uint64_t>(t);
  }

 private:
  StepCost transition(const State& s, State& next, Rng* rng, Joints* k_out = nullptr) const;
  // The plant-terms balance at a lattice point (kept), or at stiffness factors (solved each time).
  // Throws std::runtime_error if Newton's method does not converge.
  Joints equilibrium(const JointIndices& p, int t, const Joints* factors = nullptr) const;
  // Joint j's balance alone at pressure index i and tension index t (plant terms only).
  double joint_dtheta(int j, int i, int t) const { return joint_d_[j][static_cast<size_t>(i) * (n_t_ + 1) + t]; }
  void build_tables();  // k_ideal_, p_goal_ and the target, from finger_ and the steps
  void find_target();
  void find_target_statics();  // target_ under the plant's terms
  void find_noisy_target();

  FingerParams finger_;
  GoalParams goal_;
  double pressure_step_, tension_step_, gamma_;
  CostMode cost_mode_;
  int n_;             // knuckles
  JointIndices n_p_;  // pressure steps per knuckle
  int n_t_;
  double penalty_per_rad_;
  double step_penalty_;
  Joints stiffness_sd_;
  std::array<std::vector<double>, kMaxKnuckles> k_ideal_;  // K_j at each pressure index, N·mm/rad
  std::array<std::vector<double>, kMaxKnuckles> p_goal_;   // per joint, at [pressure index][tension index]
  Target target_;
  Target rollout_target_;  // what the default policy heads for (target_, or under noise find_noisy_target's)
  bool expected_costs_ = false;
  bool noise_aware_target_ = false;
  // The expected step costs (root included): a pure function of the model, so copies share it.
  struct CostCache {
    std::mutex m;
    std::unordered_map<uint64_t, double> nmm;  // key_of(x) × kMaxActions + a
  };
  std::shared_ptr<CostCache> cost_cache_ = std::make_shared<CostCache>();
  bool statics_ = false;  // finger_.statics holds a term
  std::array<std::vector<double>, kMaxKnuckles> joint_d_;  // per joint, at [pressure index][tension index], rad
  // The balance solved at lattice points (plant terms): a pure function of the model, so copies share it.
  struct EquilibriumCache {
    std::mutex m;
    std::unordered_map<uint64_t, Joints> at;  // key_of(p, t) → Δθ, rad
  };
  std::shared_ptr<EquilibriumCache> equilibria_ = std::make_shared<EquilibriumCache>();
};

}  // namespace knuckle
