#include "knuckle/episode.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "knuckle/estimator.h"
#include "knuckle/finger_problem.h"
#include "knuckle/loop.h"
#include "knuckle/mujoco_world.h"
#include "knuckle/trace.h"
#include "knuckle/mcts.h"
#include "knuckle/plant.h"
#include "knuckle/quasi_static.h"
#include "knuckle/stiffness.h"
#include "knuckle/files.h"
#include "knuckle/json.h"
#include "knuckle/trace.h"

namespace knuckle {
// The planner's transition noise (belief.h, planner_belief) is what the plant really redraws at
// every action. A per-episode error is a bias: the same lattice point shows the same angles every
// time, so dithering for a lucky draw never ends; the estimator follows it instead.

MujocoWorld::MujocoWorld(Plant& plant, const FingerParams& calibrated) : plant_(plant), f_(calibrated) {}

Sensed MujocoWorld::start() {
  last_ = plant_.observe();
  return {last_.theta_rad, ideal_stiffness(f_, Eigen::Vector3d::Zero())};
}

Sensed MujocoWorld::execute(const Controls& c) {
  last_ = plant_.execute(c.p_psi, c.t_n);
  return {last_.theta_rad, ideal_stiffness(f_, c.p_psi)};
}

EpisodeResult run_episode(const Scenario& s, Planner* given) {
  Stop stop;  // the clock starts before the plant loads
  stop.step_cap = s.planner.step_cap;
  stop.cutoff_s = s.planner.cutoff_s;
  EpisodeResult r;
  Plant plant(plant_world(s));
  plant.set_deadline(stop.deadline());
  r.plant_factor = plant.stiffness_factor();
  MujocoWorld mujoco(plant, s.finger);
  NoisySensorWorld world(mujoco, s.plant.sensor_noise_deg, Rng::derive(s.planner.seed, streams::kSensor));
  const Belief believed = planner_belief(s, s.plant.noise == PlantNoise::per_action);
  // Per action the plant redraws the stiffness every step: no offset is followed there unless asked,
  // and a posterior has no fixed factor to learn, so its prior is σ = 0 (f stays 1; it follows the
  // offset). Per episode the posterior learns the bias (estimator_settings).
  const PlannerParams estimate = estimator_settings(s.planner, s.plant.noise, believed.finger.sigma, s.finger.sigma);
  const std::unique_ptr<Estimator> estimator =
      make_estimator(estimate, s.finger, believed.finger.sigma,
                     s.plant.noise == PlantNoise::per_episode ? s.finger.sigma : 0.0, s.plant.sensor_noise_deg);
  MctsPlanner mcts(s.planner, *estimator);
  Planner& planner = given ? *given : mcts;
  const LoopResult lr = run_loop(world, believed, *estimator, planner, stop, [&](const TraceRow& w) {
    EpisodeRow row;
    static_cast<TraceRow&>(row) = w;  // what the loop recorded, then what only MuJoCo knows
    row.theta_eq1_rad = joint_angles(s.finger, w.p_psi, w.t_n);
    if (w.step > 0) {  // the start row keeps time 0 and "settled"
      row.sim_time_s = mujoco.last().time_s;
      row.settled = mujoco.last().settled;
    }
    row.offset_rad = estimator->offset_rad();
    row.stiffness_factor = estimator->stiffness_factor();
    row.mj_state = plant.state();
    r.rows.push_back(row);
  });
  static_cast<RunSummary&>(r) = lr;
  r.sim_s = mujoco.last().time_s;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stop.started).count();
  return r;
}

std::string episode_csv(const EpisodeResult& r) {
  std::ostringstream o;
  o << "step,action,p1_psi,p2_psi,p3_psi,t_n,theta1_deg,theta2_deg,theta3_deg,pred1_deg,pred2_deg,pred3_deg,"
       "eq1_1_deg,eq1_2_deg,eq1_3_deg,cost_eq2_nmm,cost_positive_work_nmm,cum_eq2_nmm,cum_positive_work_nmm,"
       "plan_s,sim_time_s,settled,offset1_deg,offset2_deg,offset3_deg,kfactor1,kfactor2,kfactor3,mj_state\n";
  char b[256];
  auto d3 = [&](const Eigen::Vector3d& v) {
    std::snprintf(b, sizeof b, "%.6f,%.6f,%.6f", v[0] * 180 / M_PI, v[1] * 180 / M_PI, v[2] * 180 / M_PI);
    return std::string(b);
  };
  for (const EpisodeRow& w : r.rows) {
    o << w.step << ',' << action_name(w.action);
    std::snprintf(b, sizeof b, ",%.4f,%.4f,%.4f,%.4f,", w.p_psi[0], w.p_psi[1], w.p_psi[2], w.t_n);
    o << b << d3(w.theta_rad) << ',' << d3(w.theta_pred_rad) << ',' << d3(w.theta_eq1_rad);
    std::snprintf(b, sizeof b, ",%.9g,%.9g,%.9g,%.9g,%.6f,%.4f,%d,", w.cost.eq2, w.cost.positive_work,
                  w.cumulative.eq2, w.cumulative.positive_work, w.plan_s, w.sim_time_s, w.settled ? 1 : 0);
    o << b << d3(w.offset_rad);
    std::snprintf(b, sizeof b, ",%.6f,%.6f,%.6f,", w.stiffness_factor[0], w.stiffness_factor[1], w.stiffness_factor[2]);
    o << b;
    // The MuJoCo state as one field of space-separated numbers (time qpos qvel act).
    for (size_t i = 0; i < w.mj_state.size(); ++i) {
      std::snprintf(b, sizeof b, "%s%.17g", i ? " " : "", w.mj_state[i]);
      o << b;
    }
    o << '\n';
  }
  return o.str();
}

std::string episode_summary_json(const Scenario& s, const EpisodeResult& r) {
  const EpisodeRow& f = r.rows.back();
  const double d = 180 / M_PI;
  const Json j = {
      {"goal", s.goal.name}, {"status", to_string(r.status)}, {"reason", r.reason}, {"seed", s.planner.seed},
      {"sigma", s.finger.sigma}, {"plant_noise", to_string(s.plant.noise)}, {"gravity", s.plant.gravity},
      {"adapt_stiffness", s.planner.adapt_stiffness}, {"steps", r.steps()}, {"cost_eq2_nmm", r.total().eq2},
      {"cost_positive_work_nmm", r.total().positive_work}, {"planning_s", r.planning_s}, {"wall_s", r.wall_s},
      {"sim_s", r.sim_s}, {"iterations", r.iterations}, {"reversals", r.reversals},
      {"pressure_reversals", r.pressure_reversals}, {"free_reversals", r.free_reversals}, {"probe_steps", r.probe_steps}, {"final_p_psi", json_vec3(f.p_psi)}, {"final_t_n", f.t_n},
      {"final_theta_deg", json_vec3(f.theta_rad * d)}, {"goal_deg", json_vec3(s.goal.angles_rad * d)},
      {"neutral_deg", json_vec3(s.finger.neutral_rad * d)}, {"plant_stiffness_factor", json_vec3(r.plant_factor)},
      {"estimated_stiffness_factor", json_vec3(f.stiffness_factor)}};
  return json_text(j);
}

std::string episode_summary_text(const Scenario& s, const EpisodeResult& r) {
  const EpisodeRow& f = r.rows.back();
  const double d = 180 / M_PI;
  char b[2048];
  std::snprintf(b, sizeof b,
                "episode          %s in MuJoCo (%s, gravity %s, sigma %.3g %s, seed %llu)\n"
                "status           %s%s%s\n"
                "steps            %d (reversals %d, of which pressure %d, free %d)\n"
                "cost eq2         %.3f N·mm (on the observed angles)\n"
                "cost pos. work   %.3f N·mm\n"
                "planning time    %.4f s (%ld iterations); wall %.3f s; simulated %.2f s\n"
                "final P          %.2f, %.2f, %.2f psi\n"
                "final T          %.2f N\n"
                "final theta      %.2f, %.2f, %.2f deg (goal %.2f, %.2f, %.2f)\n",
                s.goal.name.c_str(), s.plant.model_path.c_str(), s.plant.gravity ? "on" : "off", s.finger.sigma,
                to_string(s.plant.noise), static_cast<unsigned long long>(s.planner.seed), to_string(r.status),
                r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps(), r.reversals, r.pressure_reversals, r.free_reversals,
                r.total().eq2, r.total().positive_work, r.planning_s, r.iterations, r.wall_s, r.sim_s, f.p_psi[0],
                f.p_psi[1], f.p_psi[2], f.t_n, f.theta_rad[0] * d, f.theta_rad[1] * d,
                f.theta_rad[2] * d, s.goal.angles_rad[0] * d, s.goal.angles_rad[1] * d, s.goal.angles_rad[2] * d);
  if (f.theta_true_rad != f.theta_rad) {  // the readings above (a noisy sensor); what the finger really did
    char t[160];
    std::snprintf(t, sizeof t, "true theta       %.2f, %.2f, %.2f deg (the sensor's noise %.3g deg)\n",
                  f.theta_true_rad[0] * d, f.theta_true_rad[1] * d, f.theta_true_rad[2] * d, s.plant.sensor_noise_deg);
    return std::string(b) + probe_line(r) + t;
  }
  return std::string(b) + probe_line(r);
}

void write_run_folder(const std::string& dir, const Scenario& s, const EpisodeResult& r) {
  write_folder_atomic(
      dir, {{"trace.csv", episode_csv(r)}, {"summary.json", episode_summary_json(s, r)}, {"scenario.yaml", to_yaml(s)}},
      kRunFolderKind);
}

}  // namespace knuckle
