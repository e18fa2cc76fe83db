// A run folder as `knuckle episode --dir` writes it, read back (for `knuckle render`): the
// scenario as run and, per step, the controls, the prediction, the costs and the MuJoCo pose.
// No MuJoCo here: reading is checked input like a scenario, and fuzzed (tests/fuzz/).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/scenario.h"

namespace knuckle {

struct RecordedStep {
  int step = 0;
  std::string action;
  Eigen::Vector3d p_psi = Eigen::Vector3d::Zero();
  double t_n = 0;
  Eigen::Vector3d predicted_rad = Eigen::Vector3d::Zero();
  double cum_eq2 = 0, cum_positive_work = 0, sim_time_s = 0;
  std::vector<double> qpos;
};

struct RecordedEpisode {
  Scenario scenario;
  std::vector<RecordedStep> steps;
  std::string run_dir;  // the run folder it was read from; empty for one recorded in memory
};

// Parses a trace.csv's text for scenario `s` (its limits bound the controls); `source` names it
// in errors. Throws InputError naming the file, the line and the column.
std::vector<RecordedStep> parse_recorded_trace(const std::string& text, const std::string& source, const Scenario& s);

// Reads RUN_DIR/scenario.yaml and RUN_DIR/trace.csv. Throws InputError naming the file and what is wrong.
RecordedEpisode read_run_folder(const std::string& dir);

}  // namespace knuckle
