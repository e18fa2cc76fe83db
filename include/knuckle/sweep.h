// `knuckle sweep`: the paper's experiments on the closed loop (issue 4).
//   Table I  pinch and wrap at σ = 0, 10 trials: planning time and cost, mean and sd
//   Fig. 6   the controls along the path of the first Table I trial of each grasp
//   Fig. 7   neutral proximal angle 25°…60° in 5° steps, both grasps: cost and time (unreachable marked)
//   Fig. 8   σ = 0…0.10 in 0.02 steps at neutral (45°, 0°, 0°), both grasps: cost and time
// Trials are numbered once; each one's seed derives from its number, so results do not depend on
// how many threads run them or on how the trials are sharded.
#pragma once

#include <string>
#include <vector>

#include "knuckle/episode.h"
#include "knuckle/scenario.h"

namespace knuckle {

struct SweepOptions {
  std::string models_dir = "models";
  std::string out_dir = "out/sweep";
  int jobs = 0;            // threads; 0 = the machine's cores
  int shard = 0, shards = 1;  // run trials with index % shards == shard
  uint64_t seed = 1;
  int table1_trials = 10, fig7_trials = 3, fig8_trials = 10;
  bool quiet = false;      // no progress on stderr
  int grasp_sigma_trials = 10, grasp_size_trials = 5;  // --grasp-test
};

struct Trial {
  int index = 0;
  std::string experiment;  // table1 | fig7 | fig8
  std::string grasp;       // pinch | wrap
  double neutral1_deg = 0;
  double sigma = 0;
  int trial = 0;
  uint64_t seed = 0;
};

struct TrialResult {
  Trial trial;
  std::string status, reason;
  int steps = 0;
  double cost_pw = 0, cost_eq2 = 0, planning_s = 0, wall_s = 0;
  std::vector<EpisodeRow> path;  // kept for Fig. 6 trials only
};

std::vector<Trial> sweep_trials(const SweepOptions& o);
// Runs this shard's trials (in parallel) and writes OUT/trials.csv and the Fig. 6 paths it ran;
// with one shard, also the tables (aggregate). Returns the results in index order.
std::vector<TrialResult> run_sweep(const SweepOptions& o);
// Joins shard folders' trials.csv (checking that every trial is there exactly once) into OUT and
// aggregates.
void merge_sweep(const std::vector<std::string>& shard_dirs, const SweepOptions& o);
// Writes table1/fig7/fig8 .csv and .md from OUT/trials.csv.
void aggregate_sweep(const SweepOptions& o);
// `--grasp-test` (issue 6): the gripper's hold rate over σ (per-episode stiffness error, nominal
// objects) and over object size (σ = 0.05); OUT/grasp_test.csv and .md.
void run_grasp_test(const SweepOptions& o);

}  // namespace knuckle
