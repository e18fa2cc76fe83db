#include "knuckle/planners/mcts_planner.h"

#include <algorithm>
#include <cstdio>

#include "knuckle/model/quasi_static.h"
#include "knuckle/planners/root_sampling.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {
namespace {

bool is_release(int a, int knuckles) { return is_pressure_action(a, knuckles) && (a & 1); }

// ReleaseRule on a finished search: `chosen`, a pressure release, gives way to the best explored
// action that is no release if the tree values that within margin × the re-raise's cost of it.
template <class Tree>
int keep_pressure(const Tree& tree, const FingerProblem& prob, const FingerState& root, int chosen,
                  const std::vector<uint64_t>& closed, double margin) {
  if (margin <= 0 || !is_release(chosen, prob.knuckles())) return chosen;
  const auto* node = tree.find(prob.key(root));
  if (!node || node->edges[chosen].n == 0) return chosen;
  StepCost there, back;  // noise-free both ways: the reading at the root plays no part
  prob.step_ideal(prob.step_ideal(root, chosen, there), reverse_of(chosen), back);
  int best = -1;
  double best_q = INFINITY;
  for (int a = 0; a < prob.num_actions(); ++a) {
    if (is_release(a, prob.knuckles()) || !prob.available(root, a) || node->edges[a].n == 0) continue;
    if (std::find(closed.begin(), closed.end(), prob.successor_key(root, a)) != closed.end()) continue;
    const double v = tree.q(*node, a);
    if (v < best_q) best_q = v, best = a;
  }
  return best >= 0 && best_q <= tree.q(*node, chosen) + margin * back.of(prob.cost_mode()) ? best : chosen;
}

}  // namespace

MctsPlanner::MctsPlanner(const MctsSettings& settings, uint64_t seed, bool reuse_tree, ProbeRule probe,
                         ConsistencyRule consistency, int root_particles, ReleaseRule release)
    : settings_(settings), seed_(seed), reuse_(reuse_tree), probe_(probe), consistency_(consistency),
      root_particles_(root_particles), release_(release) {}

MctsPlanner::MctsPlanner(const PlannerParams& p, const Estimator& estimator, bool noisy_readings, bool redrawn_per_action)
    : MctsPlanner(p.mcts, p.seed, /*reuse_tree=*/!estimator.corrects(), {p.probe_sd, p.probe_tension_n}, {p.undo_surprise_deg * M_PI / 180},
                  p.experimental.root_particles, {noisy_readings && estimator.corrects() ? p.release_margin : 0}) {
  break_cycles_ = !noisy_readings && !redrawn_per_action;
}

void MctsPlanner::outcome(const Joints& predicted_rad, const Joints& seen_rad) {
  surprise_rad_ = (seen_rad - predicted_rad).cwiseAbs().maxCoeff();
}

SearchStats MctsPlanner::choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) {
  const uint64_t key = prob.key(root);
  if (step == 0) closed_.clear(), last_action_ = -1, surprise_rad_ = INFINITY, probing_ = true, held_roots_.clear(), taken_.clear();
  if (prob.revisit_is_useless(root) && std::find(closed_.begin(), closed_.end(), key) == closed_.end())
    closed_.push_back(key);
  // The probe (ProbeRule): T+ before any pressure while the stiffness is uncertain. It opens the run
  // and ends for good at the first step a search chooses (a later return to P = 0 is no probe).
  const bool unpressurised = root.p == JointIndices{};
  const bool probed_last = probing_ && last_action_ >= 0;  // the probe chose the previous step
  probing_ = probing_ && probe_.sd > 0 && unpressurised && prob.stiffness_sd().maxCoeff() > probe_.sd &&
             prob.available(root, prob.t_up()) && prob.tension_n(prob.apply(root, prob.t_up())) <= probe_.tension_n + 1e-9;
  if (probing_) {
    SearchStats st;
    st.action = last_action_ = prob.t_up();
    st.probe = true;
    return st;
  }
  // A root the run stands on again, where the world does not redraw the stiffness, the readings are
  // exact, the belief has no transition noise and each search plans on the one corrected model (no
  // root sampling, whose particles are drawn afresh every step): the step taken from it last time
  // led back here, and a return observes what it observed (the plant settles where it settled).
  // Its successor is closed for the run, so the circle is not gone round twice: the case is a goal
  // point that the belief predicts just inside the tolerance and the plant holds just outside. The
  // last open successor of a root is never closed (the run would have no action).
  if (break_cycles_ && root_particles_ == 0 && prob.cost_mode() == CostMode::positive_work && prob.finger().sigma == 0) {
    const auto it = std::find_if(taken_.begin(), taken_.end(), [key](const auto& e) { return e.first == key; });
    if (it != taken_.end() && prob.available(root, it->second)) {
      const uint64_t next = prob.successor_key(root, it->second);
      auto is_closed = [&](uint64_t k) { return std::find(closed_.begin(), closed_.end(), k) != closed_.end(); };
      bool another = false;
      for (int a = 0; a < prob.num_actions() && !another; ++a)
        if (prob.available(root, a) && prob.successor_key(root, a) != next && !is_closed(prob.successor_key(root, a)))
          another = true;
      if (another && !is_closed(next)) closed_.push_back(next);
    }
  }
  // Nor does it undo its last step where both steps are free (at T ≤ 1 N: tension 0 ↔ 1 N, or a
  // first pressure step at zero tension): the cycle would change nothing but a redraw of a
  // deflection under r ΔT / K0 (0.6° with the defaults), no chance at a goal that far from neutral.
  std::vector<uint64_t> closed = closed_;
  if (last_action_ >= 0 && prob.available(root, reverse_of(last_action_))) {
    const FingerState back = prob.apply(root, reverse_of(last_action_));
    // Nor where the step went as its deterministic belief predicted (ConsistencyRule); a probe step
    // was chosen by no plan, so the first search after the probe may undo it.
    const bool predicted = consistency_.surprise_rad > 0 && prob.finger().sigma == 0 && !probed_last &&
                           surprise_rad_ <= consistency_.surprise_rad;
    if (prob.cost_mode() == CostMode::positive_work && (predicted || prob.is_free_reversal(back, last_action_)))
      closed.push_back(prob.key(back));
  }
  // Values within one step penalty of each other are a tie: a detour that costs only penalties
  // is what the tree cannot tell from progress (its estimates are not that exact).
  MctsSettings settings = settings_;
  if (prob.cost_mode() == CostMode::positive_work)  // the signed eq2 is left to farm, as documented
    settings.tie_tolerance = std::max(settings.tie_tolerance, prob.step_penalty());
  SearchStats st;
  int kept = -1;  // the search's choice after the release rule
  auto search = [&](auto& mcts) {
    mcts.set_closed(closed);
    st = mcts.search(root, deadline);
    kept = keep_pressure(mcts, prob, root, st.action, closed, release_.margin);
  };
  if (!reuse_ && root_particles_ > 0 && prob.stiffness_sd().maxCoeff() > 0) {
    // Root sampling: this step's particles from their own stream, the search's as without them.
    Rng draws(Rng::derive(Rng::derive(seed_, streams::kRootParticles), static_cast<uint64_t>(step)));
    const ParticleProblem particles(prob, root, root_particles_, draws);
    Mcts<ParticleProblem> mcts(particles, settings,
                               Rng::derive(seed_, streams::kEpisodePlannerBase + static_cast<uint64_t>(step)));
    search(mcts);
  } else if (!reuse_) {
    Mcts<FingerProblem> mcts(prob, settings, Rng::derive(seed_, streams::kEpisodePlannerBase + static_cast<uint64_t>(step)));
    search(mcts);
  } else {
    if (!tree_ || tree_problem_ != &prob) {
      tree_ = std::make_unique<Mcts<FingerProblem>>(prob, settings, Rng::derive(seed_, streams::kPlanner));
      tree_problem_ = &prob;
    }
    search(*tree_);
  }
  // A release held back at a root where the run already held one back stands: the hold has led
  // round in a circle (T+ and T− in turn, to the step cap, where only the release reaches the goal).
  // While the finger moves on, the hold stands: there the tree values the release and the step it
  // defers alike, and the release can still be taken later, once it is worth its re-raise.
  if (kept != st.action) {
    if (std::find(held_roots_.begin(), held_roots_.end(), key) == held_roots_.end())
      held_roots_.push_back(key), st.action = kept;
  }
  last_action_ = st.action;
  if (break_cycles_) {  // what the circle rule reads at the next return here
    const auto it = std::find_if(taken_.begin(), taken_.end(), [key](const auto& e) { return e.first == key; });
    if (it != taken_.end())
      it->second = st.action;
    else
      taken_.emplace_back(key, st.action);
  }
  return st;
}

}  // namespace knuckle
