#include "knuckle/loop/plan.h"

#include <chrono>

#include "knuckle/estimators/estimator.h"
#include "knuckle/loop/loop.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/worlds/noisy_sensor_world.h"
#include "knuckle/worlds/quasi_static_world.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/io/errors.h"
#include <limits>
#include <cstdio>

namespace knuckle {

PlanResult plan_mcts(const Scenario& s) {
  const bool per_action = s.plant.noise == PlantNoise::per_action;
  return plan_mcts(nominal_belief(s), planner_belief(s, per_action), s.planner, s.plant.noise, plant_sensing(s.plant),
                   s.belief.estimator);
}

PlanResult plan_mcts(const Belief& truth, const Belief& belief, const PlannerParams& pl, PlantNoise noise,
                     const Sensing& sensing, EstimatorKind asked, std::chrono::steady_clock::time_point started) {
  Stop stop;
  stop.step_cap = pl.step_cap;
  stop.cutoff_s = pl.cutoff_s;
  stop.started = started;
  // The quasi-static world draws the stiffness noise of `truth` (Eq. 1 is the world here). Per
  // action the planner's belief never changes (belief.estimator auto: none), so one tree serves the
  // whole run. Per episode the error is a bias: the estimator follows it (as in an episode), and
  // the tree is planted afresh on each corrected belief.
  QuasiStaticWorld eq1(truth, Rng::derive(pl.seed, streams::kQuasiStaticWorld), noise);
  NoisySensorWorld world(eq1, sensing, Rng::derive(pl.seed, streams::kSensor));
  const std::unique_ptr<Estimator> estimator = loop_estimator(asked, EstimatorLoop::quasi_static, noise, truth.finger,
                                                               belief.finger.sigma, pl.offset_drift_deg, sensing.reading_sd_deg());
  MctsPlanner planner(pl, *estimator, sensing.reading_sd_deg() > 0, noise == PlantNoise::per_action && truth.finger.sigma > 0);
  const LoopResult lr = run_loop(world, belief, *estimator, planner, stop);
  PlanResult r;
  static_cast<RunSummary&>(r) = lr;
  r.method = "mcts";
  r.trace = lr.steps;
  return r;
}

PlanResult plan_lattice_mdp(const Scenario& s, const LatticeMdp& mdp) {
  const Belief truth = nominal_belief(s);
  const FingerProblem prob(truth);
  PlanResult r = begin_result("lattice-mdp", prob, prob.start());
  r.reason = unreachable_reason(prob);
  if (!r.reason.empty() || !mdp.solved()) {
    r.status = PlanStatus::unreachable;
    if (r.reason.empty()) r.reason = "no goal state on the lattice";
    return r;
  }
  Stop stop;
  stop.step_cap = s.planner.step_cap;
  stop.cutoff_s = std::numeric_limits<double>::infinity();  // a table lookup per step
  QuasiStaticWorld world(truth, Rng::derive(s.planner.seed, streams::kQuasiStaticWorld), PlantNoise::per_action);
  NominalModel estimator(s.finger.knuckles());
  LatticeMdpPolicy planner(mdp);
  const LoopResult lr = run_loop(world, truth, estimator, planner, stop);
  static_cast<RunSummary&>(r) = lr;
  r.method = "lattice-mdp";
  r.trace = lr.steps;
  r.iterations = mdp.iterations();
  r.nodes = mdp.states();
  r.expected_nmm = mdp.start_value();
  return r;
}

PlanResult plan_lattice_mdp(const Scenario& s, const LatticeMdpOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (s.finger.sigma > kMaxSigma) {
    char b[200];
    std::snprintf(b, sizeof b, "the lattice MDP reference holds for sigma <= %.2f (its quadrature leaves out the "
                  "0.05 floor of the stiffness factor); got %g", kMaxSigma, s.finger.sigma);
    throw ScenarioError(s.source, "finger.sigma", b);
  }
  require_eq1_for_lattice_mdp(s);
  const FingerProblem prob(nominal_belief(s));
  if (const size_t n = LatticeMdp::box_states(prob, o); n > kMaxBoxStates) {
    char b[240];
    std::snprintf(b, sizeof b, "the lattice MDP reference would solve %zu states (at most %zu: about 45 us and 120 "
                  "bytes each); take larger steps", n, kMaxBoxStates);
    throw ScenarioError(s.source, "problem.tension_step_n", b);
  }
  const LatticeMdp mdp(prob, o);  // unsolved where the lattice holds no goal: the run gives the verdict
  const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PlanResult r = plan_lattice_mdp(s, mdp);
  r.planning_s = solve_s;
  return r;
}

PlanResult plan_reference(const Scenario& s, Joints* factors) {
  if (factors) *factors = Joints::Ones(s.finger.knuckles());
  if (s.finger.sigma == 0) return plan_optimal(s);
  if (s.plant.noise == PlantNoise::per_episode) return plan_oracle(s, factors);
  return plan_lattice_mdp(s);
}

}  // namespace knuckle
