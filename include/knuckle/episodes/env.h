// The finger as an environment with Gymnasium's reset/step (the Python FingerEnv wraps it), and a
// vector of them stepped on a thread pool (VectorFingerEnv). One world, Eq. 1 or the MuJoCo plant,
// driven one action at a time by the loop's own steps (loop.h), so its costs and goal test are
// the CLI's: `knuckle plan`'s and `knuckle episode`'s actions replayed here give their costs.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "knuckle/io/parallel.h"
#include "knuckle/loop/loop.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/sim/plant.h"
#include "knuckle/worlds/world.h"

namespace knuckle {

enum class EnvWorld { quasi_static, mujoco };
// "quasi_static" or "mujoco"; anything else is an InputError naming `where`.
EnvWorld parse_env_world(const std::string& text, const std::string& where);
const char* to_string(EnvWorld w);

struct EnvOptions {
  // An action that would leave the control limits is an InputError, instead of Gymnasium's rule
  // that every action of the space can be stepped (there: a no-op that costs nothing).
  bool strict_actions = false;
  // Keep every row of the run (the trace, and the actions that restore it); false: the last row
  // only, for a vector of environments stepped millions of times.
  bool record_trace = true;
  // A reset without a seed takes the scenario's planner.seed + seed_offset the first time, and the
  // last seed + seed_stride after that (a vector's environments stay apart: offset i, stride n).
  uint64_t seed_offset = 0;
  uint64_t seed_stride = 1;
};

class Env {
 public:
  // θ_1..N (deg), P_1..N (psi), T (N): 2N + 1 numbers, at most kMaxObservationSize.
  static constexpr int kMaxObservationSize = 2 * kMaxKnuckles + 1;
  int knuckles() const { return s_.finger.knuckles(); }
  int observation_size() const { return 2 * knuckles() + 1; }
  int num_actions() const { return knuckle::num_actions(knuckles()); }

  Env(const Scenario& s, EnvWorld world, EnvOptions o = {});
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  // Starts a run. `seed` seeds the world's draws as planner.seed does in the CLI (the quasi-static
  // world's stiffness, the MuJoCo plant's per-episode error, the encoder); without one, see
  // EnvOptions::seed_offset.
  void reset(std::optional<uint64_t> seed = std::nullopt);
  // One of the 2N + 2 lattice actions (finger_problem.h: ±ΔP on a knuckle, ±ΔT). Returns whether it was
  // applied: one at a control limit leaves the controls where they are, costs nothing and still
  // counts as a step (an InputError with strict_actions). Throws std::logic_error before reset or
  // after the goal was reached.
  bool step(int action);

  bool available(int action) const;
  // Entries from num_actions() on are false.
  std::array<bool, FingerProblem::kMaxActions> action_mask() const;
  bool started() const { return world_ != nullptr; }
  bool terminated() const;  // the goal test passes on what the world shows
  bool truncated() const;   // planner.step_cap steps without it
  int steps() const { return steps_; }
  bool last_applied() const { return last_applied_; }
  // Minus the last step's cost in problem.cost (N·mm), on the observed angles; 0 at the start.
  double reward() const;
  // θ (deg, the reading), P (psi), T (N) into out[0 … 2N].
  void observation(double* out) const;
  // The box every observation lies in: θ in [−180, 180] deg, the controls from 0 to their lattice's
  // top (which can exceed the limit by a rounding: 50 × 0.1 psi).
  void observation_bounds(double* low, double* high) const;
  const TraceRow& last() const;
  // Every row since reset (row 0 the start), and the MuJoCo time of each (s; empty in Eq. 1's
  // world); with record_trace false, the last row only.
  const std::vector<TraceRow>& trace() const { return rows_; }
  const std::vector<double>& sim_time_s() const { return sim_time_s_; }
  // The actions stepped since reset (record_trace; the trace's): with seed() they restore the run
  // exactly.
  std::vector<int> actions() const;
  const LoopState& state() const { return ls_; }
  const Scenario& scenario() const { return s_; }
  uint64_t seed() const { return s_.planner.seed; }
  EnvWorld world() const { return world_kind_; }
  const EnvOptions& options() const { return o_; }
  const std::string& unreachable() const { return unreachable_; }  // the nominal model's verdict
  const Plant* plant() const { return plant_.get(); }  // the MuJoCo world's plant (else null)
  // The joint angles to draw (rad): MuJoCo's qpos (its first `nq`), or Eq. 1's true angles.
  std::vector<double> pose(int nq) const;

 private:
  void record(const TraceRow& w);

  Scenario s_;
  EnvWorld world_kind_;
  EnvOptions o_;
  std::unique_ptr<FingerProblem> nominal_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<World> inner_;  // the world itself, read through the sensor world_
  std::unique_ptr<World> world_;
  LoopState ls_;
  std::vector<TraceRow> rows_;
  std::vector<double> sim_time_s_;
  int steps_ = 0;
  bool last_applied_ = true;
  bool at_goal_ = false;       // the goal test on the state now (record)
  bool reset_before_ = false;  // a reset was asked for (the unseeded seed rule)
  bool broken_ = false;        // a step failed in the world
  std::string unreachable_;
};

// n environments stepped together, with Gymnasium's VectorEnv rules: batched arrays, and autoreset
// on the next step (Gymnasium 1.x's default, AutoresetMode.NEXT_STEP): the step after an
// environment terminated or was truncated resets it instead, ignoring its action, and returns the
// reset's observation with reward 0 and neither flag. Each environment's draws are its own seed's,
// so the thread count cannot change a result. A batch runs on the pool only when it is long enough
// to outweigh waking the threads: a batch of Eq. 1's closed-form steps is faster on one thread, one
// of MuJoCo's settles on all of them (docs/results.md measures both).
class VectorEnv {
 public:
  // Environment i's first unseeded reset takes planner.seed + i, each later one its last seed + n.
  VectorEnv(const Scenario& s, EnvWorld world, int n, int threads = 0, bool strict_actions = false);
  int size() const { return static_cast<int>(envs_.size()); }
  int threads() const { return pool_.threads(); }
  // Resets every environment: with a seed, environment i takes seed + i (Gymnasium's rule for an
  // int seed); `seeds` gives each its own (nullopt: its own next seed). obs: n × 7.
  void reset(std::optional<uint64_t> seed, double* obs);
  void reset(const std::vector<std::optional<uint64_t>>& seeds, double* obs);
  // One action per environment; writes n × 7 observations, n rewards, flags, and whether each
  // action was applied (an autoreset is not). A bad action (or, with strict_actions, one at a
  // limit) is refused before any environment moves; after any other failure (a world's) the
  // vector must be reset.
  void step(const int* actions, double* obs, double* reward, bool* terminated, bool* truncated, bool* applied);
  const Env& env(int i) const { return *envs_[static_cast<size_t>(i)]; }
  bool on_pool() const { return on_pool_; }  // whether the last batch ran on the pool

 private:
  // Runs fn over the environments, on the pool or on the caller's thread (on_pool_), and decides
  // from this batch's time where the next one runs.
  void run(const std::function<void(size_t, size_t)>& fn);

  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<char> ended_;  // ended at the last step: the next one resets it
  WorkerPool pool_;
  bool strict_;
  bool on_pool_ = false;
  bool needs_reset_ = true;  // before the first reset, and after a batch that threw
};

}  // namespace knuckle
