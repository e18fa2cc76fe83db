#include "knuckle/planners/lattice_search.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <optional>
#include <queue>
#include <vector>

#include "knuckle/problem/finger_problem.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {

namespace {

// The lattice of the controls: every (p_1, …, p_N, t), numbered as FingerProblem::key numbers them.
struct Lattice {
  explicit Lattice(const FingerProblem& prob) : prob(prob), nt(prob.tension_steps() + 1) {
    double states = nt;
    for (int j = 0; j < prob.knuckles(); ++j) states *= prob.pressure_steps(j) + 1;
    size = static_cast<size_t>(std::min(states, 1e18));
    size_d = states;
  }
  // The state of lattice point `id`, its angles Eq. 1's without noise.
  FingerState decode(uint64_t id) const {
    FingerState st;
    st.t = static_cast<int>(id % static_cast<uint64_t>(nt));
    id /= static_cast<uint64_t>(nt);
    for (int j = prob.knuckles() - 1; j > 0; --j) {
      const uint64_t np = static_cast<uint64_t>(prob.pressure_steps(j) + 1);
      st.p[j] = static_cast<int>(id % np);
      id /= np;
    }
    st.p[0] = static_cast<int>(id);
    st.dtheta = prob.ideal_dtheta(st.p, st.t);
    return st;
  }
  const FingerProblem& prob;
  const int nt;
  size_t size;
  double size_d;  // the same, as a double (a lattice too large to count in memory)
};

// What the search's arrays take (the open list comes on top, a fraction of it): refuse before
// allocating what the machine does not have, rather than die of bad_alloc halfway.
void check_memory(const Scenario& s, size_t n) {
  const double bytes = static_cast<double>(n) * (sizeof(double) + sizeof(int8_t) + 1.0 / 8);
  const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (physical > 0 && bytes > 0.5 * physical) {
    char b[200];
    std::snprintf(b, sizeof b, "the exact search would need about %.1f GiB for %.3g lattice states; this machine has %.1f GiB: take larger steps",
                  bytes / (1u << 30), static_cast<double>(n), physical / (1u << 30));
    throw ScenarioError(s.source, "problem.pressure_step_psi", b);
  }
}

// Dijkstra on positive work from `start` to the first goal point settled. The actions of the
// cheapest path in order, or none if no goal point is reached; counts the settled states in
// `settled`.
std::optional<std::vector<int>> cheapest_path(const Lattice& lattice, const FingerState& start, long& settled) {
  const FingerProblem& prob = lattice.prob;
  const size_t n = lattice.size;
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int8_t> via(n, -1);  // action that reached the state on its best path
  std::vector<bool> done(n, false);
  using Item = std::pair<double, uint64_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const uint64_t start_id = prob.key(start);
  dist[start_id] = 0;
  open.push({0.0, start_id});
  int64_t goal_id = -1;
  while (!open.empty()) {
    const auto [d, id] = open.top();
    open.pop();
    if (done[id]) continue;
    done[id] = true;
    ++settled;
    const FingerState st = lattice.decode(id);
    if (prob.is_goal(st)) {
      goal_id = static_cast<int64_t>(id);
      break;
    }
    for (int a = 0; a < prob.num_actions(); ++a) {
      if (!prob.available(st, a)) continue;
      StepCost c;
      const FingerState nx = prob.step_ideal(st, a, c);
      const uint64_t nid = prob.key(nx);
      const double nd = d + c.positive_work;
      if (nd < dist[nid]) {
        dist[nid] = nd;
        via[nid] = static_cast<int8_t>(a);
        open.push({nd, nid});
      }
    }
  }
  if (goal_id < 0) return std::nullopt;
  // Walk the best path back from the goal.
  std::vector<int> actions;
  for (uint64_t id = static_cast<uint64_t>(goal_id); id != start_id;) {
    const int a = via[id];
    actions.push_back(a);
    FingerState st = lattice.decode(id);
    const int rev = reverse_of(a);
    StepCost unused;
    id = prob.key(prob.step_ideal(st, rev, unused));
  }
  return std::vector<int>(actions.rbegin(), actions.rend());
}

}  // namespace

PlanResult plan_optimal(const Scenario& s) {
  const auto t0 = std::chrono::steady_clock::now();
  const FingerProblem prob(nominal_belief(s));
  const FingerState start = prob.start();
  PlanResult r = begin_result("optimal", prob, start);
  r.reason = unreachable_reason(prob);
  if (!r.reason.empty()) {
    r.status = PlanStatus::unreachable;
    return r;
  }
  const Lattice lattice(prob);
  if (lattice.size_d > kMaxLatticeStates) {
    char b[240];
    std::snprintf(b, sizeof b, "the exact search holds at most %.3g lattice states; this lattice has %.3g (%d knuckles): "
                  "take larger steps", kMaxLatticeStates, lattice.size_d, prob.knuckles());
    throw ScenarioError(s.source, "problem.pressure_step_psi", b);
  }
  check_memory(s, lattice.size);
  const std::optional<std::vector<int>> actions = cheapest_path(lattice, start, r.iterations);
  if (!actions) {  // cannot happen when the target exists; kept as a clear verdict
    r.status = PlanStatus::unreachable;
    r.reason = "no goal state on the lattice";
    return r;
  }
  // Replay the path forward to fill the trace with both costs.
  FingerState st = start;
  for (const int a : *actions) {
    StepCost c;
    st = prob.step_ideal(st, a, c);
    record_step(r, prob, st, a, c, 0.0);
  }
  r.status = PlanStatus::reached;
  r.planning_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

PlanResult plan_optimal_for(const Scenario& s, const Joints& factors) {
  Scenario as_it_is = s;
  as_it_is.finger = with_stiffness_factors(s.finger, factors);
  PlanResult r = plan_optimal(as_it_is);
  r.method = "oracle";
  return r;
}

PlanResult plan_oracle(const Scenario& s, Joints* factors) {
  const Joints f = episode_stiffness_factors(s.finger.sigma, Rng::derive(s.planner.seed, streams::kQuasiStaticWorld),
                                             s.finger.knuckles());
  if (factors) *factors = f;
  return plan_optimal_for(s, f);
}

}  // namespace knuckle
