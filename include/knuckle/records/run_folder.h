// The run folder, written and read in one place: what `knuckle episode --dir` and `knuckle gripper
// --dir` leave (scenario.yaml, trace.csv, summary.json, and the marker naming its kind, files.h), and
// its reading back for `knuckle render`: the scenario as run and, per step, the controls, the
// prediction, the costs and the MuJoCo pose. No MuJoCo here: an episode's record is plain data, and
// reading is checked input like a scenario, fuzzed (tests/fuzz/).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/problem/cost.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// A trace row (theta_rad: MuJoCo's settled angles; costs with the map's K(P) times the plant's
// drawn error) and what only the plant and the estimator know.
struct EpisodeRow : TraceRow {
  Joints theta_eq1_rad;   // plain Eq. 1, ideal stiffness
  double sim_time_s = 0;  // simulated time at the end of the step
  bool settled = true;
  Joints offset_rad;  // b after this step
  Joints stiffness_factor;  // f after this step
  std::vector<double> mj_state;  // time, qpos, qvel, act: enough to redraw the frame
};

struct EpisodeResult : RunSummary {
  std::vector<EpisodeRow> trace;  // row 0 is the settled start (PlanResult's name, and Python's)
  double wall_s = 0, sim_s = 0;
  Joints plant_factor;  // the plant's true per-episode factor
  std::string estimator = "none";  // the estimator that ran (belief.estimator, auto resolved)

  int steps() const { return static_cast<int>(trace.size()) - 1; }
  const StepCost& total() const { return trace.back().cumulative; }
  // The old name of `trace`, for one version.
  [[deprecated("EpisodeResult::rows is now EpisodeResult::trace, as in PlanResult")]]
  std::vector<EpisodeRow>& rows() { return trace; }
  [[deprecated("EpisodeResult::rows is now EpisodeResult::trace, as in PlanResult")]]
  const std::vector<EpisodeRow>& rows() const { return trace; }
};

// What a run folder's marker says it is (files.h): an episode's, the finger's or the gripper's.
constexpr const char* kRunFolderKind = "run folder of knuckle episode";

// A MuJoCo state (time, qpos, qvel, act) as one trace.csv field: space-separated, %.17g (exact).
std::string mj_state_field(const std::vector<double>& state);
std::string episode_csv(const EpisodeResult& r);
std::string episode_summary_json(const Scenario& s, const EpisodeResult& r);
// Writes DIR/trace.csv, DIR/summary.json and DIR/scenario.yaml (the scenario as run), building
// them in a sibling temporary folder that is renamed into place when complete.
void write_run_folder(const std::string& dir, const Scenario& s, const EpisodeResult& r);

// Writes DIR/trace.csv and DIR/summary.json as given and DIR/scenario.yaml (the scenario as run),
// whole or not at all (a sibling temporary folder renamed into place), marked kRunFolderKind.
void write_run_folder_files(const std::string& dir, const Scenario& s, const std::string& trace_csv,
                            const std::string& summary_json);

struct RecordedStep {
  int step = 0;
  std::string action;
  Joints p_psi;
  double t_n = 0;
  Joints predicted_rad;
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
