// The reference for per-action stiffness noise: the lattice MDP solved exactly (by
// policy iteration; value iteration from zero crept up by the tie-breaking step cost per sweep
// around Eq. 2's free cycles), its policy executed in the same world with the same seeds as the planner.
//
// The MDP. A policy picks one action per lattice point: it is the best *angle-blind* policy, not
// the optimum of the noisy problem. With the stiffness redrawn on every step the observed angles
// only change the cost of the next step, but they do change it (through Δθ at x), and a policy that
// looks at them (the MCTS does: its root is the observed state) can do better; an angle-aware
// reference would take the min over actions per quadrature node of g (W(x') does not depend on g). On
// arriving at a point x the goal test passes with the closed-form probability p(x)
// (FingerProblem::goal_probability); otherwise the run goes on. The cost of a step from x to x'
// depends on the factor f drawn at x (through the observed Δθ = Δθ_ideal / f) and the factor f'
// drawn at x' (through K'), both (1 + σ ε), independent per joint. With W(x) the expected cost to
// go on arriving at x, before its goal test,
//     W(x) = min_a  E[c(x, a) · 1{goal test failed at x}] + (1 − p(x)) W(x')
// which is exact for this policy class: the cost after x' depends on f' only through the test at
// x', whose event is the one W(x') conditions on. The expected cost from the start (P = 0, T = 0,
// Δθ = 0 for sure) is min_a c(start, a) + W(x').
//
// The expected step cost, positive work (never negative, so the MDP is a stochastic shortest
// path): the pumps' part is deterministic. The tendon's sum X = Σ_j (r_j T' g_j d_j − K'_j f'_j
// d_j² g_j²) (g_j = 1 / f_j, d_j = r_j T / K_j the ideal deflection at x) is Gaussian given g, so
// E[max(0, X) | g] = μ Φ(μ/s) + s φ(μ/s) in closed form; g is integrated by Gauss–Hermite
// quadrature per joint, and the part where the goal test passed at x is subtracted by
// Gauss–Legendre on each joint's band. f' is not floored at 0.05 (for σ ≤ 0.2 the floor carries
// less than 1e-6 of the mass); f is, at the quadrature nodes. So σ ≤ 0.2 (refused above).
// Size: about 120 bytes and, here, 45 µs per box state; more than kMaxBoxStates are refused.
//
// The lattice is cut to a box around the noise-free target (FingerProblem::target): each pressure
// at most `pressure_margin` steps above the target's, the tension at most `tension_margin` above
// its. Actions leaving the box are not allowed, so the value is exact for the boxed MDP, an upper
// bound on the whole lattice's; the tests check that a larger box gives the same value. A tiny
// cost per step (1e-6 N·mm) breaks the ties of Eq. 2's free steps, so the policy never cycles.
#pragma once

#include <cstdint>
#include <vector>

#include "knuckle/problem/expected_cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/planners/planner.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

constexpr size_t kMaxBoxStates = 2'000'000;  // about 0.25 GiB and 1.5 min on this machine
constexpr double kMaxSigma = 0.2;            // where the quadrature's model holds (above)

struct LatticeMdpOptions {
  // The box: at σ = 0.10 margins of 2 / 10 already give the value of 6 / 30 (tested at 3 / 15).
  int pressure_margin = 3;   // pressure steps above the target's, per knuckle
  int tension_margin = 15;   // tension steps above the target's
  // Quadrature: at σ = 0.10, 6 and 10 nodes give the pinch's value within 0.002 N·mm of 189.49.
  int nodes = 6;             // Gauss–Hermite nodes per joint
  int band_nodes = 4;        // Gauss–Legendre nodes per joint on its goal band
  int threads = 0;           // for the step costs (0: the machine's cores); the result is the same
  double tolerance_nmm = 1e-9;  // a state's action changes only for a gain above this
  int max_iterations = 1000;    // of policy iteration (it stops when no action changes)
};

// The MDP's step costs with its quadrature options (expected_cost.h has the rest).
inline double expected_step_cost(const FingerProblem& prob, const FingerState& x, int a, bool unconditioned,
                                 const LatticeMdpOptions& o) {
  return expected_step_cost(prob, x, a, unconditioned, ExpectedCostQuadrature{o.nodes, o.band_nodes});
}

// Refuses (ScenarioError naming belief.model) a scenario whose planner model is the plant's
// balance: the MDP's transition costs are Eq. 1's closed-form expectations. Every caller that
// builds a LatticeMdp from a scenario asks this first; the constructor refuses such a problem too.
void require_eq1_for_lattice_mdp(const Scenario& s);

class LatticeMdp {
 public:
  // Solves the MDP of `prob` (its σ and goal). If the lattice holds no goal, solved() is false.
  // Throws std::runtime_error if policy iteration has not converged in o.max_iterations.
  explicit LatticeMdp(const FingerProblem& prob, const LatticeMdpOptions& o = {});
  // The number of states of the box the MDP of `prob` would be solved on (0: no goal).
  static size_t box_states(const FingerProblem& prob, const LatticeMdpOptions& o = {});

  bool solved() const { return solved_; }
  // The policy's action at a lattice point of the box (−1 outside the box or at none).
  int action(const JointIndices& p, int t) const;
  // Expected positive work from the start under the optimal policy, N·mm.
  double start_value() const { return start_value_; }
  // W of a lattice point of the box: the expected cost to go on arriving there, before its goal
  // test (infinity outside the box).
  double value(const JointIndices& p, int t) const;
  // The advantage of `a` over the policy's action at an observed state x whose goal test failed:
  // Q(x, a) − Q(x, π(x)) with Q(x, a) = expected_step_cost_seen(x, a) + W(x'). The policy's value
  // from x is Q(x, π(x)) exactly (the future depends on x's deflection only through the next step's
  // cost), so by the performance-difference identity any policy's expected cost, angle-aware or not,
  // is start_value() + E[Σ over its steps of this advantage]. Infinite if x or x' is off the box. (W
  // carries the MDP's 1e-6 N·mm tie-breaker per step, the seen costs do not: ~1e-4 N·mm a run.)
  double advantage(const FingerProblem& prob, const FingerState& x, int a) const;
  int iterations() const { return iterations_; }  // policy iterations done
  size_t states() const { return w_.size(); }

 private:
  int64_t index(const JointIndices& p, int t) const;
  // The box's size per knuckle and in tension, and its states (0: no goal on the lattice).
  static size_t box(const FingerProblem& prob, const LatticeMdpOptions& o, JointIndices& np, int& nt);
  // The box state numbered s (its controls; its angles left as they are).
  void decode(size_t s, FingerState& x) const;
  // The solve's steps (lattice_mdp.cc): the tables of the transitions, the default policy, one
  // policy evaluation, one improvement (false: the policy stood).
  struct Transitions;
  Transitions transitions(const FingerProblem& prob, const LatticeMdpOptions& o, size_t n) const;
  void default_policy(const FingerProblem& prob, const Transitions& tr);
  void evaluate(const Transitions& tr);
  bool improve(const Transitions& tr, double tolerance_nmm);

  bool solved_ = false;
  int nk_ = 0;         // knuckles
  int na_ = 0;         // actions per state (the tables' stride)
  JointIndices np_{};  // box size per knuckle (indices 0 … np − 1)
  int nt_ = 0;
  std::vector<double> w_;        // W per box state
  std::vector<int8_t> policy_;  // action per box state
  double start_value_ = 0;
  int iterations_ = 0;
};

// The MDP's policy as a planner, for run_loop in any world (the MuJoCo episode's too: `knuckle
// sweep`'s per-action reference): a table lookup at the root's lattice point, which never
// looks at the angles (the goal test is the loop's). `mdp` must outlive it.
class LatticeMdpPolicy final : public Planner {
 public:
  explicit LatticeMdpPolicy(const LatticeMdp& mdp) : mdp_(mdp) {}
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) override;

 private:
  const LatticeMdp& mdp_;
};

// A run's Σ over its steps of mdp.advantage (the trace's lattice points and observed angles; `prob`
// the MDP's problem). Its mean over seeds estimates E[cost] − the reference's expected cost without
// the spread of the run's length (docs/DESIGN.md §6): the ratio 1 + mean / start_value() is what
// `knuckle bench` prints beside the ratio of the sample means. Infinite if a step left the box.
double advantage_excess(const FingerProblem& prob, const LatticeMdp& mdp, const PlanResult& run);

}  // namespace knuckle
