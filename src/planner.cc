#include "knuckle/planner.h"

#include <chrono>

#include "knuckle/mcts.h"
#include "knuckle/quasi_static.h"

namespace knuckle {

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::reached: return "reached";
    case PlanStatus::cut_off: return "cut_off";
    case PlanStatus::unreachable: return "unreachable";
  }
  return "?";
}

PlanResult begin_result(const std::string& method, const FingerProblem& prob, const FingerState& start) {
  PlanResult r;
  r.method = method;
  TraceRow row;
  row.p_psi = prob.pressures_psi(start);
  row.t_n = prob.tension_n(start);
  row.theta_rad = prob.angles_rad(start);
  r.trace.push_back(row);
  return r;
}

void record_step(PlanResult& r, const FingerProblem& prob, const FingerState& next, int action,
                 const StepCost& cost, double plan_s) {
  const TraceRow& prev = r.trace.back();
  TraceRow row;
  row.step = prev.step + 1;
  row.action = action;
  row.p_psi = prob.pressures_psi(next);
  row.t_n = prob.tension_n(next);
  row.theta_rad = prob.angles_rad(next);
  row.cost = cost;
  row.cumulative = {prev.cumulative.eq2 + cost.eq2, prev.cumulative.positive_work + cost.positive_work};
  row.plan_s = plan_s;
  if (is_reversal(prev.action, action)) {
    ++r.reversals;
    if (action < T_up) ++r.pressure_reversals;
  }
  r.trace.push_back(row);
}

std::string unreachable_reason(const FingerProblem& prob) {
  const Reachability reach = check_reachability(prob.finger(), prob.goal());
  if (!reach.reachable) return reach.reason;
  if (!prob.target().exists)
    return "no point of the control lattice (ΔP, ΔT) puts every joint within tolerance of the goal; "
           "a finer pressure_step_psi or tension_step_n would";
  return "";
}

PlanResult plan_mcts(const Scenario& s) { return plan_mcts(nominal_belief(s), s.planner); }

PlanResult plan_mcts(const Belief& belief, const PlannerParams& planner) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const PlannerParams& pl = planner;
  const FingerProblem prob(belief);
  FingerState state = prob.start();
  PlanResult r = begin_result("mcts", prob, state);
  r.reason = unreachable_reason(prob);
  if (!r.reason.empty()) {
    r.status = PlanStatus::unreachable;
    return r;
  }
  if (prob.is_goal(state)) {
    r.status = PlanStatus::reached;
    return r;
  }
  // Separate streams: what the planner imagines and what the executed step draws.
  Mcts<FingerProblem> mcts(prob, MctsSettings::from(pl), Rng::derive(pl.seed, streams::kPlanner));
  Rng world(Rng::derive(pl.seed, streams::kQuasiStaticWorld));
  for (int step = 0; step < pl.step_cap; ++step) {
    if (std::chrono::duration<double>(clock::now() - t0).count() >= pl.cutoff_s) {
      r.reason = "the overall cut-off of " + std::to_string(pl.cutoff_s) + " s was reached";
      r.status = PlanStatus::cut_off;
      return r;
    }
    const SearchStats st = mcts.search(state);
    r.planning_s += st.seconds;
    r.iterations += st.iterations;
    r.nodes = std::max(r.nodes, st.nodes);
    r.max_depth = std::max(r.max_depth, st.max_depth);
    if (st.action < 0) {
      r.reason = "no action is available";
      r.status = PlanStatus::cut_off;
      return r;
    }
    StepCost cost;
    state = prob.step(state, st.action, world, cost);  // the executed step draws its own noise
    record_step(r, prob, state, st.action, cost, st.seconds);
    if (prob.is_goal(state)) {
      r.status = PlanStatus::reached;
      return r;
    }
  }
  r.reason = "the step cap of " + std::to_string(pl.step_cap) + " steps was reached";
  r.status = PlanStatus::cut_off;
  return r;
}

}  // namespace knuckle
