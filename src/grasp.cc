#include "knuckle/grasp.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "knuckle/episode.h"
#include "knuckle/loop.h"
#include "knuckle/plant.h"
#include "knuckle/quasi_static.h"
#include "knuckle/stiffness.h"
#include "knuckle/files.h"
#include "knuckle/json.h"
#include "knuckle/trace.h"

namespace knuckle {
namespace {
const char* kLinks[3] = {"proximal", "middle", "distal"};
const char* kFingers[2] = {"left", "right"};
std::string free_model_path(const Scenario& s) {
  const std::filesystem::path p(s.plant.model_path);
  return (p.parent_path() / "finger.xml").string();
}
}  // namespace

namespace {

// The gripper as the world: both fingers execute the controls with their own stiffness errors,
// and a free finger (finger.xml, the left finger's stiffness) runs in lockstep to measure what
// contact changes.
class GripperWorld final : public World {
 public:
  GripperWorld(Plant& gripper, Plant& free, const FingerParams& calibrated) : gripper_(gripper), free_(free), f_(calibrated) {}
  Sensed start() override {
    free_.set_stiffness_factor(gripper_.stiffness_factor());
    hand_ = gripper_.observe();
    free_obs_ = free_.observe();
    return {hand_.theta_rad, ideal_stiffness(f_, Eigen::Vector3d::Zero())};
  }
  Sensed execute(const Controls& c) override {
    hand_ = gripper_.execute(c.p_psi, c.t_n);
    free_.set_stiffness_factor(gripper_.stiffness_factor());
    free_obs_ = free_.execute(c.p_psi, c.t_n);
    return {hand_.theta_rad, ideal_stiffness(f_, c.p_psi)};
  }
  const FingerParams& finger() const override { return f_; }
  const char* name() const override { return "MuJoCo"; }
  const Observation& hand() const { return hand_; }
  const Observation& free() const { return free_obs_; }

 private:
  Plant &gripper_, &free_;
  const FingerParams& f_;
  Observation hand_, free_obs_;
};

}  // namespace

GraspResult run_grasp(const Scenario& s) {
  const auto t0 = std::chrono::steady_clock::now();
  GraspResult r;
  // The plan: one finger, the quasi-static model, no noise (the object and each knuckle's own
  // error are what the plant adds).
  Belief noise_free = nominal_belief(s);
  noise_free.finger.sigma = 0;
  const PlanResult plan = plan_mcts(noise_free, noise_free, s.planner);
  r.plan_status = plan.status;
  r.reason = plan.reason;

  Plant gripper(plant_world(s));
  PlantWorld free_world = plant_world(s);  // a lone finger (finger.xml) in the same world
  free_world.gripper.enabled = false;
  free_world.finger.sigma = 0;  // given the left finger's drawn stiffness each step instead
  free_world.plant.model_path = free_model_path(s);
  Plant free(free_world);
  GripperWorld world(gripper, free, s.finger);

  // Executed open loop: the plan's actions as they are, to its end (the planner cannot tell
  // "wrapped" from "not there yet", so the goal test does not stop it).
  std::vector<int> actions;
  for (size_t i = 1; i < plan.trace.size(); ++i) actions.push_back(plan.trace[i].action);
  NominalModel estimator;
  ReplayPlanner planner(actions);
  Stop stop;
  stop.step_cap = static_cast<int>(actions.size());
  stop.cutoff_s = std::numeric_limits<double>::infinity();
  stop.at_goal = false;
  run_loop(world, noise_free, estimator, planner, stop, [&](const TraceRow& w) {
    const Observation &o = world.hand(), &f = world.free();
    GraspRow row;
    row.step = w.step;
    row.action = w.action;
    row.p_psi = w.p_psi;
    row.t_n = w.t_n;
    row.theta_left_rad = o.finger_theta_rad[0];
    row.theta_right_rad = o.finger_theta_rad[1];
    row.theta_free_rad = f.theta_rad;
    row.theta_eq1_rad = joint_angles(s.finger, w.p_psi, w.t_n);
    for (const Plant::Contact& c : gripper.object_contacts()) {
      row.touching[c.finger * 3 + c.link] = true;
      int& first = r.first_contact_step[c.finger * 3 + c.link];
      if (first < 0) first = w.step;
    }
    row.fingers_touch = gripper.fingers_touch();
    r.fingers_ever_touch |= row.fingers_touch;
    row.sim_time_s = o.time_s;
    row.mj_state = gripper.state();
    r.rows.push_back(row);
  });
  if (plan.status == PlanStatus::unreachable) {
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  // The lift: the palm rises by lift_mm; held if the object rose with it (slip below the limit).
  const double palm0 = gripper.palm_z(), obj0 = gripper.object_pos()[2];
  gripper.lift(s.gripper.lift_mm * 1e-3, s.gripper.lift_time_s, s.gripper.hold_s, &r.lift_states);
  r.palm_rise_m = gripper.palm_z() - palm0;
  r.object_rise_m = gripper.object_pos()[2] - obj0;
  r.slip_m = r.palm_rise_m - r.object_rise_m;
  r.held = s.gripper.object != "none" && r.slip_m < s.gripper.max_slip_mm * 1e-3 && r.palm_rise_m > 0.5 * s.gripper.lift_mm * 1e-3;
  r.fingers_ever_touch |= gripper.fingers_touch();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string grasp_summary_text(const Scenario& s, const GraspResult& r) {
  const Eigen::Vector3d ce = r.contact_error_rad(), me = r.max_contact_error_rad();
  std::ostringstream o;
  char b[512];
  const double d = 180 / M_PI;
  std::snprintf(b, sizeof b, "grasp            %s of a %s (radius %.1f mm) by two fingers in MuJoCo (sigma %.3g %s)\n",
                s.goal.name.c_str(), s.gripper.object.c_str(), s.gripper.object_radius_mm, s.finger.sigma,
                to_string(s.plant.noise));
  o << b;
  std::snprintf(b, sizeof b, "plan             %s%s%s, %d steps (one finger, quasi-static, no object)\n",
                to_string(r.plan_status), r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps());
  o << b;
  o << "first contact    ";
  bool any = false;
  for (int k = 0; k < 6; ++k)
    if (r.first_contact_step[k] >= 0) {
      std::snprintf(b, sizeof b, "%s%s %s at step %d", any ? ", " : "", kFingers[k / 3], kLinks[k % 3], r.first_contact_step[k]);
      o << b;
      any = true;
    }
  o << (any ? "\n" : "none\n");
  std::snprintf(b, sizeof b,
                "contact error    %.2f, %.2f, %.2f deg at the end (left finger minus the free finger), max %.2f, %.2f, %.2f\n",
                ce[0] * d, ce[1] * d, ce[2] * d,
                me[0] * d, me[1] * d, me[2] * d);
  o << b;
  std::snprintf(b, sizeof b, "lift             palm +%.1f mm, object +%.1f mm, slip %.1f mm (limit %.1f)\n",
                r.palm_rise_m * 1e3, r.object_rise_m * 1e3, r.slip_m * 1e3, s.gripper.max_slip_mm);
  o << b;
  o << "verdict          " << (r.held ? "held" : "dropped") << (r.fingers_ever_touch ? " (the fingers touched each other)" : "")
    << "\n";
  return o.str();
}

std::string grasp_summary_json(const Scenario& s, const GraspResult& r) {
  const double d = 180 / M_PI;
  const Eigen::Vector3d ce = r.contact_error_rad() * d, me = r.max_contact_error_rad() * d;
  Json first = Json::object();
  for (int k = 0; k < 6; ++k) first[std::string(kFingers[k / 3]) + "_" + kLinks[k % 3]] = r.first_contact_step[k];
  const Json j = {
      {"goal", s.goal.name}, {"object", s.gripper.object}, {"object_radius_mm", s.gripper.object_radius_mm},
      {"sigma", s.finger.sigma}, {"seed", s.planner.seed}, {"plan_status", to_string(r.plan_status)},
      {"steps", r.steps()}, {"held", r.held}, {"palm_rise_mm", r.palm_rise_m * 1e3},
      {"object_rise_mm", r.object_rise_m * 1e3}, {"slip_mm", r.slip_m * 1e3}, {"fingers_touched", r.fingers_ever_touch},
      {"first_contact_step", first}, {"contact_error_deg", {ce[0], ce[1], ce[2]}},
      {"max_contact_error_deg", {me[0], me[1], me[2]}}, {"wall_s", r.wall_s}};
  return json_text(j);
}

std::string grasp_csv(const GraspResult& r) {
  std::ostringstream o;
  o << "step,action,p1_psi,p2_psi,p3_psi,t_n,left1_deg,left2_deg,left3_deg,right1_deg,right2_deg,right3_deg,"
       "free1_deg,free2_deg,free3_deg,eq1_1_deg,eq1_2_deg,eq1_3_deg,contacts,fingers_touch,sim_time_s,mj_state\n";
  char b[512];
  const double d = 180 / M_PI;
  for (const GraspRow& w : r.rows) {
    std::string contacts;
    for (int k = 0; k < 6; ++k)
      if (w.touching[k]) contacts += std::string(contacts.empty() ? "" : " ") + kFingers[k / 3] + "_" + kLinks[k % 3];
    std::snprintf(b, sizeof b, "%d,%s,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%s,%d,%.4f,",
                  w.step, action_name(w.action), w.p_psi[0], w.p_psi[1], w.p_psi[2], w.t_n, w.theta_left_rad[0] * d,
                  w.theta_left_rad[1] * d, w.theta_left_rad[2] * d, w.theta_right_rad[0] * d, w.theta_right_rad[1] * d,
                  w.theta_right_rad[2] * d, w.theta_free_rad[0] * d, w.theta_free_rad[1] * d, w.theta_free_rad[2] * d,
                  w.theta_eq1_rad[0] * d, w.theta_eq1_rad[1] * d, w.theta_eq1_rad[2] * d, contacts.c_str(),
                  w.fingers_touch ? 1 : 0, w.sim_time_s);
    o << b;
    for (size_t i = 0; i < w.mj_state.size(); ++i) {
      std::snprintf(b, sizeof b, "%s%.17g", i ? " " : "", w.mj_state[i]);
      o << b;
    }
    o << "\n";
  }
  return o.str();
}

void write_grasp_folder(const std::string& dir, const Scenario& s, const GraspResult& r) {
  write_folder_atomic(dir,
                      {{"trace.csv", grasp_csv(r)}, {"summary.json", grasp_summary_json(s, r)}, {"scenario.yaml", to_yaml(s)}},
                      kRunFolderKind);
}

}  // namespace knuckle
