// Monte Carlo Tree Search over a small problem interface (paper Algorithm 1, with the changes
// docs/DESIGN.md §2 asks for). It knows nothing about fingers; tests run it on a toy problem too.
//
// What differs from a textbook UCT, and why:
// - Transpositions. Nodes are keyed by the problem's deterministic key (for the finger: the
//   control lattice point). Every sampled visit of a key feeds one set of statistics, so
//   stiffness noise is averaged across all paths that reach it, and the table is reused from
//   one real step to the next (the next root is usually already in it).
// - No cycles inside a simulated path. An action leading to a key already on the path is not
//   selectable: with non-negative costs no optimal path revisits a state, and it removes the
//   "undo the last step" moves that a mean-cost UCT mistakes for progress.
//   The real run's own cycles are the caller's: keys it closes (set_closed) are on every path, so
//   neither the chosen action nor the tree's selection enters them (the default-policy rollouts
//   are not checked: they head for the goal, and return only to dither at it, below; a reused tree's values through a
//   key closed since are dropped when its node is backed up again). The finger's planner closes the
//   zero-tension lattice points the run has stood on, where a return observes nothing new
//   (FingerProblem::revisit_is_useless). (Closing them to the choice alone let the tree value
//   routes back through them that the run could never take: it wandered at T = 1 N, valuing a
//   return to T = 0 that was closed.)
// - Bellman (min) backup by default. An edge's value is its mean immediate cost plus the best
//   value of its child; a node's value is the min over its explored edges (or the mean of its
//   rollouts while it has none). The mean of returns (`Backup::mean`, the paper's average) is kept
//   for comparison: it lets one noisy rollout bias a whole subtree.
// - Noise averaged in closed form (NoiseModel::expected, the default). Under noise the goal test
//   passes on arriving at a state only with some probability p; a state's value is
//   (1 − p) × its continuation. The problem supplies p and a noise-free transition (`step_mean`, whose
//   cost may be the step's expected cost under the noise: the finger's does by default), and
//   tree and rollouts both use them, rollouts weighting each step by the probability of not yet
//   being done. Sampling instead (NoiseModel::sampled, the paper's way) was measured to fail two
//   ways: one noisy rollout per leaf swamps the small differences between first actions (the
//   planner stalls; docs/DESIGN.md §2 saw the same at σ = 0.05), and if only the rollouts are made
//   noise-free, well-explored states near the goal carry the real cost of a noisy goal test
//   while fresh leaves carry an optimistic rollout, so the planner flees the goal.
// - A deterministic rollout (greedy, noise in closed form) that comes back to a state it visited
//   is charged the cycle's geometric series instead of being cut at its depth: the finger's default
//   policy steps off and back at a target whose test failed, and a cut made states that reach the
//   cycle late look cheaper than the goal itself (docs/DESIGN.md §6).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "knuckle/io/deadline.h"
#include "knuckle/mcts/mcts_settings.h"
#include "knuckle/io/rng.h"

namespace knuckle {

template <class P>
concept MctsProblem = requires(const P& p, const typename P::State& s, int a, Rng& rng, double& cost) {
  { P::kMaxActions } -> std::convertible_to<int>;  // the most actions a state can have (table size)
  { p.num_actions() } -> std::convertible_to<int>;  // this problem's actions, numbered 0 … n − 1
  { p.available(s, a) } -> std::same_as<bool>;
  { p.step(s, a, rng, cost) } -> std::same_as<typename P::State>;  // samples a transition
  { p.step_mean(s, a, cost) } -> std::same_as<typename P::State>;   // the noise-free transition
  { p.goal_probability(s) } -> std::convertible_to<double>;  // P(goal test passes on arrival)
  { p.is_goal(s) } -> std::same_as<bool>;
  { p.key(s) } -> std::same_as<uint64_t>;
  { p.successor_key(s, a) } -> std::same_as<uint64_t>;  // the key `step` will land on
  { p.greedy_action(s) } -> std::same_as<int>;          // the problem's default policy
  { p.terminal_penalty(s) } -> std::convertible_to<double>;
};

struct SearchStats {
  int action = -1;       // best action at the root, −1 if none is available
  int iterations = 0;
  int max_depth = 0;     // deepest selection path
  size_t nodes = 0;      // nodes in the table after the search
  double seconds = 0;
  double root_value = 0; // estimated cost to go from the root
  bool probe = false;    // chosen by the loop's probe rule (mcts_planner.h), no search ran
  bool cut_off = false;  // the deadline ended the search before its budget: act on no choice of it
};

template <MctsProblem P>
class Mcts {
 public:
  using State = typename P::State;
  static constexpr int kMax = P::kMaxActions;
  // A problem that draws a world per iteration (root sampling, root_sampling.h) is told which: it
  // keeps that as its own (mutable) state, so it serves this one search.
  static constexpr bool kRootSampled = requires(const P& p) { p.begin_iteration(0); };

  struct Edge {
    int child = -1;  // node index, known after the first traversal
    int n = 0;
    double cost_sum = 0;    // immediate costs (averaged over noise)
    double return_sum = 0;  // sampled cost to go through this edge (for Backup::mean)
  };
  struct Node {
    uint64_t key = 0;
    int visits = 0;          // selections made from here (Σ edge.n)
    int arrivals = 0;        // transitions that landed here
    double goal_sum = 0;     // Σ of their goal probabilities (0/1 samples, or exact p)
    int rollouts = 0;
    double rollout_sum = 0;
    double value = 0;        // continuation value (cost to go if not already at the goal)
    Edge edges[kMax];
  };

  Mcts(const P& problem, MctsSettings settings, uint64_t seed)
      : problem_(problem),
        settings_(settings),
        rng_(seed),
        crn_seed_(Rng::derive(seed, streams::kRolloutCommonNumbers)),
        A(problem.num_actions()) {}

  // Runs one budget from `root` and returns the action to take, unless `deadline` passes first
  // (then SearchStats::cut_off).
  SearchStats search(const State& root, const Deadline& deadline = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    if (nodes_.size() >= settings_.max_nodes) clear();
    const int root_id = node_for(problem_.key(root));
    SearchStats st;
    for (;;) {
      if (settings_.iterations > 0 && st.iterations >= settings_.iterations) break;
      if (settings_.time_budget_s > 0 && (st.iterations & 15) == 0 &&
          seconds_since(t0) >= settings_.time_budget_s)
        break;
      if (settings_.iterations == 0 && settings_.time_budget_s <= 0) break;
      if ((st.iterations & 15) == 0 && deadline.passed()) {  // the clock read as often as the time budget's
        st.cut_off = true;
        break;
      }
      if constexpr (kRootSampled) problem_.begin_iteration(st.iterations);
      st.max_depth = std::max(st.max_depth, iterate(root_id, root));
      ++st.iterations;
    }
    if constexpr (kRootSampled) problem_.begin_iteration(-1);  // choose in the belief's own problem
    st.action = best_action(root_id, root);
    st.nodes = nodes_.size();
    st.root_value = nodes_[root_id].value;
    st.seconds = seconds_since(t0);
    return st;
  }

  void clear() {
    nodes_.clear();
    index_.clear();
  }

  // Keys no simulated path and no chosen action may enter (as if on every path), e.g. states of
  // the real run that returning to cannot improve on. Kept sorted for the lookups.
  void set_closed(std::vector<uint64_t> keys) {
    std::sort(keys.begin(), keys.end());
    closed_ = std::move(keys);
  }

  // Inspection (tests, debugging): the node of a key, or nullptr.
  const Node* find(uint64_t key) const {
    auto it = index_.find(key);
    return it == index_.end() ? nullptr : &nodes_[it->second];
  }
  // Value of taking `a` from a node: what selection and the final choice compare.
  double q(const Node& n, int a) const {
    const Edge& e = n.edges[a];
    if (settings_.backup == Backup::mean) return e.return_sum / e.n;
    return e.cost_sum / e.n + child_value(e.child);
  }
  size_t size() const { return nodes_.size(); }

 private:
  struct PathStep {
    int node;
    int action;
    double cost;
    double p_goal;  // of the transition's landing state
  };

  static double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  int node_for(uint64_t key) {
    auto [it, inserted] = index_.try_emplace(key, static_cast<int>(nodes_.size()));
    if (inserted) {
      nodes_.emplace_back();
      nodes_.back().key = key;
    }
    return it->second;
  }

  // Expected cost to go on arriving at a node: zero with the probability the goal test passes.
  // Sampled, that probability is shrunk towards 0 by one pseudo-arrival so that one lucky draw
  // does not make a node look like the goal (a sure goal node has no continuation: value 0).
  double child_value(int id) const {
    const Node& c = nodes_[id];
    const double prior = settings_.noise == NoiseModel::sampled ? 1.0 : 0.0;
    const double p_goal = c.arrivals > 0 ? c.goal_sum / (c.arrivals + prior) : 0.0;
    return (1.0 - p_goal) * c.value;
  }

  struct Transition {
    State next;
    double cost = 0;
    double p_goal = 0;  // sampled: 0 or 1; expected: the exact probability
  };
  Transition transition(const State& s, int a, Rng& rng) {
    Transition t;
    if (settings_.noise == NoiseModel::expected) {
      t.next = problem_.step_mean(s, a, t.cost);
      t.p_goal = problem_.goal_probability(t.next);
    } else {
      t.next = problem_.step(s, a, rng, t.cost);
      t.p_goal = problem_.is_goal(t.next) ? 1.0 : 0.0;
    }
    return t;
  }

  bool closed(uint64_t key) const { return std::binary_search(closed_.begin(), closed_.end(), key); }
  bool on_path(uint64_t key) const {
    return std::find(path_keys_.begin(), path_keys_.end(), key) != path_keys_.end() || closed(key);
  }

  // UCT for costs (paper's SELECTCHILD, argmin): untried actions first, the default policy's
  // choice before the others so that the first child extends the rollout that valued the node.
  int select(const Node& n, const State& s) const {
    const int preferred = problem_.greedy_action(s);
    int best = -1;
    double best_score = std::numeric_limits<double>::infinity();
    const double log_n = std::log(std::max(1, n.visits));
    for (int k = -1; k < A; ++k) {
      const int a = k < 0 ? preferred : k;
      if (k >= 0 && a == preferred) continue;
      if (a < 0 || a >= A || !problem_.available(s, a)) continue;
      if (on_path(problem_.successor_key(s, a))) continue;
      const Edge& e = n.edges[a];
      if (e.n == 0) return a;
      const double score = q(n, a) - settings_.exploration * std::sqrt(log_n / e.n);
      if (score < best_score) best_score = score, best = a;
    }
    return best;
  }

  // One draw among all A actions whatever is available (an unavailable one falls back to the
  // default policy), so that common random streams stay aligned between neighbouring states.
  int random_action(const State& s, Rng& rng) const {
    const int a = rng.below(A);
    return problem_.available(s, a) ? a : problem_.greedy_action(s);
  }

  int rollout_action(const State& s, Rng& rng) const {
    switch (settings_.rollout) {
      case RolloutPolicy::greedy: return problem_.greedy_action(s);
      case RolloutPolicy::random: return random_action(s, rng);
      case RolloutPolicy::epsilon_greedy:
        return rng.uniform() < settings_.epsilon ? random_action(s, rng) : problem_.greedy_action(s);
    }
    return -1;
  }

  // Paper's SIMULATE: follow the default policy and sum the costs until the goal; each step is
  // weighted by the probability w of not being done yet (sampled: w is 1 until a goal, then 0).
  // A rollout cut short by its depth is charged the problem's terminal penalty, weighted too.
  // Common random numbers: the k-th rollout from any node draws the k-th random stream, so two
  // leaves are compared under the same random moves (and, sampled, the same stiffness draws).
  // With independent streams, ε-greedy rollouts were noisier than the true differences between
  // nearly free first steps (a few hundredths of N·mm) and the planner wandered at T ≈ 0.
  double rollout(State s, int k) {
    Rng rng(Rng::derive(crn_seed_, static_cast<uint64_t>(k)));
    double total = 0, w = 1;
    const bool deterministic = settings_.rollout == RolloutPolicy::greedy && settings_.noise == NoiseModel::expected;
    seen_.clear();
    for (int d = 0; d < settings_.rollout_depth; ++d) {
      if (deterministic && d > 0) {  // the first state may be an observed one, not the model's
        const uint64_t key = problem_.key(s);
        for (auto it = seen_.rbegin(); it != seen_.rend() && it - seen_.rbegin() < kCycleLookback; ++it) {
          if (it->key != key) continue;
          // The rollout came back: from here it goes round the same cycle for ever, each time at
          // the cost the last round cost and with the same chance of ending, so the rest is a
          // geometric series. Cutting it at the depth instead undercharges states the rollout
          // reaches the cycle from late, and the tree puts off heading there (σ = 0.20).
          // From that visit on: one round's cost (weighted as it was paid), then again with the chance
          // `keep` of going round once more unended.
          const double keep = w / it->w;
          if (keep >= 1.0 - 1e-12) break;  // a cycle that never ends: the depth and penalty decide
          return it->total + (total - it->total) / (1.0 - keep);
        }
        seen_.push_back({key, total, w});
      }
      const int a = rollout_action(s, rng);
      if (a < 0 || !problem_.available(s, a)) break;
      const Transition t = transition(s, a, rng);
      total += w * t.cost;
      w *= 1.0 - t.p_goal;
      s = t.next;
      if (w < 1e-9) return total;
    }
    return total + w * problem_.terminal_penalty(s);
  }

  void refresh_value(Node& n) {
    double best = std::numeric_limits<double>::infinity();
    for (int a = 0; a < A; ++a)  // a reused tree's edges into keys closed since are no route any more
      if (n.edges[a].n > 0 && !closed(nodes_[n.edges[a].child].key)) best = std::min(best, q(n, a));
    if (std::isfinite(best)) n.value = best;
    else if (n.rollouts > 0) n.value = n.rollout_sum / n.rollouts;
  }

  void add_rollout(int id, const State& s) {
    const double v = rollout(s, nodes_[id].rollouts);
    Node& n = nodes_[id];
    n.rollout_sum += v;
    ++n.rollouts;
    refresh_value(n);
    leaf_value_ = v;
  }

  // One iteration: select and expand (paper's SELECTANDEXPAND), simulate, back up.
  // Returns the depth of the selection path.
  int iterate(int root_id, const State& root) {
    path_.clear();
    path_keys_.assign(1, nodes_[root_id].key);
    int id = root_id;
    State s = root;
    leaf_value_ = 0;
    for (int depth = 0;; ++depth) {
      if (depth >= settings_.tree_depth) {
        add_rollout(id, s);
        break;
      }
      const int a = select(nodes_[id], s);
      if (a < 0) {  // dead end: every move is unavailable or closes a cycle
        add_rollout(id, s);
        break;
      }
      const Transition t = transition(s, a, rng_);
      int child = nodes_[id].edges[a].child;
      if (child < 0) {
        child = node_for(problem_.key(t.next));  // may reallocate nodes_: index, never hold refs
        nodes_[id].edges[a].child = child;
      }
      path_.push_back({id, a, t.cost, t.p_goal});
      Node& cn = nodes_[child];
      ++cn.arrivals;
      cn.goal_sum += t.p_goal;
      if (t.p_goal >= 1.0) {  // surely done: nothing to go
        leaf_value_ = 0;
        break;
      }
      if (cn.visits == 0 && cn.rollouts == 0) {  // a new leaf: value it by a rollout
        add_rollout(child, t.next);
        break;
      }
      path_keys_.push_back(cn.key);
      id = child;
      s = t.next;
    }
    // Paper's BACKPROPAGATE, leaf to root.
    double g = leaf_value_;
    for (auto it = path_.rbegin(); it != path_.rend(); ++it) {
      g = it->cost + (1.0 - it->p_goal) * g;
      Node& n = nodes_[it->node];
      Edge& e = n.edges[it->action];
      ++e.n;
      e.cost_sum += it->cost;
      e.return_sum += g;
      ++n.visits;
      refresh_value(n);
    }
    return static_cast<int>(path_.size());
  }

  int best_action(int root_id, const State& root) const {
    const Node& n = nodes_[root_id];
    int best = -1;
    double best_q = std::numeric_limits<double>::infinity();
    for (int a = 0; a < A; ++a) {
      if (!problem_.available(root, a) || n.edges[a].n == 0) continue;
      if (closed(problem_.successor_key(root, a))) continue;
      const double v = q(n, a);
      if (v < best_q || (v == best_q && n.edges[a].n > n.edges[best].n)) best_q = v, best = a;
    }
    // A tie the estimates cannot break goes to the default policy (it heads for the goal; a
    // detour the tree values the same is noise in its estimates, not a plan).
    const int preferred = problem_.greedy_action(root);
    if (best >= 0 && preferred >= 0 && preferred < A && preferred != best && problem_.available(root, preferred) &&
        n.edges[preferred].n > 0 && !closed(problem_.successor_key(root, preferred)) &&
        q(n, preferred) <= best_q + settings_.tie_tolerance)
      return preferred;
    if (best >= 0 || closed_.empty() || n.visits == 0) return best;  // no budget: no choice
    // Every explored action leads to a closed key (a budget too small to try the others): the
    // default policy's action if it is open, else the first open one.
    for (int k = -1; k < A; ++k) {
      const int a = k < 0 ? preferred : k;
      if (a >= 0 && a < A && problem_.available(root, a) && !closed(problem_.successor_key(root, a))) return a;
    }
    return -1;
  }

  const P& problem_;
  MctsSettings settings_;
  Rng rng_;             // tree transitions (sampled noise)
  uint64_t crn_seed_;   // rollouts' common random streams
  const int A;          // the problem's actions (at most kMax)
  std::vector<Node> nodes_;
  std::unordered_map<uint64_t, int> index_;
  std::vector<PathStep> path_;
  std::vector<uint64_t> path_keys_;
  std::vector<uint64_t> closed_;  // sorted
  double leaf_value_ = 0;
  // A deterministic rollout's states so far (cycle detection): key, cost and weight on arriving.
  struct Visit {
    uint64_t key;
    double total, w;
  };
  static constexpr long kCycleLookback = 8;
  std::vector<Visit> seen_;
};

}  // namespace knuckle
