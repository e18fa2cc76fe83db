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
  // Read from a trace: its line there and how many numbers its MuJoCo state held (0: not read
  // from a trace, nothing to check against a model).
  int line = 0;
  size_t state_size = 0;
};

struct RecordedEpisode {
  Scenario scenario;
  std::vector<RecordedStep> steps;
  std::string run_dir;       // the run folder it was read from; empty for one recorded in memory
  std::string trace_source;  // the trace it was read from, for messages ("" if none)
};

// Parses a trace.csv's text for scenario `s` (its limits bound the controls); `source` names it
// in errors. Throws InputError naming the file, the line and the column: a text cut off (its
// last line not ended), rows not numbered 0, 1, 2, …, MuJoCo states of differing sizes.
std::vector<RecordedStep> parse_recorded_trace(const std::string& text, const std::string& source, const Scenario& s);

// Reads RUN_DIR/scenario.yaml, RUN_DIR/trace.csv and RUN_DIR/summary.json, whose step count the
// trace must match. Throws InputError naming the file and what is wrong.
RecordedEpisode read_run_folder(const std::string& dir);

// Throws InputError naming the trace, the line and the column 'mj_state' unless every step read
// from a trace holds exactly `size` numbers: the state (time, qpos, qvel, act) of `model`, the
// model the episode is drawn with (the reader knows no MuJoCo; the renderer knows the size).
void check_state_size(const RecordedEpisode& e, size_t size, const std::string& model);

}  // namespace knuckle
