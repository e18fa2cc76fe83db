#include "knuckle/episodes/env.h"

#include <algorithm>
#include <chrono>

#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/sim/mujoco_world.h"
#include "knuckle/worlds/noisy_sensor_world.h"
#include "knuckle/worlds/quasi_static_world.h"

namespace knuckle {

EnvWorld parse_env_world(const std::string& text, const std::string& where) {
  if (text == "quasi_static") return EnvWorld::quasi_static;
  if (text == "mujoco") return EnvWorld::mujoco;
  throw InputError(where, "world", "expected 'quasi_static' or 'mujoco', got '" + text + "'");
}

const char* to_string(EnvWorld w) { return w == EnvWorld::mujoco ? "mujoco" : "quasi_static"; }

Env::Env(const Scenario& s, EnvWorld world, EnvOptions o) : s_(s), world_kind_(world), o_(o) {
  if (s.gripper.enabled)
    throw InputError(s.source, "key 'gripper'",
                     "the environment drives one finger; this scenario has a gripper section (two fingers and an "
                     "object): run it with `knuckle episode`");
  if (o_.seed_stride == 0) throw std::invalid_argument("EnvOptions::seed_stride must be positive");
  nominal_ = std::make_unique<FingerProblem>(planner_belief(s_, s_.plant.noise == PlantNoise::per_action));
  unreachable_ = unreachable_reason(*nominal_);
}

void Env::reset(std::optional<uint64_t> seed) {
  const uint64_t next = seed ? *seed : s_.planner.seed + (reset_before_ ? o_.seed_stride : o_.seed_offset);
  if (next > static_cast<uint64_t>(kMaxSeed) || next < (seed ? 0 : s_.planner.seed))
    throw InputError("FingerEnv.reset", "seed",
                     "expected a seed in [0, " + std::to_string(kMaxSeed) + "] (planner.seed's range), got " +
                         (seed ? std::to_string(*seed) : "past it: the next seed after " + std::to_string(s_.planner.seed)));
  s_.planner.seed = next;
  reset_before_ = true;
  // Nothing of the last run survives a reset that fails part-way (a model that does not load).
  world_.reset();
  inner_.reset();
  plant_.reset();
  rows_.clear();
  sim_time_s_.clear();
  broken_ = false;
  if (world_kind_ == EnvWorld::mujoco) {
    plant_ = std::make_unique<Plant>(plant_world(s_));
    inner_ = std::make_unique<MujocoWorld>(*plant_, s_.finger);
  } else {
    inner_ = std::make_unique<QuasiStaticWorld>(nominal_belief(s_), Rng::derive(s_.planner.seed, streams::kQuasiStaticWorld),
                                                s_.plant.noise);
  }
  // Read through the (possibly noisy) encoder, as plan and episode do.
  world_ = std::make_unique<NoisySensorWorld>(*inner_, plant_sensing(s_.plant), Rng::derive(s_.planner.seed, streams::kSensor));
  steps_ = 0;
  last_applied_ = true;
  record(start_world(*world_, *nominal_, ls_));
}

bool Env::step(int action) {
  if (!world_) throw std::logic_error("FingerEnv.step() before reset()");
  if (broken_) throw std::logic_error("FingerEnv.step() after a step failed in the world: call reset()");
  if (action < 0 || action >= num_actions())
    throw InputError("FingerEnv.step", "action", "expected an integer in [0, " + std::to_string(num_actions()) +
                                                     ") (see FingerEnv.action_names), got " + std::to_string(action));
  if (terminated()) throw std::logic_error("FingerEnv.step() after the goal was reached: call reset()");
  const TraceRow prev = rows_.back();
  TraceRow row;
  last_applied_ = available(action);
  if (last_applied_) {
    try {
      row = execute_action(*world_, *nominal_, nominal_->finger(), prev, action, ls_);
    } catch (...) {  // the world may be mid-step (MuJoCo's): only a reset goes on from here
      broken_ = true;
      throw;
    }
  } else if (o_.strict_actions) {
    char b[64];
    std::snprintf(b, sizeof b, "%g", ls_.controls.t_n);
    throw InputError("FingerEnv.step", "action",
                     std::to_string(action) + " (" + action_name(action, knuckles()) + ") is not available at P = (" +
                         joined(ls_.controls.p_psi, "%g") + ") psi, T = " + b +
                         " N: it would leave the control limits; see info['action_mask']");
  } else {
    // At a control limit the control stays: the finger stays as it settled, and no work is done.
    row = prev;
    row.step = prev.step + 1;
    row.action = action;
    row.cost = {};
    row.plan_s = 0;
  }
  ++steps_;
  record(row);
  return last_applied_;
}

std::vector<int> Env::actions() const {
  std::vector<int> a;
  if (o_.record_trace)
    for (size_t i = 1; i < rows_.size(); ++i) a.push_back(rows_[i].action);
  return a;
}

void Env::record(const TraceRow& w) {
  // The goal test once per state (terminated(), truncated() and the next step all ask it).
  at_goal_ = at_goal(*nominal_, ls_);
  if (!o_.record_trace) rows_.clear(), sim_time_s_.clear();
  rows_.push_back(w);
  if (plant_) sim_time_s_.push_back(plant_->observe().time_s);
}

bool Env::available(int a) const {
  if (!world_) throw std::logic_error("FingerEnv: no run yet: call reset()");
  FingerState at;
  at.p = ls_.controls.p_idx;
  at.t = ls_.controls.t_idx;
  return nominal_->available(at, a);
}

std::array<bool, FingerProblem::kMaxActions> Env::action_mask() const {
  std::array<bool, FingerProblem::kMaxActions> m{};
  for (int a = 0; a < num_actions(); ++a) m[static_cast<size_t>(a)] = available(a);
  return m;
}

bool Env::terminated() const { return world_ && at_goal_; }
bool Env::truncated() const { return world_ && steps_ >= s_.planner.step_cap && !terminated(); }

const TraceRow& Env::last() const {
  if (rows_.empty()) throw std::logic_error("FingerEnv: no run yet: call reset()");
  return rows_.back();
}

double Env::reward() const {
  if (steps_ == 0) return 0;
  const TraceRow& w = last();
  return 0.0 - (s_.problem.cost == CostMode::eq2 ? w.cost.eq2 : w.cost.positive_work);  // 0, not −0, for no work
}

void Env::observation(double* out) const {
  constexpr double kDeg = 180 / M_PI;
  const int n = knuckles();
  for (int j = 0; j < n; ++j) {
    out[j] = ls_.seen.theta_rad[j] * kDeg;
    out[n + j] = ls_.controls.p_psi[j];
  }
  out[2 * n] = ls_.controls.t_n;
}

void Env::observation_bounds(double* low, double* high) const {
  FingerState top;
  const int n = knuckles();
  for (int j = 0; j < n; ++j) top.p[j] = nominal_->pressure_steps(j);
  top.t = nominal_->tension_steps();
  const Joints p = nominal_->pressures_psi(top);
  for (int j = 0; j < n; ++j) {
    low[j] = -180, high[j] = 180;
    low[n + j] = 0, high[n + j] = std::max(p[j], s_.finger.pressure_max_psi[j]);
  }
  low[2 * n] = 0, high[2 * n] = std::max(nominal_->tension_n(top), s_.finger.tension_max_n);
}

std::vector<double> Env::pose(int nq) const {
  if (!world_) throw std::logic_error("FingerEnv.render() before reset()");
  if (plant_) {
    const std::vector<double> st = plant_->state();  // time, then qpos
    return {st.begin() + 1, st.begin() + 1 + std::min<ptrdiff_t>(nq, static_cast<ptrdiff_t>(st.size()) - 1)};
  }
  const Joints& q = ls_.seen.true_theta();
  return {q.data(), q.data() + q.size()};
}

namespace {
int pool_size(int threads, int n) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return std::max(1, std::min(threads > 0 ? threads : cores, n));
}
}  // namespace

VectorEnv::VectorEnv(const Scenario& s, EnvWorld world, int n, int threads, bool strict_actions)
    : ended_(static_cast<size_t>(std::max(n, 0)), 0), pool_(pool_size(threads, n)), strict_(strict_actions) {
  if (n < 1) throw InputError("VectorFingerEnv", "num_envs", "expected at least 1 environment, got " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    EnvOptions o;
    o.strict_actions = strict_actions;
    o.record_trace = false;
    o.seed_offset = static_cast<uint64_t>(i);
    o.seed_stride = static_cast<uint64_t>(n);
    envs_.push_back(std::make_unique<Env>(s, world, o));
  }
}

void VectorEnv::reset(std::optional<uint64_t> seed, double* obs) {
  std::vector<std::optional<uint64_t>> seeds(envs_.size());
  if (seed)
    for (size_t i = 0; i < seeds.size(); ++i) seeds[i] = *seed + i;
  reset(seeds, obs);
}

void VectorEnv::reset(const std::vector<std::optional<uint64_t>>& seeds, double* obs) {
  if (seeds.size() != envs_.size())
    throw InputError("VectorFingerEnv.reset", "seed", "expected " + std::to_string(envs_.size()) + " seeds, got " +
                                                          std::to_string(seeds.size()));
  needs_reset_ = true;
  run([&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      envs_[i]->reset(seeds[i]);
      envs_[i]->observation(obs + i * static_cast<size_t>(envs_[i]->observation_size()));
      ended_[i] = 0;
    }
  });
  needs_reset_ = false;
}

void VectorEnv::step(const int* actions, double* obs, double* reward, bool* terminated, bool* truncated, bool* applied) {
  if (needs_reset_) throw std::logic_error("VectorFingerEnv.step() after a failed step or before reset(): call reset()");
  // Every action is checked before any environment moves, so a refused batch changes nothing.
  for (size_t i = 0; i < envs_.size(); ++i) {
    if (actions[i] < 0 || actions[i] >= envs_[i]->num_actions())
      throw InputError("VectorFingerEnv.step", "actions[" + std::to_string(i) + "]",
                       "expected an integer in [0, " + std::to_string(envs_[i]->num_actions()) + "), got " +
                           std::to_string(actions[i]));
    if (strict_ && !ended_[i] && !envs_[i]->available(actions[i]))
      throw InputError("VectorFingerEnv.step", "actions[" + std::to_string(i) + "]",
                       std::to_string(actions[i]) + " (" + action_name(actions[i], envs_[i]->knuckles()) +
                           ") would leave the control limits (strict_actions); see action_masks()");
  }
  // A failure inside a world (MuJoCo's) leaves the batch half stepped: the vector must be reset.
  needs_reset_ = true;
  run([&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      Env& env = *envs_[i];
      if (ended_[i]) {
        env.reset();
        reward[i] = 0;
        terminated[i] = truncated[i] = applied[i] = false;
      } else {
        applied[i] = env.step(actions[i]);
        reward[i] = env.reward();
        terminated[i] = env.terminated();
        truncated[i] = env.truncated();
      }
      ended_[i] = terminated[i] || truncated[i];
      env.observation(obs + i * static_cast<size_t>(env.observation_size()));
    }
  });
  needs_reset_ = false;
}

void VectorEnv::run(const std::function<void(size_t, size_t)>& fn) {
  // A batch this long (wall time on one thread) is worth the pool's wake-up and wait, which costs
  // far less; the next batch is like this one (the same world, the same n).
  constexpr double kPoolAbove_s = 200e-6;
  const auto t0 = std::chrono::steady_clock::now();
  if (on_pool_) pool_.run(envs_.size(), fn);
  else fn(0, envs_.size());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double one_thread_s = on_pool_ ? s * pool_.threads() : s;
  on_pool_ = pool_.threads() > 1 && one_thread_s > kPoolAbove_s;
}

}  // namespace knuckle
