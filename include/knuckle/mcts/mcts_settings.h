// The generic MCTS's settings and their names (mcts.h says why each exists). A scenario holds
// them as they are (PlannerParams::mcts); nothing here knows the finger or the scenario.
#pragma once

#include <cstddef>

namespace knuckle {

enum class RolloutPolicy { greedy, random, epsilon_greedy };
enum class Backup { min, mean };  // min: Bellman backup of the best child; mean: the paper's average
// How the planner treats transition noise: `expected` averages it in closed form (noise-free step
// costs, the exact goal probability per state); `sampled` draws it in every tree step and
// rollout, like the paper's Algorithm 1.
enum class NoiseModel { expected, sampled };

struct MctsSettings {
  int iterations = 150;          // per search (0: time budget only)
  double time_budget_s = 0.0;    // per search (0: none; a time budget makes plans machine-dependent)
  double exploration = 2.0;      // C in  Q − C sqrt(ln N_parent / N_child)  (cost units)
  int tree_depth = 30;           // longest selection path from the root
  RolloutPolicy rollout = RolloutPolicy::greedy;
  double epsilon = 0.1;          // for epsilon_greedy
  int rollout_depth = 250;       // rollout steps before the terminal penalty is charged
  NoiseModel noise = NoiseModel::expected;
  Backup backup = Backup::min;
  size_t max_nodes = 4'000'000;  // the table is cleared before a search that would exceed it
  // Root values this close to the best are a tie the search cannot break (its estimates are not
  // that exact): the default policy's action wins it. 0: only exact ties.
  double tie_tolerance = 0.0;
};

}  // namespace knuckle
