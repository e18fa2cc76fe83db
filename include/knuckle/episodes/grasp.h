// Gripper episodes (docs/gripper.md). The pose plan: one finger's sequence on the quasi-static
// model; the hold plan: the squeeze the contact model (contact_model.h) says holds the object, or
// "cannot hold" before anything executes. Then either both fingers execute the pose plan as it is
// (gripper.control: open_loop, the baseline), or each finger runs its own closed loop on its
// angles and touch sensors (closed_loop): MCTS toward the pose until a grasp link touches, a wait
// for the other finger, the squeeze until friction carries hold_margin × the weight. Then the palm
// lifts and the grasp is judged.
//
// A free single finger (finger.xml, the left finger's stiffness) runs the left finger's controls in
// lockstep, so the angle error that contact causes is measured, not guessed: θ_left − θ_free.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "knuckle/model/hold_model.h"
#include "knuckle/problem/cost.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The grasp as planned before execution: the one-finger pose plan's last controls, then
// the contact model's squeeze: the least tension at those pressures at which the hold model
// (hold_model.h) carries hold_margin × the object's weight. `holds` false: the reason says why (the
// links never reach the object, or no tension up to the limit carries the margin; then t_hold_n is
// the tension that carries the most).
// Both fingers have the scenario's finger.knuckles knuckles; per-knuckle vectors have that size.
struct HoldPlan {
  bool holds = false;
  std::string reason;
  Joints p_psi;
  double t_pose_n = 0, t_hold_n = 0;  // at the end of the pose plan; with the squeeze
  // Each finger's predicted rest pose at t_hold_n, and each link's predicted contact force there.
  std::array<Joints, 2> theta_rad;
  std::array<Joints, 2> force_n;
  // The hold model's (hold_model.h) capacity at t_hold_n: the most weight it carries, as a multiple
  // of the object's and in N, and how far the object sinks under its own weight (mm).
  double capacity = 0, support_n = 0, weight_n = 0, predicted_slip_mm = 0;
};
HoldPlan plan_hold(const Scenario& s, const Joints& p_psi, double t_pose_n);

// The hold model on the scenario's gripper: both fingers' stiffness and tension, the links' weight
// if the plant has gravity, the object's weight and the slip limit from the gripper section.
HoldPrediction predict_hold(const Scenario& s, const std::array<Joints, 2>& k_nmm_per_rad, const std::array<double, 2>& t_n,
                            double max_load, const std::array<ContactEquilibrium, 2>* squeeze = nullptr);

struct GraspRow {
  int step = 0;
  int action = -1;        // the left finger's (−1: none this step, or the start)
  int right_action = -1;  // the right finger's (the closed loop: each finger its own)
  Joints p_psi;
  double t_n = 0;
  Joints theta_left_rad, theta_right_rad;
  Joints theta_free_rad;  // the same controls, no object
  Joints theta_eq1_rad;
  // [finger * N + link] for N knuckles, links from the proximal (0) to the distal (N − 1).
  std::array<bool, 2 * kMaxKnuckles> touching{};
  std::array<double, 2 * kMaxKnuckles> touch_n{};  // the links' touch sensors, N (zero without touch_sensors)
  Joints p_right_psi;    // the right finger's controls (closed loop:
  double t_right_n = 0;  // its own; p_psi/t_n are the left's)
  bool fingers_touch = false;
  double sim_time_s = 0;
  std::vector<double> mj_state;  // time, qpos, qvel, act
};

struct GraspResult {
  static std::array<int, 2 * kMaxKnuckles> never_touched() {
    std::array<int, 2 * kMaxKnuckles> a;
    a.fill(-1);
    return a;
  }
  PlanStatus plan_status = PlanStatus::cut_off;
  std::string reason;
  // The overall cut-off (planner.cutoff_s, from the start of the run) ended it: in the pose plan or
  // the closed loop, before the lift (`reason` stays the pose plan's).
  bool cut_off = false;
  std::vector<GraspRow> rows;  // row 0: the settled start
  // [finger * N + link], as GraspRow::touching; −1: never touched.
  std::array<int, 2 * kMaxKnuckles> first_contact_step = never_touched();
  double palm_rise_m = 0, object_rise_m = 0, slip_m = 0;
  bool held = false;
  bool object_lost = false;  // it sank more than 10 mm in the lift: pushed off the table, falling
  bool fingers_ever_touch = false;
  std::vector<std::vector<double>> lift_states;  // sampled during the lift (for video)
  double wall_s = 0;
  HoldPlan hold_plan;
  // The hold model at the controls both fingers ended on (capacity up to max(1, hold_margin)): its
  // verdict on the grasp the plant lifts. Empty if nothing executed.
  HoldPrediction executed_hold;
  std::string control;              // closed_loop | open_loop
  // Eq. 2 on each finger's observed angles with the calibrated K(P), as the episodes charge it.
  std::array<StepCost, 2> energy{};
  double grasp_time_s = 0;          // simulated time until the last control step settled
  double energy_pw_mean() const { return 0.5 * (energy[0].positive_work + energy[1].positive_work); }
  // Each finger's final angles minus the hold plan's prediction (where the plan says they touch).
  std::array<Joints, 2> plan_error_rad;

  int steps() const { return static_cast<int>(rows.size()) - 1; }
  int knuckles() const { return static_cast<int>(plan_error_rad[0].size()); }  // per finger
  // θ_left − θ_free at the last step, and its largest magnitude over the steps.
  Joints contact_error_rad() const { return rows.back().theta_left_rad - rows.back().theta_free_rad; }
  Joints max_contact_error_rad() const {
    Joints m = Joints::Zero(knuckles());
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
