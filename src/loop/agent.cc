#include "knuckle/loop/agent.h"

#include <algorithm>
#include <cmath>

#include "knuckle/io/errors.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/scenario/belief.h"

namespace knuckle {

Agent::Agent(const Scenario& s, AgentWorld world)
    : s_(s), world_(world), belief_(planner_belief(s, s.plant.noise == PlantNoise::per_action)) {
  if (s.gripper.enabled)
    throw InputError(s.source, "key 'gripper'",
                     "the agent drives one finger; this scenario has a gripper section (two fingers and an object)");
  build();
}

void Agent::reset(std::optional<uint64_t> seed) {
  if (seed) s_.planner.seed = *seed;
  else if (started_) ++s_.planner.seed;
  started_ = true;
  build();
}

void Agent::build() {
  policy_.reset();  // it holds the planner and the estimator it replaces
  planner_.reset();
  first_ = true;
  step_ = 0;
  stopped_ = false;
  status_ = PlanStatus::reached;
  reason_.clear();
  last_ = {};
  stop_ = Stop{};
  stop_.step_cap = s_.planner.step_cap;
  stop_.cutoff_s = s_.planner.cutoff_s;
  // What `knuckle plan` and `knuckle episode` build (plan.cc, episode.cc): the world's finger is the
  // scenario's, read through the encoder of plant.sensor_noise_deg.
  const EstimatorLoop loop = world_ == AgentWorld::mujoco ? EstimatorLoop::episode : EstimatorLoop::quasi_static;
  const double reading_sd_deg = plant_sensing(s_.plant).reading_sd_deg();
  estimator_ = loop_estimator(s_.belief.estimator, loop, s_.plant.noise, nominal_belief(s_).finger, belief_.finger.sigma,
                              s_.planner.offset_drift_deg, reading_sd_deg);
  planner_ = std::make_unique<MctsPlanner>(s_.planner, *estimator_, reading_sd_deg > 0,
                                           s_.plant.noise == PlantNoise::per_action && s_.finger.sigma > 0);
  const WorldFacts facts{world_ == AgentWorld::mujoco ? "MuJoCo" : "Eq. 1", reading_sd_deg > 0, s_.finger};
  policy_ = std::make_unique<LoopPolicy>(belief_, *estimator_, *planner_, facts);
}

int Agent::stop(PlanStatus status, std::string reason) {
  stopped_ = true;
  status_ = status;
  reason_ = std::move(reason);
  return -1;
}

int Agent::act(const Joints& p_psi, double t_n, const Joints& theta_rad) {
  if (!policy_) throw std::logic_error("Agent::act before reset");
  if (stopped_) return -1;
  const FingerProblem& nominal = policy_->nominal();
  // The controls as the lattice point they are (the environment applies exact control changes).
  LoopState ls;
  FingerState at;
  const double dp = s_.problem.pressure_step_psi, dt = s_.problem.tension_step_n;
  auto refuse = [&] {
    throw InputError("Planner.act", "observation",
                     "expected finite angles and the controls on the scenario's lattice (multiples of "
                     "problem.pressure_step_psi up to finger.pressure_max_psi, of problem.tension_step_n up to "
                     "finger.tension_max_n), as the environment of this scenario shows them");
  };
  if (!theta_rad.allFinite() || !p_psi.allFinite() || !std::isfinite(t_n)) refuse();
  // Indices of controls far outside the lattice are clamped here and refused below.
  auto index = [](double v, double step) { return static_cast<int>(std::lround(std::clamp(v / step, -1.0, 1e9))); };
  const int n = nominal.knuckles();
  if (p_psi.size() != n || theta_rad.size() != n) refuse();
  for (int j = 0; j < n; ++j) at.p[j] = index(p_psi[j], dp);
  at.t = index(t_n, dt);
  for (int j = 0; j < n; ++j)
    if (at.p[j] < 0 || at.p[j] > nominal.pressure_steps(j)) refuse();
  if (at.t < 0 || at.t > nominal.tension_steps()) refuse();
  const Joints lattice_p = nominal.pressures_psi(at);
  for (int j = 0; j < n; ++j)
    if (std::abs(lattice_p[j] - p_psi[j]) > 1e-9 * (1 + std::abs(p_psi[j]))) refuse();
  if (std::abs(nominal.tension_n(at) - t_n) > 1e-9 * (1 + std::abs(t_n))) refuse();
  ls.controls = {at.p, at.t, lattice_p, nominal.tension_n(at), -1};
  ls.seen.theta_rad = theta_rad;
  if (first_) {
    first_ = false;
    stop_.started = std::chrono::steady_clock::now();  // the run's clock starts at its start pose
    const std::string why = policy_->start(ls);
    if (!why.empty()) return stop(PlanStatus::unreachable, why);
  } else {
    policy_->observed(ls, predicted_rad_);
  }
  const LoopPolicy::Choice c = policy_->choose(ls, step_, stop_, stop_.deadline());
  last_ = c.search;
  if (c.stop) return stop(c.status, c.reason);
  const int action = c.search.action;
  const FingerState next = nominal.apply(at, action);
  predicted_rad_ = joint_angles(c.predicted_by, nominal.pressures_psi(next), nominal.tension_n(next));
  ++step_;
  return action;
}

}  // namespace knuckle
