#include "knuckle/planners/plan_result.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "knuckle/model/quasi_static.h"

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
  row.theta_rad = row.theta_true_rad = prob.angles_rad(start);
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
  row.theta_rad = row.theta_true_rad = prob.angles_rad(next);
  row.cost = cost;
  row.cumulative = {prev.cumulative.eq2 + cost.eq2, prev.cumulative.positive_work + cost.positive_work};
  row.plan_s = plan_s;
  if (is_reversal(prev.action, action)) {
    ++r.reversals;
    if (is_pressure_action(action, prob.knuckles())) ++r.pressure_reversals;
    if (prob.is_free_reversal(next, prev.action)) ++r.free_reversals;
  }
  r.trace.push_back(row);
}

std::string unreachable_reason(const FingerProblem& prob) {
  if (prob.has_statics()) {  // Eq. 1's closed-form verdict does not hold for the plant's balance
    if (prob.target().exists) return "";
    char b[320];
    std::snprintf(b, sizeof b,
                  "under the plant's balance (belief.model: plant: the links' weight, the knuckles' stiffening or "
                  "sealing) no point of the control lattice puts every joint within tolerance of the goal: the "
                  "closest misses it by %.2f deg beyond the tolerance",
                  std::max(0.0, prob.goal_miss_rad()) * 180 / M_PI);
    return b;
  }
  const Reachability reach = check_reachability(prob.finger(), prob.goal());
  if (!reach.reachable) return reach.reason;
  if (!prob.target().exists)
    return "no point of the control lattice (ΔP, ΔT) puts every joint within tolerance of the goal; "
           "a finer pressure_step_psi or tension_step_n would";
  return "";
}

}  // namespace knuckle
