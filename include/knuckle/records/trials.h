// The trials of `knuckle sweep` as data: their numbering and seeds, their CSV (trials.csv), and
// the merge of shards. No simulation here (sweep.h runs them), so the merger is fuzzed on its own.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "knuckle/planners/plan_result.h"


namespace knuckle {

// The world a sweep's trials execute in: the MuJoCo closed loop (episodes) or the quasi-static
// Eq. 1 world of `knuckle plan`.
enum class SweepWorld { mujoco, quasi_static };
const char* to_string(SweepWorld w);

// Which trials a sweep numbers: how many of each experiment, in which world, from which seed.
struct TrialPlan {
  SweepWorld world = SweepWorld::mujoco;
  uint64_t seed = 1;  // every trial's seed derives from it and the trial's index
  int table1_trials = 10, fig7_trials = 3, fig8_trials = 10;
  // The noise rows (noise.csv/.md): per trial of both grasps, stiffness error per action
  // and per episode, σ = 0.05, 0.10, 0.20, gravity on and off (the quasi-static world has none:
  // off only), each against its exact reference. 0: none.
  int noise_trials = 10;
  // The parts to run (kSweepParts), none: all. Trials keep the numbers and seeds of the whole sweep,
  // so Table I alone gives the rows of Table I in the whole sweep.
  std::vector<std::string> only;
  bool runs(const std::string& part) const;
};

// The parts of a sweep `only` may name: the paper's Table I and Figs. 4-8, the noise rows, the
// plant variants (plant_variants.csv) and the sensing rows (sensing.csv; both MuJoCo world).
inline const std::vector<std::string> kSweepParts = {"table1", "fig4", "fig5", "fig6", "fig7",
                                                     "fig8",   "noise", "variants", "sensing"};

struct Trial {
  int index = 0;
  std::string experiment;  // table1 | fig7 | fig8
  std::string grasp;       // pinch | wrap
  double neutral1_deg = 0;
  double sigma = 0;
  int trial = 0;
  uint64_t seed = 0;
  std::string world = "mujoco";  // to_string(SweepWorld)
  // The noise rows' settings; the paper's experiments keep the scenario's (per action, its gravity).
  std::string noise = "scenario";    // plant.noise: per_action | per_episode | scenario
  std::string gravity = "scenario";  // plant.gravity: on | off | scenario
};

// What a noise row measures a trial against, on the trial's seed: per episode the
// oracle's Eq. 1 cost (the exact Eq. 1 optimum knowing the draw; in MuJoCo the plant's, not executed
// there), per action the lattice MDP's policy run as the planner in the trial's own world. The
// paper's experiments have none.
struct TrialReference {
  std::string status = "none";  // none | reached | unreachable | cut_off
  double cost_pw = 0;           // positive work, N·mm
  double expected_pw = NAN;     // per action: the MDP's expected cost (N·mm); per episode: NaN
};

struct TrialResult {
  Trial trial;
  std::string status, reason;
  int steps = 0;
  double cost_pw = 0, cost_eq2 = 0, planning_s = 0, wall_s = 0;
  int free_reversals = 0;
  TrialReference reference;
  std::vector<TraceRow> path;  // kept for Fig. 6 trials only
};

std::vector<Trial> sweep_trials(const TrialPlan& o);
// The trials of the parts o.only names, numbered as in sweep_trials: Fig. 6 runs the first Table I
// trial of each grasp (the path it draws).
std::vector<Trial> selected_trials(const TrialPlan& o);

// trials.csv: its text, and back (InputError naming the file, line and column).
std::string trials_csv(const std::vector<TrialResult>& rs);
std::vector<TrialResult> parse_trials(const std::string& text, const std::string& source);

// Joins shards (each `sources[k]` names shard k in errors): every trial of `all` exactly once,
// each as the sweep defines it (experiment, grasp, neutral, σ, seed). InputError otherwise.
std::vector<TrialResult> merge_trials(const std::vector<std::vector<TrialResult>>& shards,
                                      const std::vector<std::string>& sources, const std::vector<Trial>& all);

}  // namespace knuckle
