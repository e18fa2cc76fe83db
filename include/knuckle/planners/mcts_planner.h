// The MCTS as the loop's planner (paper Algorithm 1 inside the receding-horizon loop): its tree,
// its probe and consistency rules, the roots it closes.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "knuckle/estimators/estimator.h"
#include "knuckle/mcts/mcts.h"
#include "knuckle/planners/planner.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The MCTS. reuse_tree: one tree for the whole run (its transposition table carries over; only
// valid while the belief stays the same), seeded from streams::kPlanner; otherwise a fresh tree
// every step, seeded from streams::kEpisodePlannerBase + step (the belief changes every step).
// It remembers the roots it was asked about where a return is useless
// (FingerProblem::revisit_is_useless) and closes them to every later search of the run, and it
// never undoes its last step by a free reversal (FingerProblem::is_free_reversal). A run starts
// at step 0.
// Probe (planner.probe_sd, probe_tension_n; why: docs/DESIGN.md §6): the run opens with T+ steps,
// chosen without a search, while no knuckle is pressurised, the next tension is within
// probe_tension_n and the belief is unsure of a knuckle's stiffness (FingerProblem::stiffness_sd
// above probe_sd); the first step a search chooses ends it for the run.
struct ProbeRule {
  double sd = 0;         // 0: never probe
  double tension_n = 0;  // the highest tension a probe goes to
};
// Hold the course (planner.undo_surprise_deg; why: docs/DESIGN.md §6): under positive work and a
// belief without transition noise (its finger.sigma 0), a step chosen by a search whose outcome
// (Planner::outcome) was predicted within surprise_rad on every joint is not undone at the next step.
struct ConsistencyRule {
  double surprise_rad = 0;  // 0: off
};
// Keep a pressure (planner.release_margin; why: docs/uncertainty.md, "Reading the knuckle's
// pressure"): a search's choice of a pressure release stands only if the tree values it cheaper
// than its best other explored action (no release) by more than `margin` × the noise-free cost of
// raising that pressure back. Under a belief that moves every step a near-tie between two final
// pressures flips with it: a release is free, its undoing is not. A release held back at a root the
// run already held one back at stands (the hold went round in a circle).
struct ReleaseRule {
  double margin = 0;  // 0: off
};
class MctsPlanner final : public Planner {
 public:
  // root_particles > 0: where the belief is unsure of the stiffness (stiffness_sd > 0) each search
  // is root-sampled over that many particles (root_sampling.h); 0: certainty equivalence.
  MctsPlanner(const MctsSettings& settings, uint64_t seed, bool reuse_tree, ProbeRule probe = {},
              ConsistencyRule consistency = {}, int root_particles = 0, ReleaseRule release = {});
  // The scenario's planner in a closed loop: its MCTS settings, seed and rules; the tree is kept
  // from step to step exactly while `estimator` does not correct the belief (docs/DESIGN.md §6). The
  // release rule (planner.release_margin) holds only where the loop reads a noisy sensor
  // (`noisy_readings`) and the tree is planted afresh every step: there each reading moves the belief.
  // A root stood on again closes the lattice point its last step from there reached, only where the
  // readings are exact and the world does not redraw the stiffness at each action (`redrawn_per_action`):
  // there a return observes what it observed.
  MctsPlanner(const PlannerParams& p, const Estimator& estimator, bool noisy_readings, bool redrawn_per_action);
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) override;
  void outcome(const Joints& predicted_rad, const Joints& seen_rad) override;

 private:
  MctsSettings settings_;
  uint64_t seed_;
  bool reuse_;
  ProbeRule probe_;
  ConsistencyRule consistency_;
  double surprise_rad_ = INFINITY;  // the last executed step's largest |seen − predicted|
  bool probing_ = true;              // the run has not yet left its probe (ProbeRule)
  int root_particles_ = 0;
  ReleaseRule release_;
  std::vector<uint64_t> held_roots_;  // lattice keys of the roots where the rule held a release back
  bool break_cycles_ = false;  // exact readings, no per-action redraw: a root stood on again closes its last successor
  std::vector<std::pair<uint64_t, int>> taken_;  // each root's lattice key and the action last chosen there
  std::unique_ptr<Mcts<FingerProblem>> tree_;
  const FingerProblem* tree_problem_ = nullptr;
  std::vector<uint64_t> closed_;  // lattice keys (the same on every step's problem)
  int last_action_ = -1;          // chosen at the previous step (executed by the loop)
};

}  // namespace knuckle
