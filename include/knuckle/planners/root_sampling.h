// Root sampling (POMCP's idea, Silver & Veness 2010): a search over a belief that
// is unsure of the stiffness draws, for each iteration, one stiffness from the belief and simulates
// that iteration in the finger it describes. The statistics of a lattice point pool every particle
// that reached it, so its goal rate is the belief's chance that the test passes there and its
// values average over what the stiffness may be, where certainty equivalence (the default) plans on
// the belief's mean alone.
//
// The belief here is the planner's FingerProblem: its K0 (the posterior mean, corrected by the
// estimator) and its stiffness_sd (the posterior's sd of each factor). A particle scales K0 by
// 1 + sd_j z_j, z_j ~ N(0, 1) (floored at 0.05): a Gaussian with the posterior's mean and sd (the
// posterior's grid is not handed to the planner; its sd is taken relative to the mean, which is
// within the prior's σ of 1). Each particle's θ0 is moved so that it shows, at the root's controls,
// the angles the root observed (as the posterior integrates an offset per stiffness): otherwise its
// first step would charge the jump from the reading to its own Eq. 1 angles. The root, the one state
// the search is handed, is read in each particle's frame (its deflection less that shift). Not
// modelled: what a failed goal test would teach (the tree pools the particles by lattice point).

#pragma once

#include <vector>

#include <Eigen/Core>

#include "knuckle/problem/finger_problem.h"
#include "knuckle/io/rng.h"

namespace knuckle {

// An MctsProblem over particles: iteration i (Mcts calls begin_iteration) runs in particle i mod n;
// i < 0 (the final choice between root actions) in the belief's own problem, the mean. Which one is
// current is state of this object: one ParticleProblem serves one Mcts (it is neither copied nor
// moved). Each particle keeps the belief's other settings: with a belief that assumes per-action
// noise as well (belief.sigma > 0) each fills its own expected-cost cache, n times the work.
// kMaxParticles bounds n (each particle holds its goal tables, ~80 kB).

class ParticleProblem {
 public:
  using State = FingerState;
  static constexpr int kMaxActions = FingerProblem::kMaxActions;
  int num_actions() const { return mean_.num_actions(); }

  // `n` particles of `mean`'s stiffness belief, drawn from `rng`, each agreeing with `root` (the
  // search's root, in mean's frame). mean must outlive this.
  ParticleProblem(const FingerProblem& mean, const FingerState& root, int n, Rng& rng);
  ParticleProblem(FingerProblem&&, const FingerState&, int, Rng&) = delete;  // mean must outlive this
  ParticleProblem(const ParticleProblem&) = delete;
  ParticleProblem& operator=(const ParticleProblem&) = delete;
  static constexpr int kMaxParticles = kMaxRootParticles;  // scenario.h

  void begin_iteration(int i) const {
    k_ = i < 0 ? -1 : static_cast<int>(static_cast<size_t>(i) % particles_.size());
  }
  const FingerProblem& particle(int k) const { return particles_[static_cast<size_t>(k)]; }
  int size() const { return static_cast<int>(particles_.size()); }

  bool available(const State& s, int a) const { return cur().available(s, a); }
  State step(const State& s, int a, Rng& rng, double& cost) const { return cur().step(local(s), a, rng, cost); }
  State step_mean(const State& s, int a, double& cost) const { return cur().step_mean(local(s), a, cost); }
  double goal_probability(const State& s) const { return cur().goal_probability(local(s)); }
  bool is_goal(const State& s) const { return cur().is_goal(local(s)); }
  uint64_t key(const State& s) const { return cur().key(s); }  // the lattice point: every particle's
  uint64_t successor_key(const State& s, int a) const { return cur().successor_key(s, a); }
  int greedy_action(const State& s) const { return cur().greedy_action(s); }
  double terminal_penalty(const State& s) const { return cur().terminal_penalty(local(s)); }

 private:
  const FingerProblem& cur() const { return k_ < 0 ? mean_ : particles_[static_cast<size_t>(k_)]; }
  // The root in the current particle's frame; any other state is already in it (the particle made it).
  State local(const State& s) const {
    if (k_ < 0 || !s.same_controls(root_) || s.dtheta != root_.dtheta) return s;
    State r = s;
    r.dtheta -= shift_[static_cast<size_t>(k_)];
    return r;
  }

  const FingerProblem& mean_;
  State root_;
  std::vector<FingerProblem> particles_;
  std::vector<Joints> shift_;  // particle k's θ0 less mean's, rad
  mutable int k_ = -1;  // the current particle, −1: the mean
};

}  // namespace knuckle
