// Gripper episodes (issue 6): the planner plans one finger's sequence on the quasi-static model
// (the object is not in it); both fingers of models/gripper.xml execute it in MuJoCo, each with its
// own stiffness error when σ > 0; then the palm lifts and the grasp is judged.
//
// Contact is where the quasi-static model ends. A free single finger (finger.xml, the left
// finger's stiffness) runs the same controls in lockstep, so the angle error that contact causes is
// measured, not guessed: θ_left − θ_free.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "knuckle/planner.h"
#include "knuckle/scenario.h"

namespace knuckle {

struct GraspRow {
  int step = 0;
  int action = -1;
  Eigen::Vector3d p_psi = Eigen::Vector3d::Zero();
  double t_n = 0;
  Eigen::Vector3d theta_left_rad = Eigen::Vector3d::Zero(), theta_right_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d theta_free_rad = Eigen::Vector3d::Zero();  // the same controls, no object
  Eigen::Vector3d theta_eq1_rad = Eigen::Vector3d::Zero();
  std::array<bool, 6> touching{};  // [finger * 3 + link], links: proximal, middle, distal
  bool fingers_touch = false;
  double sim_time_s = 0;
  std::vector<double> mj_state;  // time, qpos, qvel, act
};

struct GraspResult {
  PlanStatus plan_status = PlanStatus::cut_off;
  std::string reason;
  std::vector<GraspRow> rows;  // row 0: the settled start
  std::array<int, 6> first_contact_step{-1, -1, -1, -1, -1, -1};
  double palm_rise_m = 0, object_rise_m = 0, slip_m = 0;
  bool held = false;
  bool fingers_ever_touch = false;
  std::vector<std::vector<double>> lift_states;  // sampled during the lift (for video)
  double wall_s = 0;

  int steps() const { return static_cast<int>(rows.size()) - 1; }
  // θ_left − θ_free at the last step, and its largest magnitude over the steps.
  Eigen::Vector3d contact_error_rad() const { return rows.back().theta_left_rad - rows.back().theta_free_rad; }
  Eigen::Vector3d max_contact_error_rad() const {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const GraspRow& w : rows) m = m.cwiseMax((w.theta_left_rad - w.theta_free_rad).cwiseAbs());
    return m;
  }
};

GraspResult run_grasp(const Scenario& s);
std::string grasp_summary_text(const Scenario& s, const GraspResult& r);
std::string grasp_summary_json(const Scenario& s, const GraspResult& r);
std::string grasp_csv(const GraspResult& r);
void write_grasp_folder(const std::string& dir, const Scenario& s, const GraspResult& r);

}  // namespace knuckle
