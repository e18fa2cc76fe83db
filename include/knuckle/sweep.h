// `knuckle sweep`: the paper's experiments on the closed loop (docs/results.md).
//   Table I  pinch and wrap at σ = 0, 10 trials: planning time and cost, mean and sd
//   Fig. 6   the controls along the path of the first Table I trial of each grasp
//   Fig. 7   neutral proximal angle 25°…60° in 5° steps, both grasps: cost and time (unreachable marked)
//   Fig. 8   σ = 0…0.10 in 0.02 steps at neutral (45°, 0°, 0°), both grasps: cost and time
// Trials are numbered once; each one's seed derives from its number, so results do not depend on
// how many threads run them or on how the trials are sharded.
#pragma once

#include <string>
#include <vector>

#include "knuckle/scenario.h"
#include "knuckle/trials.h"

namespace knuckle {

// Runs this shard's trials (in parallel) and writes the folder OUT (files.h: whole or not at all,
// replacing only an earlier output of knuckle's): trials.csv and the Fig. 6 paths it ran; with one
// shard, also the tables and the plots. Returns the results in index order.
std::vector<TrialResult> run_sweep(const SweepOptions& o);
// Joins shard folders' trials.csv (checking that every trial is there exactly once) into OUT, with
// the tables and plots.
void merge_sweep(const std::vector<std::string>& shard_dirs, const SweepOptions& o);
// table1/fig7/fig8 .csv and .md (name → text) from the trials.
std::vector<std::pair<std::string, std::string>> aggregate_sweep(const std::vector<TrialResult>& rs);
// `--grasp-test`: the gripper's hold rate over σ (per-episode stiffness error, nominal
// objects) and over object size (σ = 0.05); OUT/grasp_test.csv and .md.
void run_grasp_test(const SweepOptions& o);

}  // namespace knuckle
