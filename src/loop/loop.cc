#include "knuckle/loop/loop.h"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "knuckle/model/quasi_static.h"
#include "knuckle/planners/root_sampling.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {
namespace {

Controls controls_of(const FingerProblem& prob, const FingerState& s, int action) {
  return {s.p, s.t, prob.pressures_psi(s), prob.tension_n(s), action};
}

}  // namespace

TraceRow start_world(World& world, const FingerProblem& nominal, LoopState& st) {
  st.seen = world.start();
  st.controls = controls_of(nominal, nominal.start(), -1);
  TraceRow start;
  start.p_psi = st.controls.p_psi;
  start.theta_rad = start.theta_pred_rad = st.seen.theta_rad;
  start.theta_true_rad = st.seen.true_theta();
  return start;
}

FingerState planner_root(const FingerProblem& prob, const Estimator& estimator, const JointIndices& p, int t,
                         const Joints& deflection_rad, const Joints& nominal_neutral_rad,
                         const Joints& believed_neutral_rad) {
  // observed() takes the belief's neutral (θ0 + b) off the angle it is given: from the nominal neutral
  // the root's deflection is the model's (b taken off), from the believed one the world's (b kept).
  const Joints& frame = estimator.root_in_model_frame() ? nominal_neutral_rad : believed_neutral_rad;
  return prob.observed(p, t, deflection_rad + frame);
}

bool at_goal(const FingerProblem& nominal, const LoopState& st, double margin_rad) {
  const FingerState x = nominal.observed(st.controls.p_idx, st.controls.t_idx, st.seen.theta_rad);
  return nominal.goal_error_rad(x) <= nominal.goal().tolerance_rad - margin_rad;
}

TraceRow execute_action(World& world, const FingerProblem& nominal, const FingerParams& predicted_by,
                        const TraceRow& prev, int action, LoopState& st) {
  const FingerParams& calibrated = world.finger();
  // Exact control change (paper §III), executed in the world until settled.
  FingerState from;
  from.p = st.controls.p_idx;
  from.t = st.controls.t_idx;
  const Sensed before = st.seen;
  const Controls next = controls_of(nominal, nominal.apply(from, action), action);
  TraceRow row;
  row.step = prev.step + 1;
  row.action = action;
  row.p_psi = next.p_psi;
  row.t_n = next.t_n;
  row.theta_pred_rad = joint_angles(predicted_by, next.p_psi, next.t_n);
  // The state moves on only once the world has executed (a step that throws leaves it as it was).
  st.seen = world.execute(next);
  st.controls = next;
  row.theta_rad = st.seen.theta_rad;
  row.theta_true_rad = st.seen.true_theta();
  // Eq. 2 on the angles the finger really took (a sensor's noise is no work): deflections from the
  // calibrated neutral pose.
  row.cost = step_cost(before.true_theta() - calibrated.neutral_rad, st.seen.true_theta() - calibrated.neutral_rad,
                       st.seen.k_cost_nmm_per_rad, prev.p_psi, st.controls.p_psi, nominal.gamma());
  row.cumulative = {prev.cumulative.eq2 + row.cost.eq2, prev.cumulative.positive_work + row.cost.positive_work};
  return row;
}

std::string cutoff_reason(double cutoff_s) {
  char b[96];
  std::snprintf(b, sizeof b, "the overall cut-off of %g s (planner.cutoff_s) was reached", cutoff_s);
  return b;
}

namespace {

// Ends the run with `status` for `reason`.
void stop_with(LoopResult& r, PlanStatus status, const std::string& reason) {
  r.status = status;
  r.reason = reason;
}

// Why the goal is out of reach in the world: the angle offset it shows, and the corrected model's verdict.
std::string unreachable_in_world(const char* world_name, const Estimator& estimator, const FingerProblem& corrected) {
  const Joints b = estimator.offset_rad() * (180 / M_PI);
  const std::string off = joined(b) + " deg";
  const std::string why = unreachable_reason(corrected);
  const char* left_out = corrected.has_statics() ? "what the planner's balance leaves out" : "what Eq. 1 leaves out, gravity above all";
  return std::string("in the plant: with the angle offset ") + world_name + " shows (" + off + ", " + left_out + ") " +
         (why.empty() ? "no lattice point reaches the goal" : why);
}

// A search's figures into the run's.
void add_search(LoopResult& r, const SearchStats& st) {
  r.planning_s += st.seconds;
  r.iterations += st.iterations;
  r.nodes = std::max(r.nodes, st.nodes);
  r.max_depth = std::max(r.max_depth, st.max_depth);
}

// The reversal counts of an executed `action` after `prev_action`, now at ls.
void count_reversal(LoopResult& r, const FingerProblem& nominal, const LoopState& ls, int prev_action, int action) {
  if (!is_reversal(prev_action, action)) return;
  ++r.reversals;
  if (is_pressure_action(action, nominal.knuckles())) ++r.pressure_reversals;
  if (nominal.is_free_reversal(nominal.observed(ls.controls.p_idx, ls.controls.t_idx, ls.seen.theta_rad), prev_action))
    ++r.free_reversals;
}

}  // namespace

LoopPolicy::LoopPolicy(const Belief& nominal, Estimator& estimator, Planner& planner, const WorldFacts& world)
    : nominal_belief_(nominal), nominal_(nominal_belief_), estimator_(estimator), planner_(planner), world_(world) {}

std::string LoopPolicy::start(const LoopState& ls) {
  estimator_.observe(ls.controls.p_psi, ls.controls.t_n, ls.seen.theta_rad, true);
  without_goal_ = 0;
  return unreachable_reason(nominal_);
}

LoopPolicy::Choice LoopPolicy::choose(const LoopState& ls, int step, const Stop& rules, const Deadline& deadline) {
  Choice c;
  auto stop = [&](PlanStatus status, std::string reason) {
    c.stop = true;
    c.status = status;
    c.reason = std::move(reason);
    return c;
  };
  // What the loop takes the finger's angles to be: the reading, or, with belief.aim_inside_sd set
  // and a noisy sensor, the estimator's estimate (every reading through its model) where it keeps
  // one, so that a single reading's noise does not decide the goal test and move the planner's
  // root. The goal is then judged and planned belief.aim_inside_sd of the estimate's deviation
  // inside the tolerance (at most half of it), so that the truth, not only the estimate, ends within
  // it; where no lattice point lies so far inside, at the tolerance itself. Not the default
  // (docs/uncertainty.md, "Reading the knuckle's pressure").
  LoopState seen = ls;
  double margin = 0;
  Joints est, sd;
  if (nominal_belief_.aim_inside_sd && world_.noisy && estimator_.angle_estimate(est, sd)) {
    seen.seen.theta_rad = est;
    margin = std::min(*nominal_belief_.aim_inside_sd * sd.maxCoeff(), 0.5 * nominal_belief_.goal.tolerance_rad);
  }
  Belief believed = estimator_.corrected(nominal_belief_);
  std::optional<FingerProblem> corrected;
  if (margin > 0) {
    believed.goal.tolerance_rad -= margin;
    corrected.emplace(believed);
    if (!corrected->target().exists) {
      margin = 0;
      believed.goal.tolerance_rad = nominal_belief_.goal.tolerance_rad;
      corrected.reset();
    }
  }
  // The rules that end a run before its next step: the goal, the step cap, the cut-off.
  if (rules.at_goal && at_goal(nominal_, seen, margin)) return stop(PlanStatus::reached, "");
  if (step >= rules.step_cap)
    return stop(PlanStatus::cut_off, "the step cap of " + std::to_string(rules.step_cap) + " steps was reached");
  if (deadline.passed()) return stop(PlanStatus::cut_off, cutoff_reason(rules.cutoff_s));
  // Gravity can push a goal that Eq. 1 just reaches out of reach (wrap from 45°). The loop says
  // so, instead of dithering to the step cap, when the finger stands on a goal point of the
  // nominal model (so the estimate is measured at the goal pose itself) and the corrected model has
  // no goal on the lattice, for this many steps in a row. Only when the belief has no noise: under
  // noise (or a noisy sensor) a lucky draw can still pass the goal test, and the step cap decides.
  constexpr int kUnreachableSteps = 3;
  // Plan on the corrected belief; if the correction leaves it no goal on the lattice, plan on the
  // nominal one (the correction is an estimate, the nominal verdict said reachable).
  if (!corrected) corrected.emplace(believed);
  const bool judged = believed.finger.sigma == 0 && !world_.noisy &&
                      nominal_.ideal_is_goal(ls.controls.p_idx, ls.controls.t_idx);
  without_goal_ = judged && !corrected->target().exists ? without_goal_ + 1 : 0;
  if (without_goal_ >= kUnreachableSteps)
    return stop(PlanStatus::unreachable, unreachable_in_world(world_.name, estimator_, *corrected));
  // An estimator that never corrects leaves the nominal problem, the same object every step
  // (an MCTS planner may keep its tree).
  const bool use_corrected = estimator_.corrects() && corrected->target().exists;
  const FingerProblem& prob = use_corrected ? *corrected : nominal_;
  c.predicted_by = use_corrected ? believed.finger : nominal_belief_.finger;
  const FingerState root = planner_root(prob, estimator_, ls.controls.p_idx, ls.controls.t_idx,
                                        seen.seen.theta_rad - world_.calibrated.neutral_rad,
                                        nominal_belief_.finger.neutral_rad, c.predicted_by.neutral_rad);
  c.search = planner_.choose(prob, root, step, deadline);
  // A choice of a search the cut-off ended depends on the machine: not acted on.
  if (c.search.cut_off) return stop(PlanStatus::cut_off, cutoff_reason(rules.cutoff_s));
  if (c.search.action < 0) return stop(PlanStatus::cut_off, "no action is available");
  return c;
}

void LoopPolicy::observed(const LoopState& ls, const Joints& predicted_rad) {
  estimator_.observe(ls.controls.p_psi, ls.controls.t_n, ls.seen.theta_rad, false);
  planner_.outcome(predicted_rad, ls.seen.theta_rad);
}

LoopResult run_loop(World& world, const Belief& nominal_belief, Estimator& estimator, Planner& planner, const Stop& stop,
                    const Recorder& record) {
  const Deadline deadline = stop.deadline();
  LoopResult r;
  // The nominal problem judges the goal and gives the control values; the planner plans on the
  // belief the estimator corrects.
  LoopPolicy policy(nominal_belief, estimator, planner, WorldFacts::of(world));
  const FingerProblem& nominal = policy.nominal();

  LoopState ls;
  {
    const TraceRow start = start_world(world, nominal, ls);
    r.reason = policy.start(ls);
    r.steps.push_back(start);
    if (record) record(start);
  }
  if (!r.reason.empty()) {
    r.status = PlanStatus::unreachable;
    return r;
  }
  for (int step = 0;; ++step) {
    const LoopPolicy::Choice c = policy.choose(ls, step, stop, deadline);
    add_search(r, c.search);
    if (c.stop) {
      stop_with(r, c.status, c.reason);
      break;
    }
    const int action = c.search.action;
    const TraceRow& prev = r.steps.back();
    TraceRow row;
    try {
      row = execute_action(world, nominal, c.predicted_by, prev, action, ls);
    } catch (const DeadlinePassed&) {  // inside the world's step: the run ends before it
      stop_with(r, PlanStatus::cut_off, cutoff_reason(stop.cutoff_s));
      break;
    }
    policy.observed(ls, row.theta_pred_rad);
    row.plan_s = c.search.seconds;
    r.probe_steps += c.search.probe;
    count_reversal(r, nominal, ls, prev.action, action);
    r.steps.push_back(row);
    if (record) record(row);
  }
  return r;
}

}  // namespace knuckle
