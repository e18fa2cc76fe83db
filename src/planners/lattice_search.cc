#include "knuckle/planners/lattice_search.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <optional>
#include <queue>
#include <tuple>
#include <stdexcept>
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
// `extra` bytes a state on top: the plant's balance kept per lattice point (about 100 B a point).
void check_memory(const Scenario& s, size_t n, double extra = 0) {
  const double bytes = static_cast<double>(n) * (sizeof(double) + sizeof(int8_t) + 1.0 / 8 + extra);
  const double physical = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (physical > 0 && bytes > 0.5 * physical) {
    char b[200];
    std::snprintf(b, sizeof b, "the exact search would need about %.1f GiB for %.3g lattice states; this machine has %.1f GiB: take larger steps",
                  bytes / (1u << 30), static_cast<double>(n), physical / (1u << 30));
    throw ScenarioError(s.source, "problem.pressure_step_psi", b);
  }
}

// Every available action's successor from the settled state `st` reached at cost `d`: relax(a,
// successor's key, its cost by this way) — the step both searches take.
template <class Relax>
void expand(const FingerProblem& prob, const FingerState& st, double d, Relax&& relax) {
  for (int a = 0; a < prob.num_actions(); ++a) {
    if (!prob.available(st, a)) continue;
    StepCost c;
    const FingerState nx = prob.step_ideal(st, a, c);
    relax(a, nx, prob.key(nx), d + c.positive_work);
  }
}

// The actions of the best path, walked back from the goal by undoing each state's `via(id)`.
template <class Via>
std::vector<int> walk_back(const Lattice& lattice, uint64_t goal_id, uint64_t start_id, Via&& via) {
  std::vector<int> actions;
  for (uint64_t id = goal_id; id != start_id;) {
    const int a = via(id);
    actions.push_back(a);
    StepCost unused;
    id = lattice.prob.key(lattice.prob.step_ideal(lattice.decode(id), reverse_of(a), unused));
  }
  return std::vector<int>(actions.rbegin(), actions.rend());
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
    expand(prob, st, d, [&](int a, const FingerState&, uint64_t nid, double nd) {
      if (nd < dist[nid]) {
        dist[nid] = nd;
        via[nid] = static_cast<int8_t>(a);
        open.push({nd, nid});
      }
    });
  }
  if (goal_id < 0) return std::nullopt;
  return walk_back(lattice, static_cast<uint64_t>(goal_id), start_id, [&](uint64_t id) { return via[id]; });
}

// The lower bound A* is guided by (lattice_search.h): the least pressure index of each knuckle and
// the least tension index over the goal points, and the work of climbing to them.
struct WorkBound {
  explicit WorkBound(const FingerProblem& prob) : gamma_dp2(prob.gamma() * prob.pressure_step_psi() * prob.pressure_step_psi()) {
    const FingerParams& f = prob.finger();
    const int n = prob.knuckles();
    lo.fill(std::numeric_limits<int>::max());
    t_lo = std::numeric_limits<int>::max();
    double inv_k = 0;  // Σ_j r_j² / K_max,j
    const Joints k_max = prob.stiffness(top(prob));
    for (int j = 0; j < n; ++j) inv_k += f.moment_arm_mm[j] * f.moment_arm_mm[j] / k_max[j];
    tendon_step = prob.tension_step_n() * prob.tension_step_n() * inv_k;
    knuckles = n;
    // Under the plant's terms the bound's Eq. 1 reasoning does not hold (the weight bends the
    // finger at T = 0 and the stiffening changes the tension a joint needs): no bound, so A* is
    // Dijkstra there, still exact.
    if (prob.has_statics()) return;
    for (int t = 0; t <= prob.tension_steps(); ++t) {
      JointIndices first{};
      bool all = true;
      for (int j = 0; j < n && all; ++j) {
        first[j] = -1;
        for (int i = 0; i <= prob.pressure_steps(j) && first[j] < 0; ++i) {
          JointIndices p{};
          p[j] = i;
          const double d = f.moment_arm_mm[j] * t * prob.tension_step_n() / prob.stiffness(FingerState{p, t, {}})[j];
          if (std::fabs(f.neutral_rad[j] + d - prob.goal().angles_rad[j]) <= prob.goal().tolerance_rad) first[j] = i;
        }
        all = first[j] >= 0;
      }
      if (!all) continue;
      t_lo = std::min(t_lo, t);
      for (int j = 0; j < n; ++j) lo[j] = std::min(lo[j], first[j]);
    }
  }
  static FingerState top(const FingerProblem& prob) {
    FingerState x;
    for (int j = 0; j < prob.knuckles(); ++j) x.p[j] = prob.pressure_steps(j);
    return x;
  }
  double operator()(const FingerState& x) const {
    if (t_lo == std::numeric_limits<int>::max()) return 0;  // no goal point: nothing to bound
    double h = 0;
    // Raising a pump from index i to i + 1 costs γ ΔP² i: from p up to lo, Σ_{i=p}^{lo−1} i.
    for (int j = 0; j < knuckles; ++j)
      if (x.p[j] < lo[j]) h += gamma_dp2 * (0.5 * lo[j] * (lo[j] - 1.0) - 0.5 * x.p[j] * (x.p[j] - 1.0));
    if (x.t < t_lo) h += tendon_step * (0.5 * t_lo * (t_lo - 1.0) - 0.5 * x.t * (x.t - 1.0));
    return h;
  }
  JointIndices lo{};
  int t_lo = 0, knuckles = 0;
  double gamma_dp2 = 0, tendon_step = 0;
};

// The states A* reached, by lattice id: open addressing with linear probing in a power-of-two
// table kept at most three quarters full, one flat array of 16-byte slots (the id, the action that
// reached the state and whether it is settled packed in one word beside the cost so far): no
// allocation per state, and memory following the states reached, not the lattice (which may be far
// too large to hold).
class ReachedStates {
 public:
  static constexpr uint64_t kMaxId = (uint64_t{1} << 56) - 2;  // the largest lattice id a slot holds
  struct Slot {
    uint64_t word = kEmpty;  // bits 0–55 the id, 56–59 via + 1, 60 settled
    double g = std::numeric_limits<double>::infinity();
    int via() const { return static_cast<int>((word >> 56) & 0xF) - 1; }
    void set_via(int a) { word = (word & ~(uint64_t{0xF} << 56)) | (static_cast<uint64_t>(a + 1) << 56); }
    bool settled() const { return (word >> 60) & 1; }
    void settle() { word |= uint64_t{1} << 60; }
  };
  static_assert(kMaxActions <= 14, "a slot keeps via + 1 in 4 bits");
  static_assert(kMaxKeyedStates < static_cast<double>(kMaxId), "a validated lattice's ids fit a slot's 56 bits");
  ReachedStates() { rehash(size_t{1} << 16); }
  // The slot of `id`, a fresh one if it was not reached yet. Valid until the next new id.
  Slot& operator[](uint64_t id) {
    size_t i = find(id);
    if (id_of(slots_[i]) == id) return slots_[i];
    if (4 * (count_ + 1) > 3 * slots_.size()) {
      rehash(2 * slots_.size());
      i = find(id);
    }
    slots_[i].word = id;
    ++count_;
    return slots_[i];
  }
  const Slot& at(uint64_t id) const {
    const size_t i = find(id);
    if (id_of(slots_[i]) != id) throw std::logic_error("A*: a state on the best path was never reached");
    return slots_[i];
  }
  size_t size() const { return count_; }
  // Start loading the slot where `id` would be (a hint: the successors' slots are loaded together,
  // their cache misses overlapping, before the search reads them one by one).
  void prefetch(uint64_t id) const { __builtin_prefetch(&slots_[home(id)]); }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};  // its id bits are kMaxId + 1: no lattice id
  static uint64_t id_of(const Slot& x) { return x.word & ((uint64_t{1} << 56) - 1); }
  size_t home(uint64_t id) const { return static_cast<size_t>((id * 0x9E3779B97F4A7C15ull) >> shift_); }  // Fibonacci hashing
  // The slot holding `id`, or the empty slot where it belongs.
  size_t find(uint64_t id) const {
    const size_t mask = slots_.size() - 1;
    size_t i = home(id);
    while (id_of(slots_[i]) != id && slots_[i].word != kEmpty) i = (i + 1) & mask;
    return i;
  }
  void rehash(size_t capacity) {
    std::vector<Slot> old(capacity);
    old.swap(slots_);
    shift_ = 64 - __builtin_ctzll(capacity);
    for (const Slot& x : old)
      if (x.word != kEmpty) slots_[find(id_of(x))] = x;
  }
  std::vector<Slot> slots_;
  size_t count_ = 0;
  int shift_ = 64;
};

// A* on positive work with WorkBound, over the states it reaches (ReachedStates): exact, as the
// bound is consistent. Refuses (ScenarioError) beyond `max_states` states reached.
std::optional<std::vector<int>> cheapest_path_astar(const Scenario& s, const Lattice& lattice, const FingerState& start,
                                                    long& settled, size_t max_states) {
  const FingerProblem& prob = lattice.prob;
  const WorkBound h(prob);
  ReachedStates seen;
  using Item = std::tuple<double, double, uint64_t>;  // f = g + h, g, state
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const uint64_t start_id = prob.key(start);
  seen[start_id].g = 0;
  open.push({h(start), 0.0, start_id});
  int64_t goal_id = -1;
  while (!open.empty()) {
    const auto [f, g, id] = open.top();
    open.pop();
    ReachedStates::Slot& e = seen[id];
    if (e.settled() || g > e.g) continue;
    e.settle();
    ++settled;
    const FingerState st = lattice.decode(id);
    if (prob.is_goal(st)) {
      goal_id = static_cast<int64_t>(id);
      break;
    }
    for (int a = 0; a < prob.num_actions(); ++a)
      if (prob.available(st, a)) seen.prefetch(prob.successor_key(st, a));
    expand(prob, st, g, [&](int a, const FingerState& nx, uint64_t nid, double ng) {
      ReachedStates::Slot& n = seen[nid];
      if (ng < n.g) {
        n.g = ng;
        n.set_via(a);
        open.push({ng + h(nx), ng, nid});
      }
    });
    if (seen.size() > max_states) {
      char b[240];
      std::snprintf(b, sizeof b, "the exact search (A*) reached more than %.3g states of this %.3g-state lattice "
                    "without settling a goal point: take larger steps", static_cast<double>(max_states), lattice.size_d);
      throw ScenarioError(s.source, "problem.pressure_step_psi", b);
    }
  }
  if (goal_id < 0) return std::nullopt;
  return walk_back(lattice, static_cast<uint64_t>(goal_id), start_id, [&](uint64_t id) { return seen.at(id).via(); });
}

// The most states A* may hold: about 50 bytes each in its table (16-byte slots, at most three
// quarters full, twice that while it grows) and its queue.
constexpr size_t kMaxAstarStates = 40000000;

}  // namespace

double remaining_work_bound(const FingerProblem& prob, const FingerState& x) { return WorkBound(prob)(x); }

PlanResult plan_optimal(const Scenario& s, ExactSearch how) {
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
  const bool astar = how == ExactSearch::astar || (how == ExactSearch::automatic && lattice.size_d > kMaxLatticeStates);
  if (!astar && lattice.size_d > kMaxLatticeStates) {
    char b[240];
    std::snprintf(b, sizeof b, "Dijkstra holds at most %.3g lattice states; this lattice has %.3g (%d knuckles): "
                  "take larger steps, or A*", kMaxLatticeStates, lattice.size_d, prob.knuckles());
    throw ScenarioError(s.source, "problem.pressure_step_psi", b);
  }
  // Under the plant's balance every state reached also keeps its solved angles (FingerProblem's table).
  constexpr double kBalanceBytes = 100;
  if (!astar) check_memory(s, lattice.size, prob.has_statics() ? kBalanceBytes : 0);
  const size_t max_states = prob.has_statics() ? kMaxAstarStates / 3 : kMaxAstarStates;
  const std::optional<std::vector<int>> actions =
      astar ? cheapest_path_astar(s, lattice, start, r.iterations, max_states) : cheapest_path(lattice, start, r.iterations);
  if (astar) r.method = "optimal-astar";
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

PlanResult plan_optimal_for(const Scenario& s, const Joints& factors, ExactSearch how) {
  Scenario as_it_is = s;
  as_it_is.finger = with_stiffness_factors(s.finger, factors);
  PlanResult r = plan_optimal(as_it_is, how);
  r.method = "oracle";
  return r;
}

PlanResult plan_oracle(const Scenario& s, Joints* factors, ExactSearch how) {
  const Joints f = episode_stiffness_factors(s.finger.sigma, Rng::derive(s.planner.seed, streams::kQuasiStaticWorld),
                                             s.finger.knuckles());
  if (factors) *factors = f;
  return plan_optimal_for(s, f, how);
}

}  // namespace knuckle
