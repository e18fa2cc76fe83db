#include "knuckle/planners/lattice_mdp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "knuckle/io/errors.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/problem/quadrature.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {

// Per box state: the chance of going on (1 − p(x), the goal test failing there); per state and
// action: the successor in the box (−1: unavailable or out of the box) and the expected step cost.
struct LatticeMdp::Transitions {
  std::vector<double> cost;
  std::vector<int32_t> next;
  std::vector<double> go_on;
};

void LatticeMdp::decode(size_t s, FingerState& x) const {
  x.t = static_cast<int>(s % static_cast<size_t>(nt_));
  s /= static_cast<size_t>(nt_);
  for (int j = nk_ - 1; j > 0; --j) {
    x.p[j] = static_cast<int>(s % static_cast<size_t>(np_[j]));
    s /= static_cast<size_t>(np_[j]);
  }
  x.p[0] = static_cast<int>(s);
}

// The expected step costs (the quadratures: nearly all the time), in slices over the threads;
// each entry is a pure function of its state, so the result does not depend on the thread count.
LatticeMdp::Transitions LatticeMdp::transitions(const FingerProblem& prob, const LatticeMdpOptions& o, size_t n) const {
  constexpr double kStep = 1e-6;  // N·mm per step: breaks the ties of free steps
  Transitions tr{std::vector<double>(n * na_, std::numeric_limits<double>::infinity()), std::vector<int32_t>(n * na_, -1),
                 std::vector<double>(n)};
  auto fill_costs = [&](size_t from, size_t to) {
    for (size_t s = from; s < to; ++s) {
      FingerState x;
      decode(s, x);
      tr.go_on[s] = 1.0 - prob.goal_probability(x);
      if (tr.go_on[s] <= 0) continue;  // a sure goal: nothing to go
      for (int a = 0; a < na_; ++a) {
        if (!prob.available(x, a)) continue;
        const FingerState y = prob.apply(x, a);
        const int64_t yi = index(y.p, y.t);
        if (yi < 0) continue;  // leaves the box
        tr.next[s * na_ + a] = static_cast<int32_t>(yi);
        tr.cost[s * na_ + a] = expected_step_cost(prob, x, a, false, o) + kStep * tr.go_on[s];
      }
    }
  };
  const size_t threads = std::clamp<size_t>(o.threads > 0 ? static_cast<size_t>(o.threads) : std::thread::hardware_concurrency(), 1, 16);
  std::vector<std::thread> pool;
  for (size_t k = 0; k < threads; ++k) pool.emplace_back(fill_costs, n * k / threads, n * (k + 1) / threads);
  for (std::thread& t : pool) t.join();
  return tr;
}

// The default policy (FingerProblem::greedy_action: to the noise-free target, then tension steps
// off and back), which is proper: it ends at the target's goal test with a probability p > 0 per
// visit; where it would leave the box, any move inside.
void LatticeMdp::default_policy(const FingerProblem& prob, const Transitions& tr) {
  const size_t n = tr.go_on.size();
  policy_.assign(n, -1);
  for (size_t s = 0; s < n; ++s) {
    if (tr.go_on[s] <= 0) continue;
    FingerState x;
    decode(s, x);
    int a = prob.greedy_action(x);
    if (a < 0 || tr.next[s * na_ + a] < 0) {
      for (a = 0; a < na_ && tr.next[s * na_ + a] < 0; ++a) {
      }
    }
    policy_[s] = static_cast<int8_t>(a < na_ ? a : -1);
  }
}

// Transitions are deterministic but for the end, so a policy's graph is a set of chains into
// cycles, evaluated exactly: on a cycle, W = (its cost to go around, discounted by the chance of
// going on) / (1 − the chance of going round unended); back along each chain from there.
void LatticeMdp::evaluate(const Transitions& tr) {
  const std::vector<double>& cost = tr.cost;
  const std::vector<int32_t>& next = tr.next;
  const std::vector<double>& go_on = tr.go_on;
  const size_t n = go_on.size();
  std::vector<int> mark(n, 0);  // 0 unvisited, 1 on the current chain, 2 done
  std::vector<size_t> chain;
  for (size_t s0 = 0; s0 < n; ++s0) {
    chain.clear();
    size_t s = s0;
    while (mark[s] == 0) {
      if (go_on[s] <= 0 || policy_[s] < 0) {  // a sure goal (or a dead end, never chosen)
        w_[s] = go_on[s] <= 0 ? 0.0 : std::numeric_limits<double>::infinity();
        mark[s] = 2;
        break;
      }
      mark[s] = 1;
      chain.push_back(s);
      s = static_cast<size_t>(next[s * na_ + policy_[s]]);
    }
    if (mark[s] == 1) {  // the chain closed a cycle at s
      double c = 0, keep = 1;
      size_t u = s;
      do {
        c += keep * cost[u * na_ + policy_[u]];
        keep *= go_on[u];
        u = static_cast<size_t>(next[u * na_ + policy_[u]]);
      } while (u != s);
      w_[s] = keep < 1 ? c / (1 - keep) : std::numeric_limits<double>::infinity();
      mark[s] = 2;
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      if (mark[*it] == 2) continue;
      const size_t y = static_cast<size_t>(next[*it * na_ + policy_[*it]]);
      w_[*it] = cost[*it * na_ + policy_[*it]] + go_on[*it] * w_[y];
      mark[*it] = 2;
    }
  }
}

// Switches only where another action is better by more than the tolerance.
bool LatticeMdp::improve(const Transitions& tr, double tolerance_nmm) {
  bool changed = false;
  for (size_t s = 0; s < tr.go_on.size(); ++s) {
    if (tr.go_on[s] <= 0) continue;
    const double current = policy_[s] >= 0 ? w_[s] : std::numeric_limits<double>::infinity();
    double best = current;
    int8_t arg = policy_[s];
    for (int a = 0; a < na_; ++a) {
      const int32_t y = tr.next[s * na_ + a];
      if (y < 0) continue;
      const double v = tr.cost[s * na_ + a] + tr.go_on[s] * w_[static_cast<size_t>(y)];
      if (v < best - tolerance_nmm) best = v, arg = static_cast<int8_t>(a);
    }
    if (arg != policy_[s]) policy_[s] = arg, changed = true;
  }
  return changed;
}

// Policy iteration from the default policy. (Value iteration from W = 0 crept up by the 1e-6 step
// cost per sweep around Eq. 2's free cycles.)
void require_eq1_for_lattice_mdp(const Scenario& s) {
  if (!nominal_belief(s).finger.statics.any()) return;
  throw ScenarioError(s.source, "belief.model",
                      std::string("expected eq1 for the lattice MDP (its expected step costs are Eq. 1's closed forms), got ") +
                          to_string(s.belief.model) + (s.belief.model == BeliefModel::automatic
                                                           ? " (the plant's stiffening, sealing or gravity in air make it plant)"
                                                           : ""));
}

LatticeMdp::LatticeMdp(const FingerProblem& prob, const LatticeMdpOptions& o)
    : nk_(prob.knuckles()), na_(prob.num_actions()) {
  // Its transition costs are the closed-form expectations of Eq. 1 (expected_cost.h), which the
  // balance with the plant's terms does not have: refused rather than answered in the wrong model.
  if (prob.has_statics())
    throw std::invalid_argument("the lattice MDP takes Eq. 1's closed-form expected costs, not the plant's balance "
                                "(belief.model: plant): set belief.model: eq1 for it");
  const size_t n = box(prob, o, np_, nt_);
  if (n == 0) return;
  const Transitions tr = transitions(prob, o, n);
  w_.assign(n, 0.0);
  default_policy(prob, tr);
  for (iterations_ = 1; iterations_ <= o.max_iterations; ++iterations_) {
    evaluate(tr);
    if (!improve(tr, o.tolerance_nmm)) break;
  }
  if (iterations_ > o.max_iterations)
    throw std::runtime_error("lattice MDP: policy iteration did not converge in " + std::to_string(o.max_iterations) +
                             " iterations");
  // The start: Δθ = 0 for sure, so its goal test is certain and its first step unconditioned.
  const int64_t s0 = index(prob.start().p, prob.start().t);
  start_value_ = tr.go_on[static_cast<size_t>(s0)] > 0 ? w_[static_cast<size_t>(s0)] : 0.0;
  solved_ = true;
}

size_t LatticeMdp::box(const FingerProblem& prob, const LatticeMdpOptions& o, JointIndices& np, int& nt) {
  const FingerProblem::Target& target = prob.target();
  if (!target.exists) return 0;
  size_t n = 1;
  np = JointIndices{};
  for (int j = 0; j < prob.knuckles(); ++j) {
    np[j] = std::min(prob.pressure_steps(j), target.p[j] + o.pressure_margin) + 1;
    n *= static_cast<size_t>(np[j]);
  }
  nt = std::min(prob.tension_steps(), target.t + o.tension_margin) + 1;
  return n * static_cast<size_t>(nt);
}

size_t LatticeMdp::box_states(const FingerProblem& prob, const LatticeMdpOptions& o) {
  JointIndices np;
  int nt;
  return box(prob, o, np, nt);
}

int64_t LatticeMdp::index(const JointIndices& p, int t) const {
  int64_t i = 0;
  for (int j = 0; j < nk_; ++j) {
    if (p[j] < 0 || p[j] >= np_[j]) return -1;
    i = i * np_[j] + p[j];
  }
  if (t < 0 || t >= nt_) return -1;
  return i * nt_ + t;
}

double LatticeMdp::value(const JointIndices& p, int t) const {
  const int64_t i = solved_ ? index(p, t) : -1;
  return i < 0 ? std::numeric_limits<double>::infinity() : w_[static_cast<size_t>(i)];
}

double LatticeMdp::advantage(const FingerProblem& prob, const FingerState& x, int a) const {
  if (!solved_ || index(x.p, x.t) < 0) return std::numeric_limits<double>::infinity();  // off the box
  const int b = action(x.p, x.t);
  if (b < 0 || a == b) return 0.0;  // a sure goal (the run has ended) or the policy's own action
  auto q = [&](int u) {
    const FingerState y = prob.apply(x, u);
    return expected_step_cost_seen(prob, x, u) + value(y.p, y.t);
  };
  return q(a) - q(b);
}

int LatticeMdp::action(const JointIndices& p, int t) const {
  const int64_t i = solved_ ? index(p, t) : -1;
  return i < 0 ? -1 : policy_[static_cast<size_t>(i)];
}

SearchStats LatticeMdpPolicy::choose(const FingerProblem&, const FingerState& root, int, const Deadline&) {
  SearchStats st;
  st.action = mdp_.action(root.p, root.t);
  return st;
}

double advantage_excess(const FingerProblem& prob, const LatticeMdp& mdp, const PlanResult& run) {
  double sum = 0;
  for (size_t i = 1; i < run.trace.size(); ++i) {
    const TraceRow& at = run.trace[i - 1];
    JointIndices p{};
    for (int j = 0; j < prob.knuckles(); ++j) p[j] = static_cast<int>(std::lround(at.p_psi[j] / prob.pressure_step_psi()));
    const int t = static_cast<int>(std::lround(at.t_n / prob.tension_step_n()));
    // The angles as the run saw them, which its step costs are charged on (the reference knows no
    // sensor noise: with plant.sensor_noise_deg > 0 this is no estimate of anything).
    sum += mdp.advantage(prob, prob.observed(p, t, at.theta_rad), run.trace[i].action);
  }
  return sum;
}

}  // namespace knuckle
