// Open-loop replay of a planned control sequence in MuJoCo, step by step beside Eq. 1: how a
// user sees where the quasi-static model holds.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/sim/plant.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

struct ControlRow {
  int step = 0;
  std::string action;
  Joints p_psi;
  double t_n = 0;
};

// Reads the controls of a trace written by `knuckle plan --out x.csv` (columns step, action,
// p1_psi, p2_psi, p3_psi, t_n; others are ignored), bounded by the scenario's control limits.
// Throws InputError naming file, line, column.
std::vector<ControlRow> read_trace_controls(const std::string& csv_path, const Scenario& s);

struct ReplayRow {
  ControlRow controls;
  Joints theta_mujoco_rad;
  Joints theta_eq1_rad;  // Eq. 1 with the ideal stiffness
  bool settled = false;
  double step_s = 0;  // simulated time of this step
};

struct ReplayResult {
  std::vector<ReplayRow> rows;  // row 0: the start (settled at zero controls)
  Joints max_abs_diff_rad;
  Joints mean_abs_diff_rad;
  double sim_s = 0, wall_s = 0;
  int unsettled = 0;  // steps that hit the dwell cap
};

ReplayResult replay(Plant& plant, const std::vector<ControlRow>& controls);
std::string replay_table(const ReplayResult& r);
std::string replay_csv(const ReplayResult& r);

}  // namespace knuckle
