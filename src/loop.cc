#include "knuckle/loop.h"

#include <algorithm>
#include <cstdio>

#include "knuckle/quasi_static.h"
#include "knuckle/root_sampling.h"
#include "knuckle/stiffness.h"

namespace knuckle {

Eigen::Vector3d episode_stiffness_factors(double sigma, uint64_t seed) {
  Rng rng(seed);
  Eigen::Vector3d f;
  for (int j = 0; j < 3; ++j) f[j] = stiffness_factor(sigma, rng);
  return f;
}

FingerParams with_stiffness_factors(FingerParams finger, const Eigen::Vector3d& factors) {
  finger.k0_nmm_per_rad = finger.k0_nmm_per_rad.cwiseProduct(factors);
  finger.sigma = 0;
  return finger;
}

Belief QuasiStaticWorld::as_it_is(Belief truth, const Eigen::Vector3d& factors) {
  truth.finger = with_stiffness_factors(truth.finger, factors);
  return truth;
}

QuasiStaticWorld::QuasiStaticWorld(const Belief& truth, uint64_t seed, PlantNoise noise)
    : calibrated_(truth.finger),
      noise_(noise),
      factors_(noise == PlantNoise::per_episode ? episode_stiffness_factors(truth.finger.sigma, seed)
                                                : Eigen::Vector3d::Ones()),
      problem_(noise == PlantNoise::per_episode ? as_it_is(truth, factors_) : truth),
      rng_(seed) {}

Sensed QuasiStaticWorld::start() {
  state_ = problem_.start();
  return {problem_.angles_rad(state_), problem_.stiffness(state_)};
}

Sensed QuasiStaticWorld::execute(const Controls& c) {
  Eigen::Vector3d k;
  if (noise_ == PlantNoise::per_episode) {  // the finger as it is, the same every step
    StepCost unused;
    state_ = problem_.step_ideal(state_, c.action, unused);
    return {problem_.angles_rad(state_), problem_.stiffness(state_)};
  }
  state_ = problem_.draw_step(state_, c.action, rng_, k);  // the executed step draws its own noise
  return {problem_.angles_rad(state_), k};
}

NoisySensorWorld::NoisySensorWorld(World& inner, double sigma_deg, uint64_t seed)
    : inner_(inner), sigma_rad_(sigma_deg * M_PI / 180), rng_(seed) {}

Sensed NoisySensorWorld::read(Sensed s) {
  if (sigma_rad_ <= 0) return s;
  s.theta_true_rad = s.true_theta();
  for (int j = 0; j < 3; ++j) s.theta_rad[j] = s.theta_true_rad[j] + sigma_rad_ * rng_.normal();
  s.noisy = true;
  return s;
}

MctsPlanner::MctsPlanner(const MctsSettings& settings, uint64_t seed, bool reuse_tree, ProbeRule probe,
                         ConsistencyRule consistency, int root_particles)
    : settings_(settings), seed_(seed), reuse_(reuse_tree), probe_(probe), consistency_(consistency),
      root_particles_(root_particles) {}

MctsPlanner::MctsPlanner(const PlannerParams& p, const Estimator& estimator)
    : MctsPlanner(p.mcts, p.seed, /*reuse_tree=*/!estimator.corrects(), {p.probe_sd, p.probe_tension_n}, {p.undo_surprise_deg * M_PI / 180},
                  p.root_particles) {}

void MctsPlanner::outcome(const Eigen::Vector3d& predicted_rad, const Eigen::Vector3d& seen_rad) {
  surprise_rad_ = (seen_rad - predicted_rad).cwiseAbs().maxCoeff();
}

SearchStats MctsPlanner::choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) {
  const uint64_t key = prob.key(root);
  if (step == 0) closed_.clear(), last_action_ = -1, surprise_rad_ = INFINITY, probing_ = true;
  if (prob.revisit_is_useless(root) && std::find(closed_.begin(), closed_.end(), key) == closed_.end())
    closed_.push_back(key);
  // The probe (ProbeRule): T+ before any pressure while the stiffness is uncertain. It opens the run
  // and ends for good at the first step a search chooses (a later return to P = 0 is no probe).
  const bool unpressurised = root.p[0] == 0 && root.p[1] == 0 && root.p[2] == 0;
  const bool probed_last = probing_ && last_action_ >= 0;  // the probe chose the previous step
  probing_ = probing_ && probe_.sd > 0 && unpressurised && prob.stiffness_sd().maxCoeff() > probe_.sd &&
             prob.available(root, T_up) && prob.tension_n(prob.apply(root, T_up)) <= probe_.tension_n + 1e-9;
  if (probing_) {
    SearchStats st;
    st.action = last_action_ = T_up;
    st.probe = true;
    return st;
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
  if (!reuse_ && root_particles_ > 0 && prob.stiffness_sd().maxCoeff() > 0) {
    // Root sampling: this step's particles from their own stream, the search's as without them.
    Rng draws(Rng::derive(Rng::derive(seed_, streams::kRootParticles), static_cast<uint64_t>(step)));
    const ParticleProblem particles(prob, root, root_particles_, draws);
    Mcts<ParticleProblem> mcts(particles, settings,
                               Rng::derive(seed_, streams::kEpisodePlannerBase + static_cast<uint64_t>(step)));
    mcts.set_closed(closed);
    st = mcts.search(root, deadline);
  } else if (!reuse_) {
    Mcts<FingerProblem> mcts(prob, settings, Rng::derive(seed_, streams::kEpisodePlannerBase + static_cast<uint64_t>(step)));
    mcts.set_closed(closed);
    st = mcts.search(root, deadline);
  } else {
    if (!tree_ || tree_problem_ != &prob) {
      tree_ = std::make_unique<Mcts<FingerProblem>>(prob, settings, Rng::derive(seed_, streams::kPlanner));
      tree_problem_ = &prob;
    }
    tree_->set_closed(closed);
    st = tree_->search(root, deadline);
  }
  last_action_ = st.action;
  return st;
}

SearchStats ReplayPlanner::choose(const FingerProblem&, const FingerState&, int step, const Deadline&) {
  SearchStats st;
  st.action = step < static_cast<int>(actions_.size()) ? actions_[static_cast<size_t>(step)] : -1;
  return st;
}

namespace {

Controls controls_of(const FingerProblem& prob, const FingerState& s, int action) {
  return {s.p, s.t, prob.pressures_psi(s), prob.tension_n(s), action};
}

}  // namespace

TraceRow start_world(World& world, const FingerProblem& nominal, LoopState& st) {
  st.seen = world.start();
  st.controls = controls_of(nominal, nominal.start(), -1);
  TraceRow start;
  start.theta_rad = start.theta_pred_rad = st.seen.theta_rad;
  start.theta_true_rad = st.seen.true_theta();
  return start;
}

FingerState planner_root(const FingerProblem& prob, const Estimator& estimator, const std::array<int, 3>& p, int t,
                         const Eigen::Vector3d& deflection_rad, const Eigen::Vector3d& nominal_neutral_rad,
                         const Eigen::Vector3d& believed_neutral_rad) {
  // observed() takes the belief's neutral (θ0 + b) off the angle it is given: from the nominal neutral
  // the root's deflection is the model's (b taken off), from the believed one the world's (b kept).
  const Eigen::Vector3d& frame = estimator.root_in_model_frame() ? nominal_neutral_rad : believed_neutral_rad;
  return prob.observed(p, t, deflection_rad + frame);
}

bool at_goal(const FingerProblem& nominal, const LoopState& st) {
  return nominal.is_goal(nominal.observed(st.controls.p_idx, st.controls.t_idx, st.seen.theta_rad));
}

TraceRow execute_action(World& world, const FingerProblem& nominal, const FingerParams& predicted_by,
                        const TraceRow& prev, int action, LoopState& st) {
  const FingerParams& calibrated = world.finger();
  // Exact control change (paper §III), executed in the world until settled.
  FingerState from;
  from.p = st.controls.p_idx;
  from.t = st.controls.t_idx;
  const Sensed before = st.seen;
  st.controls = controls_of(nominal, nominal.apply(from, action), action);
  TraceRow row;
  row.step = prev.step + 1;
  row.action = action;
  row.p_psi = st.controls.p_psi;
  row.t_n = st.controls.t_n;
  row.theta_pred_rad = joint_angles(predicted_by, st.controls.p_psi, st.controls.t_n);
  st.seen = world.execute(st.controls);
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

LoopResult run_loop(World& world, const Belief& nominal_belief, Estimator& estimator, Planner& planner, const Stop& stop,
                    const Recorder& record) {
  const Deadline deadline = stop.deadline();
  LoopResult r;
  // The nominal problem judges the goal and gives the control values; the planner plans on the
  // belief the estimator corrects.
  const FingerProblem nominal(nominal_belief);
  const FingerParams& calibrated = world.finger();

  LoopState ls;
  {
    const TraceRow start = start_world(world, nominal, ls);
    estimator.observe(ls.controls.p_psi, ls.controls.t_n, ls.seen.theta_rad, true);
    r.steps.push_back(start);
    if (record) record(start);
  }
  r.reason = unreachable_reason(nominal);
  if (!r.reason.empty()) {
    r.status = PlanStatus::unreachable;
    return r;
  }

  // Gravity can push a goal that Eq. 1 just reaches out of reach (wrap from 45°). The loop says
  // so, instead of dithering to the step cap, when the finger stands on a goal point of the
  // nominal model (so the estimate is measured at the goal pose itself) and the corrected model has
  // no goal on the lattice, for this many steps in a row. Only when the belief has no noise: under
  // noise (or a noisy sensor) a lucky draw can still pass the goal test, and the step cap decides.
  constexpr int kUnreachableSteps = 3;
  int without_goal = 0;
  for (int step = 0;; ++step) {
    if (stop.at_goal && at_goal(nominal, ls)) {
      r.status = PlanStatus::reached;
      break;
    }
    if (step >= stop.step_cap) {
      r.status = PlanStatus::cut_off;
      r.reason = "the step cap of " + std::to_string(stop.step_cap) + " steps was reached";
      break;
    }
    if (deadline.passed()) {
      r.status = PlanStatus::cut_off;
      r.reason = cutoff_reason(stop.cutoff_s);
      break;
    }
    // Plan on the corrected belief; if the correction leaves it no goal on the lattice, plan on
    // the nominal one (the correction is an estimate, the nominal verdict said reachable).
    const Belief believed = estimator.corrected(nominal_belief);
    const FingerProblem corrected(believed);
    const bool judged = believed.finger.sigma == 0 && !world.noisy() &&
                        nominal.ideal_is_goal(ls.controls.p_idx, ls.controls.t_idx);
    without_goal = judged && !corrected.target().exists ? without_goal + 1 : 0;
    if (without_goal >= kUnreachableSteps) {
      const Eigen::Vector3d b = estimator.offset_rad() * (180 / M_PI);
      char off[160];
      std::snprintf(off, sizeof off, "%.2f, %.2f, %.2f deg", b[0], b[1], b[2]);
      const std::string why = unreachable_reason(corrected);
      r.status = PlanStatus::unreachable;
      r.reason = std::string("in the plant: with the angle offset ") + world.name() + " shows (" + off +
                 ", what Eq. 1 leaves out, gravity above all) " + (why.empty() ? "no lattice point reaches the goal" : why);
      break;
    }
    // An estimator that never corrects leaves the nominal problem, the same object every step
    // (an MCTS planner may keep its tree).
    const bool use_corrected = estimator.corrects() && corrected.target().exists;
    const FingerProblem& prob = use_corrected ? corrected : nominal;
    const FingerParams& prob_f = use_corrected ? believed.finger : nominal_belief.finger;
    const FingerState root = planner_root(prob, estimator, ls.controls.p_idx, ls.controls.t_idx,
                                          ls.seen.theta_rad - calibrated.neutral_rad,
                                          nominal_belief.finger.neutral_rad, prob_f.neutral_rad);
    const SearchStats st = planner.choose(prob, root, step, deadline);
    r.planning_s += st.seconds;
    r.iterations += st.iterations;
    r.nodes = std::max(r.nodes, st.nodes);
    r.max_depth = std::max(r.max_depth, st.max_depth);
    if (st.cut_off) {  // a choice of a search the cut-off ended depends on the machine: not acted on
      r.status = PlanStatus::cut_off;
      r.reason = cutoff_reason(stop.cutoff_s);
      break;
    }
    if (st.action < 0) {
      r.status = PlanStatus::cut_off;
      r.reason = "no action is available";
      break;
    }
    const TraceRow& prev = r.steps.back();
    TraceRow row;
    try {
      row = execute_action(world, nominal, prob_f, prev, st.action, ls);
    } catch (const DeadlinePassed&) {  // inside the world's step: the run ends before it
      r.status = PlanStatus::cut_off;
      r.reason = cutoff_reason(stop.cutoff_s);
      break;
    }
    estimator.observe(ls.controls.p_psi, ls.controls.t_n, ls.seen.theta_rad, false);
    planner.outcome(row.theta_pred_rad, ls.seen.theta_rad);
    row.plan_s = st.seconds;
    r.probe_steps += st.probe;
    if (is_reversal(prev.action, st.action)) {
      ++r.reversals;
      if (st.action < T_up) ++r.pressure_reversals;
      if (nominal.is_free_reversal(nominal.observed(ls.controls.p_idx, ls.controls.t_idx, ls.seen.theta_rad), prev.action))
        ++r.free_reversals;
    }
    r.steps.push_back(row);
    if (record) record(row);
  }
  return r;
}

}  // namespace knuckle
