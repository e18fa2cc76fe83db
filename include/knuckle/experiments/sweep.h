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

#include "knuckle/scenario/scenario.h"
#include "knuckle/records/trials.h"

namespace knuckle {

// The most threads a sweep may use (a thread each costs a MuJoCo model and data).
constexpr int kMaxJobs = 256;

// What `knuckle sweep` runs (the trials, TrialPlan) and how: threads, shards, output, plots.
struct SweepOptions : TrialPlan {
  std::string models_dir = "models";
  std::string out_dir = "out/sweep";
  int jobs = 0;            // threads; 0 = the machine's cores; at most kMaxJobs
  int shard = 0, shards = 1;  // run trials with index % shards == shard
  bool plant_variants = true;  // plant_variants.csv/.md: Eq. 1 against each plant option (MuJoCo world)
  bool quiet = false;      // no progress on stderr
  int grasp_sigma_trials = 10, grasp_size_trials = 5;  // --grasp-test
  bool grasp_limits = true;                            // --grasp-test: the limits' ladders too
  // The matplotlib script that draws the PNGs into the output folder before it is renamed into
  // place, and the interpreter that runs it; an empty script draws nothing.
  std::string plot_script, python = "/usr/bin/python3";
};

// Runs this shard's trials (in parallel) and writes the folder OUT (files.h: whole or not at all,
// replacing only an earlier output of knuckle's): trials.csv and the Fig. 6 paths it ran; with one
// shard, also the tables and the plots. Returns the results in index order.
std::vector<TrialResult> run_sweep(const SweepOptions& o);
// Joins shard folders' trials.csv (checking that every trial is there exactly once) into OUT, with
// the tables and plots.
void merge_sweep(const std::vector<std::string>& shard_dirs, const SweepOptions& o);

}  // namespace knuckle
