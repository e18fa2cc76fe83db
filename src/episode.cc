#include "knuckle/episode.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "knuckle/estimator.h"
#include "knuckle/finger_problem.h"
#include "knuckle/mcts.h"
#include "knuckle/plant.h"
#include "knuckle/quasi_static.h"
#include "knuckle/stiffness.h"
#include "knuckle/files.h"
#include "knuckle/json.h"
#include "knuckle/trace.h"

namespace knuckle {
namespace {

// The planner's transition noise is what the plant really redraws at every action. A per-episode
// error is a bias: the same lattice point shows the same angles every time, so dithering for a
// lucky draw never ends; the estimator follows it instead.
double sigma_believed(const Scenario& s) { return s.plant.noise == PlantNoise::per_episode ? 0.0 : s.finger.sigma; }

}  // namespace

EpisodeResult run_episode(const Scenario& s) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  EpisodeResult r;
  // The nominal problem judges the goal and gives the control values; the planner plans on the
  // belief the estimator corrects (with the noise it believes in).
  const FingerProblem nominal(nominal_belief(s));
  Belief believed_nominal = nominal_belief(s);
  believed_nominal.finger.sigma = sigma_believed(s);
  Plant plant(s);
  r.plant_factor = plant.stiffness_factor();
  const std::unique_ptr<Estimator> model = make_estimator(s.planner, s.finger, sigma_believed(s));

  Observation obs = plant.observe();
  std::array<int, 3> p_idx{0, 0, 0};
  int t_idx = 0;

  EpisodeRow start;
  start.theta_obs_rad = start.theta_pred_rad = obs.theta_rad;
  start.theta_eq1_rad = joint_angles(s.finger, Eigen::Vector3d::Zero(), 0.0);
  start.mj_state = plant.state();
  model->observe(Eigen::Vector3d::Zero(), 0.0, obs.theta_rad, true);
  start.offset_rad = model->offset_rad();
  start.stiffness_factor = model->stiffness_factor();
  r.rows.push_back(start);

  r.reason = unreachable_reason(nominal);
  if (!r.reason.empty()) {
    r.status = PlanStatus::unreachable;
    r.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
    return r;
  }
  const MctsSettings settings = MctsSettings::from(s.planner);
  // Gravity can push a goal that Eq. 1 just reaches out of reach (wrap from 45°). The episode says
  // so, instead of dithering to the step cap, when the finger stands on a goal point of Eq. 1 (so
  // the offset is measured at the goal pose itself) and the model corrected by that offset has no
  // goal on the lattice, for this many steps in a row. Only without noise: under noise a lucky
  // draw can still pass the goal test, and the step cap decides.
  constexpr int kUnreachableSteps = 3;
  int without_goal = 0;
  for (int step = 0;; ++step) {
    if (nominal.is_goal(nominal.observed(p_idx, t_idx, obs.theta_rad))) {
      r.status = PlanStatus::reached;
      break;
    }
    if (step >= s.planner.step_cap) {
      r.status = PlanStatus::cut_off;
      r.reason = "the step cap of " + std::to_string(s.planner.step_cap) + " steps was reached";
      break;
    }
    if (std::chrono::duration<double>(clock::now() - t0).count() >= s.planner.cutoff_s) {
      r.status = PlanStatus::cut_off;
      r.reason = "the overall cut-off of " + std::to_string(s.planner.cutoff_s) + " s was reached";
      break;
    }
    // Plan on the corrected model; if the correction leaves it no goal on the lattice, plan on
    // the nominal one (the correction is an estimate, the nominal verdict said reachable).
    const Belief believed = model->corrected(believed_nominal);
    const FingerProblem corrected(believed);
    const bool judged = believed.finger.sigma == 0 && nominal.ideal_is_goal(p_idx, t_idx);
    without_goal = judged && !corrected.target().exists ? without_goal + 1 : 0;
    if (without_goal >= kUnreachableSteps) {
      const Eigen::Vector3d b = model->offset_rad() * (180 / M_PI);
      char off[160];
      std::snprintf(off, sizeof off, "%.2f, %.2f, %.2f deg", b[0], b[1], b[2]);
      const std::string why = unreachable_reason(corrected);
      r.status = PlanStatus::unreachable;
      r.reason = std::string("in the plant: with the angle offset MuJoCo shows (") + off +
                 ", what Eq. 1 leaves out, gravity above all) " + (why.empty() ? "no lattice point reaches the goal" : why);
      break;
    }
    const FingerProblem& prob = corrected.target().exists ? corrected : nominal;
    const FingerParams& prob_f = corrected.target().exists ? believed.finger : s.finger;
    Mcts<FingerProblem> mcts(prob, settings, Rng::derive(s.planner.seed, streams::kEpisodePlannerBase + static_cast<uint64_t>(step)));
    const FingerState root = prob.observed(p_idx, t_idx, obs.theta_rad - s.finger.neutral_rad + prob_f.neutral_rad);
    const SearchStats st = mcts.search(root);
    r.planning_s += st.seconds;
    r.iterations += st.iterations;
    if (st.action < 0) {
      r.status = PlanStatus::cut_off;
      r.reason = "no action is available";
      break;
    }
    // Exact control change (paper §III), executed in MuJoCo until settled.
    const int a = st.action;
    const FingerState moved = nominal.apply(root, a);
    p_idx = moved.p;
    t_idx = moved.t;
    const Eigen::Vector3d p = nominal.pressures_psi(moved);
    const double t = nominal.tension_n(moved);
    EpisodeRow row;
    row.theta_pred_rad = joint_angles(prob_f, p, t);
    obs = plant.execute(p, t);
    model->observe(p, t, obs.theta_rad, false);

    const EpisodeRow& prev = r.rows.back();
    row.step = prev.step + 1;
    row.action = a;
    row.p_psi = p;
    row.t_n = t;
    row.theta_obs_rad = obs.theta_rad;
    row.theta_eq1_rad = joint_angles(s.finger, p, t);
    // Eq. 2 on what was observed: deflections from the true neutral, the map's K(P).
    row.cost = step_cost(prev.theta_obs_rad - s.finger.neutral_rad, obs.theta_rad - s.finger.neutral_rad,
                         ideal_stiffness(s.finger, p), prev.p_psi, p, s.problem.gamma);
    row.cumulative = {prev.cumulative.eq2 + row.cost.eq2, prev.cumulative.positive_work + row.cost.positive_work};
    row.plan_s = st.seconds;
    row.sim_time_s = obs.time_s;
    row.settled = obs.settled;
    row.offset_rad = model->offset_rad();
    row.stiffness_factor = model->stiffness_factor();
    row.mj_state = plant.state();
    if (is_reversal(prev.action, a)) {
      ++r.reversals;
      if (a < T_up) ++r.pressure_reversals;
    }
    r.rows.push_back(row);
  }
  r.sim_s = obs.time_s;
  r.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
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
    o << b << d3(w.theta_obs_rad) << ',' << d3(w.theta_pred_rad) << ',' << d3(w.theta_eq1_rad);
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
      {"pressure_reversals", r.pressure_reversals}, {"final_p_psi", json_vec3(f.p_psi)}, {"final_t_n", f.t_n},
      {"final_theta_deg", json_vec3(f.theta_obs_rad * d)}, {"goal_deg", json_vec3(s.goal.angles_rad * d)},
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
                "steps            %d (reversals %d, of which pressure %d)\n"
                "cost eq2         %.3f N·mm (on the observed angles)\n"
                "cost pos. work   %.3f N·mm\n"
                "planning time    %.4f s (%ld iterations); wall %.3f s; simulated %.2f s\n"
                "final P          %.2f, %.2f, %.2f psi\n"
                "final T          %.2f N\n"
                "final theta      %.2f, %.2f, %.2f deg (goal %.2f, %.2f, %.2f)\n",
                s.goal.name.c_str(), s.plant.model_path.c_str(), s.plant.gravity ? "on" : "off", s.finger.sigma,
                to_string(s.plant.noise), static_cast<unsigned long long>(s.planner.seed), to_string(r.status),
                r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps(), r.reversals, r.pressure_reversals,
                r.total().eq2, r.total().positive_work, r.planning_s, r.iterations, r.wall_s, r.sim_s, f.p_psi[0],
                f.p_psi[1], f.p_psi[2], f.t_n, f.theta_obs_rad[0] * d, f.theta_obs_rad[1] * d,
                f.theta_obs_rad[2] * d, s.goal.angles_rad[0] * d, s.goal.angles_rad[1] * d, s.goal.angles_rad[2] * d);
  return b;
}

void write_run_folder(const std::string& dir, const Scenario& s, const EpisodeResult& r) {
  write_folder_atomic(
      dir, {{"trace.csv", episode_csv(r)}, {"summary.json", episode_summary_json(s, r)}, {"scenario.yaml", to_yaml(s)}},
      "run folder of knuckle episode");
}

}  // namespace knuckle
