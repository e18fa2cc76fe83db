#include "knuckle/planner.h"

#include <chrono>

#include "knuckle/estimator.h"
#include "knuckle/loop.h"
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
    if (action < T_up) ++r.pressure_reversals;
    if (prob.is_free_reversal(next, prev.action)) ++r.free_reversals;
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

PlanResult plan_mcts(const Scenario& s) {
  const bool per_action = s.plant.noise == PlantNoise::per_action;
  return plan_mcts(nominal_belief(s), planner_belief(s, per_action), s.planner, s.plant.noise, s.plant.sensor_noise_deg);
}

PlanResult plan_mcts(const Belief& truth, const Belief& belief, const PlannerParams& pl, PlantNoise noise,
                     double sensor_noise_deg, std::chrono::steady_clock::time_point started) {
  Stop stop;
  stop.step_cap = pl.step_cap;
  stop.cutoff_s = pl.cutoff_s;
  stop.started = started;
  // The quasi-static world draws the stiffness noise of `truth` (Eq. 1 is the world here). Per
  // action the planner's belief never changes, so one tree serves the whole run. Per episode the
  // error is a bias: the estimator the planner settings pick follows it (as in an episode), and
  // the tree is planted afresh on each corrected belief.
  QuasiStaticWorld eq1(truth, Rng::derive(pl.seed, streams::kQuasiStaticWorld), noise);
  NoisySensorWorld world(eq1, sensor_noise_deg, Rng::derive(pl.seed, streams::kSensor));
  // Per episode the prior of a stiffness posterior is the finger's σ (the world's), whatever the
  // planner's belief assumes for its transitions.
  const std::unique_ptr<Estimator> estimator =
      noise == PlantNoise::per_action ? std::make_unique<NominalModel>()
                                      : make_estimator(estimator_settings(pl, noise, belief.finger.sigma, truth.finger.sigma),
                                                       truth.finger, belief.finger.sigma, truth.finger.sigma, sensor_noise_deg);
  MctsPlanner planner(pl, *estimator);
  const LoopResult lr = run_loop(world, belief, *estimator, planner, stop);
  PlanResult r;
  static_cast<RunSummary&>(r) = lr;
  r.method = "mcts";
  r.trace = lr.steps;
  return r;
}

}  // namespace knuckle
