#include "knuckle/episodes/episode.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "knuckle/estimators/estimator.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/loop/loop.h"
#include "knuckle/sim/mujoco_world.h"
#include "knuckle/records/trace.h"
#include "knuckle/mcts/mcts.h"
#include "knuckle/sim/plant.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/io/files.h"
#include "knuckle/io/json.h"
#include "knuckle/records/trace.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/worlds/noisy_sensor_world.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {
// The planner's transition noise (belief.h, planner_belief) is what the plant really redraws at
// every action. A per-episode error is a bias: the same lattice point shows the same angles every
// time, so dithering for a lucky draw never ends; the estimator follows it instead.

EpisodeResult run_episode(const Scenario& s, Planner* given) {
  Stop stop;  // the clock starts before the plant loads
  stop.step_cap = s.planner.step_cap;
  stop.cutoff_s = s.planner.cutoff_s;
  EpisodeResult r;
  Plant plant(plant_world(s));
  plant.set_deadline(stop.deadline());
  r.plant_factor = plant.stiffness_factor();
  MujocoWorld mujoco(plant, s.finger);
  const Sensing sensing = plant_sensing(s.plant);
  NoisySensorWorld world(mujoco, sensing, Rng::derive(s.planner.seed, streams::kSensor));
  const Belief believed = planner_belief(s, s.plant.noise == PlantNoise::per_action);
  const std::unique_ptr<Estimator> estimator =
      loop_estimator(s.belief.estimator, EstimatorLoop::episode, s.plant.noise, nominal_belief(s).finger, believed.finger.sigma,
                     s.planner.offset_drift_deg, sensing.reading_sd_deg());
  r.estimator = estimator->name();
  MctsPlanner mcts(s.planner, *estimator, sensing.reading_sd_deg() > 0,
                   s.plant.noise == PlantNoise::per_action && s.finger.sigma > 0);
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
    r.trace.push_back(row);
  });
  static_cast<RunSummary&>(r) = lr;
  r.sim_s = mujoco.last().time_s;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stop.started).count();
  return r;
}

std::string episode_summary_text(const Scenario& s, const EpisodeResult& r) {
  const EpisodeRow& f = r.trace.back();
  const double d = 180 / M_PI;
  char b[2048];
  std::snprintf(b, sizeof b,
                "episode          %s in MuJoCo (%s, gravity %s, sigma %.3g %s, seed %llu)\n"
                "status           %s%s%s\n"
                "steps            %d (reversals %d, of which pressure %d, free %d)\n"
                "cost eq2         %.3f N·mm (on the observed angles)\n"
                "cost pos. work   %.3f N·mm\n"
                "planning time    %.4f s (%ld iterations); wall %.3f s; simulated %.2f s\n"
                "final P          %s psi\n"
                "final T          %.2f N\n"
                "final theta      %s deg (goal %s)\n",
                s.goal.name.c_str(), s.plant.model == "generated" ? "the generated model" : s.plant.model_path.c_str(),
                s.plant.gravity ? "on" : "off", s.finger.sigma,
                to_string(s.plant.noise), static_cast<unsigned long long>(s.planner.seed), to_string(r.status),
                r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps(), r.reversals, r.pressure_reversals, r.free_reversals,
                r.total().eq2, r.total().positive_work, r.planning_s, r.iterations, r.wall_s, r.sim_s,
                joined(f.p_psi).c_str(), f.t_n, joined(f.theta_rad, "%.2f", d).c_str(), joined(s.goal.angles_rad, "%.2f", d).c_str());
  if (f.theta_true_rad != f.theta_rad) {  // the readings above (a noisy sensor); what the finger really did
    char t[160];
    std::snprintf(t, sizeof t, "true theta       %s deg (the reading's noise %.3g deg, plant.sensors %s)\n",
                  joined(f.theta_true_rad, "%.2f", d).c_str(), plant_sensing(s.plant).reading_sd_deg(),
                  to_string(s.plant.sensors));
    return std::string(b) + probe_line(r) + t;
  }
  return std::string(b) + probe_line(r);
}

}  // namespace knuckle
