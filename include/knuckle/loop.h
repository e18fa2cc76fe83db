// The one plan–act–observe loop (docs/DESIGN.md §6): `plan` (the quasi-static world), `episode`
// (the MuJoCo world) and the gripper (two fingers and an object) all run here. Stopping rules,
// the reachability verdicts, reversal counts, costs on what was observed and the trace rows live
// in it once; what differs between them is the World, the Estimator and the Planner.
#pragma once

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "knuckle/belief.h"
#include "knuckle/cost.h"
#include "knuckle/estimator.h"
#include "knuckle/finger_problem.h"
#include "knuckle/mcts.h"
#include "knuckle/planner.h"
#include "knuckle/rng.h"

namespace knuckle {

// One lattice point of the controls, as indices and in the paper's units.
struct Controls {
  std::array<int, 3> p_idx{0, 0, 0};
  int t_idx = 0;
  Eigen::Vector3d p_psi = Eigen::Vector3d::Zero();
  double t_n = 0;
  int action = -1;  // the action that led here (−1: the start)
};

// What the world shows after the controls settle.
struct Sensed {
  Eigen::Vector3d theta_rad = Eigen::Vector3d::Zero();
  // The stiffness Eq. 2 charges this step with (N·mm/rad): the quasi-static world's drawn K, the
  // MuJoCo world's map K(P) (what the knuckle is calibrated to; the plant's error is unseen).
  Eigen::Vector3d k_cost_nmm_per_rad = Eigen::Vector3d::Zero();
  // With sensor noise, theta_rad is the reading and this the true angle (costs are charged on it).
  Eigen::Vector3d theta_true_rad = Eigen::Vector3d::Zero();
  bool noisy = false;
  const Eigen::Vector3d& true_theta() const { return noisy ? theta_true_rad : theta_rad; }
};

// What really executes an action. Its own randomness is its own (seeded) stream.
class World {
 public:
  virtual ~World() = default;
  virtual Sensed start() = 0;  // the start pose at P = 0, T = 0
  virtual Sensed execute(const Controls& c) = 0;
  // The finger as calibrated: costs are deflections from its neutral pose.
  virtual const FingerParams& finger() const = 0;
  virtual const char* name() const = 0;  // for messages: "MuJoCo", "Eq. 1"
  // Its readings are noisy (a sensor's noise): a goal point's reading can still pass, so the loop
  // gives no "unreachable in the plant" verdict.
  virtual bool noisy() const { return false; }
};

// The per-episode stiffness error of the quasi-static world seeded `seed`: each knuckle's factor
// (1 + σ ε), drawn once (the first draws of the world's stream). What the oracle plans on.
Eigen::Vector3d episode_stiffness_factors(double sigma, uint64_t seed);
// `finger` with its stiffness scaled by those factors and no noise left: the finger as it is.
FingerParams with_stiffness_factors(FingerParams finger, const Eigen::Vector3d& factors);

// Eq. 1 as the world. Per action (paper Fig. 4): the stiffness drawn afresh for every executed
// step. Per episode: each knuckle's error drawn once at construction (episode_stiffness_factors),
// the same for the whole run, and unknown to the planner (plant.noise, as in MuJoCo).
class QuasiStaticWorld final : public World {
 public:
  QuasiStaticWorld(const Belief& truth, uint64_t seed, PlantNoise noise = PlantNoise::per_action);
  Sensed start() override;
  Sensed execute(const Controls& c) override;
  const FingerParams& finger() const override { return calibrated_; }
  const char* name() const override { return "Eq. 1"; }
  const Eigen::Vector3d& stiffness_factors() const { return factors_; }  // per episode; else ones

 private:
  static Belief as_it_is(Belief truth, const Eigen::Vector3d& factors);

  FingerParams calibrated_;
  PlantNoise noise_;
  Eigen::Vector3d factors_;
  FingerProblem problem_;  // per action: the truth; per episode: the finger as it is, no noise
  Rng rng_;
  FingerState state_;
};

// A world read through a noisy joint-angle sensor (plant.sensor_noise_deg): every reading is the
// inner world's angle plus N(0, σ²) per joint, from its own seeded stream; the truth rides along.
// At σ = 0 it is the inner world exactly (nothing drawn), so every run goes through one.
class NoisySensorWorld final : public World {
 public:
  NoisySensorWorld(World& inner, double sigma_deg, uint64_t seed);
  Sensed start() override { return read(inner_.start()); }
  Sensed execute(const Controls& c) override { return read(inner_.execute(c)); }
  const FingerParams& finger() const override { return inner_.finger(); }
  const char* name() const override { return inner_.name(); }
  bool noisy() const override { return sigma_rad_ > 0; }

 private:
  Sensed read(Sensed s);
  World& inner_;
  double sigma_rad_;
  Rng rng_;
};

// Chooses the action for one step.
class Planner {
 public:
  virtual ~Planner() = default;
  // `prob` is the belief at this step, `root` the observed state in its frame; `step` counts from 0.
  // SearchStats::action is −1 if there is none. A search stops at `deadline` (the run's cut-off)
  // and says so (SearchStats::cut_off); a planner that does not search may ignore it.
  virtual SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) = 0;
  // After the chosen step was executed: the angles the belief's Eq. 1 predicted for it and those the
  // world showed (rad). run_loop tells every planner; the default ignores it.
  virtual void outcome(const Eigen::Vector3d& /*predicted_rad*/, const Eigen::Vector3d& /*seen_rad*/) {}
};

// The MCTS. reuse_tree: one tree for the whole run (its transposition table carries over; only
// valid while the belief stays the same), seeded from streams::kPlanner; otherwise a fresh tree
// every step, seeded from streams::kEpisodePlannerBase + step (the belief changes every step).
// It remembers the roots it was asked about where a return is useless
// (FingerProblem::revisit_is_useless) and closes them to every later search of the run, and it
// never undoes its last step by a free reversal (FingerProblem::is_free_reversal). A run starts
// at step 0.
// Probe (planner.probe_sd, probe_tension_n; why: docs/DESIGN.md §6): the run opens with T+ steps,
// chosen without a search, while no knuckle is pressurised, the next tension is within
// probe_tension_n and the belief is unsure of a knuckle's stiffness (FingerProblem::stiffness_sd
// above probe_sd); the first step a search chooses ends it for the run.
struct ProbeRule {
  double sd = 0;         // 0: never probe
  double tension_n = 0;  // the highest tension a probe goes to
};
// Hold the course (planner.undo_surprise_deg; why: docs/DESIGN.md §6): under positive work and a
// belief without transition noise (its finger.sigma 0), a step chosen by a search whose outcome
// (Planner::outcome) was predicted within surprise_rad on every joint is not undone at the next step.
struct ConsistencyRule {
  double surprise_rad = 0;  // 0: off
};
class MctsPlanner final : public Planner {
 public:
  // root_particles > 0: where the belief is unsure of the stiffness (stiffness_sd > 0) each search
  // is root-sampled over that many particles (root_sampling.h); 0: certainty equivalence.
  MctsPlanner(const MctsSettings& settings, uint64_t seed, bool reuse_tree, ProbeRule probe = {},
              ConsistencyRule consistency = {}, int root_particles = 0);
  // The scenario's planner in a closed loop: its MCTS settings, seed and both rules; the tree is kept
  // from step to step exactly while `estimator` does not correct the belief (docs/DESIGN.md §6).
  MctsPlanner(const PlannerParams& p, const Estimator& estimator);
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) override;
  void outcome(const Eigen::Vector3d& predicted_rad, const Eigen::Vector3d& seen_rad) override;

 private:
  MctsSettings settings_;
  uint64_t seed_;
  bool reuse_;
  ProbeRule probe_;
  ConsistencyRule consistency_;
  double surprise_rad_ = INFINITY;  // the last executed step's largest |seen − predicted|
  bool probing_ = true;              // the run has not yet left its probe (ProbeRule)
  int root_particles_ = 0;
  std::unique_ptr<Mcts<FingerProblem>> tree_;
  const FingerProblem* tree_problem_ = nullptr;
  std::vector<uint64_t> closed_;  // lattice keys (the same on every step's problem)
  int last_action_ = -1;          // chosen at the previous step (executed by the loop)
};

// A plan made beforehand, executed as it is (open loop: the gripper).
class ReplayPlanner final : public Planner {
 public:
  explicit ReplayPlanner(std::vector<int> actions) : actions_(std::move(actions)) {}
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline& deadline) override;

 private:
  std::vector<int> actions_;
};

// When a run ends short of its goal. The cut-off is a deadline: checked between steps and by the
// planner's search itself (Deadline), so a long search ends there too; a run it ends is cut off, and
// a run it does not end is what it would be on any machine.
struct Stop {
  int step_cap = 600;
  double cutoff_s = 100;  // wall seconds since `started`
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  bool at_goal = true;    // false: run until the planner has no action (an open-loop plan)
  Deadline deadline() const { return Deadline::after(cutoff_s, started); }
};
// The reason a run the cut-off ended gives.
std::string cutoff_reason(double cutoff_s);

struct LoopResult : RunSummary {
  std::vector<TraceRow> steps;  // row 0 is the start
};

// Called after the start and after every step, while the world still shows that step (so a
// caller can record what only its world knows: the MuJoCo state, contacts).
using Recorder = std::function<void(const TraceRow&)>;

// Where a run stands between steps: the controls applied and what the world showed after them.
struct LoopState {
  Controls controls;
  Sensed seen;
};

// The loop's own steps, which run_loop is made of and a driver outside it uses too (the Python
// environment, python/knuckle/env.py, executes one action per call with them).
// Starts the world at P = 0, T = 0: the start row.
TraceRow start_world(World& world, const FingerProblem& nominal, LoopState& st);
// The exact control change of `action` (it must be available at st.controls), executed in the world
// until settled; the row records it, Eq. 2 on the observed angles (deflections from the world's
// calibrated neutral pose), the prediction of `predicted_by`'s Eq. 1. Leaves plan_s to the caller.
TraceRow execute_action(World& world, const FingerProblem& nominal, const FingerParams& predicted_by,
                        const TraceRow& prev, int action, LoopState& st);
// The planner's root at controls (p, t) from the world's deflection (the reading less the world's
// calibrated neutral pose, rad): in the corrected model's frame or the world's, as the estimator asks
// (Estimator::root_in_model_frame); `believed_neutral_rad` is the neutral pose of the belief `prob`
// was built from (θ0 + the estimated offset), `nominal_neutral_rad` the uncorrected one.
FingerState planner_root(const FingerProblem& prob, const Estimator& estimator, const std::array<int, 3>& p, int t,
                         const Eigen::Vector3d& deflection_rad, const Eigen::Vector3d& nominal_neutral_rad,
                         const Eigen::Vector3d& believed_neutral_rad);
// The goal test of the nominal model on what the world shows.
bool at_goal(const FingerProblem& nominal, const LoopState& st);

// Plans on `nominal` corrected by `estimator`, executes in `world`, observes, replans, until the
// goal (judged on the nominal model), the step cap, the cut-off or an unreachable verdict.
LoopResult run_loop(World& world, const Belief& nominal, Estimator& estimator, Planner& planner, const Stop& stop,
                    const Recorder& record = nullptr);

}  // namespace knuckle
