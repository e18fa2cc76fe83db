#include "knuckle/records/run_folder.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "knuckle/io/csv.h"
#include "knuckle/io/files.h"
#include "knuckle/io/json.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

std::vector<RecordedStep> parse_recorded_trace(const std::string& text, const std::string& source, const Scenario& s) {
  const CsvTable t(text, source, LastLine::must_end);
  const std::string expected = "a trace written by 'knuckle episode --dir'";
  auto col = [&](const char* name) { return t.column(name, expected); };
  const size_t step = col("step"), action = col("action"), t_n = col("t_n"), state = col("mj_state");
  const int n = s.finger.knuckles();
  size_t p[kMaxKnuckles], pred[kMaxKnuckles];
  for (int j = 0; j < n; ++j) {
    p[j] = col(("p" + std::to_string(j + 1) + "_psi").c_str());
    pred[j] = col(("pred" + std::to_string(j + 1) + "_deg").c_str());
  }
  const size_t cum_eq2 = col("cum_eq2_nmm"), cum_pw = col("cum_positive_work_nmm"), sim = col("sim_time_s");
  std::vector<RecordedStep> steps;
  for (size_t i = 0; i < t.rows(); ++i) {
    RecordedStep st;
    st.step = static_cast<int>(t.integer(i, step, 0, 100000000));
    if (st.step != static_cast<int>(i))  // the writer numbers its rows from the start row, 0
      t.fail(i, step, "expected step " + std::to_string(i) + " (the rows count the steps from 0), got " + std::to_string(st.step));
    st.line = t.line(i);
    st.action = t.text(i, action);
    st.p_psi = Joints::Zero(n);
    st.predicted_rad = Joints::Zero(n);
    for (int j = 0; j < n; ++j) {
      st.p_psi[j] = t.number_in(i, p[j], 0, s.finger.pressure_max_psi[j], "psi (finger.pressure_max_psi)");
      st.predicted_rad[j] = t.number_in(i, pred[j], -360, 360, "deg") * (M_PI / 180);
    }
    st.t_n = t.number_in(i, t_n, 0, s.finger.tension_max_n, "N (finger.tension_max_n)");
    st.cum_eq2 = t.number(i, cum_eq2);
    st.cum_positive_work = t.number(i, cum_pw);
    st.sim_time_s = t.number_in(i, sim, 0, 1e9, "s");
    const std::vector<double> mj = t.numbers(i, state);
    // time, then qpos: the finger's hinges come first.
    if (mj.size() < static_cast<size_t>(n) + 1) t.fail(i, state, "expected the MuJoCo state 'time qpos qvel act', got " + std::to_string(mj.size()) + " numbers");
    // One model wrote every row: a row whose state differs in size from the start row's was cut or
    // joined (the model's own size is checked where the model is loaded: check_state_size).
    if (!steps.empty() && mj.size() != steps.front().state_size)
      t.fail(i, state, "expected the MuJoCo state of " + std::to_string(steps.front().state_size) +
                           " numbers, as on line " + std::to_string(steps.front().line) + ", got " + std::to_string(mj.size()));
    st.state_size = mj.size();
    st.qpos.assign(mj.begin() + 1, mj.begin() + 1 + n);  // the finger's hinges
    steps.push_back(std::move(st));
  }
  if (steps.empty()) throw InputError(source, "", "no rows; expected at least the start row");
  return steps;
}

namespace {

// The step count summary.json gives (what the episode that wrote the folder ran).
long long summary_steps(const std::string& path) {
  const std::string what = "a summary written by 'knuckle episode --dir'";
  const Json j = Json::parse(read_text_file(path, kMaxScenarioBytes, what), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw InputError(path, "", "not JSON; expected " + what);
  const auto it = j.find("steps");
  if (it == j.end() || !it->is_number_integer() || it->get<long long>() < 0)
    throw InputError(path, "key 'steps'", it == j.end() ? "missing; expected " + what
                                                        : "expected a whole number of steps >= 0, got " + it->dump());
  return it->get<long long>();
}

}  // namespace

RecordedEpisode read_run_folder(const std::string& dir) {
  RecordedEpisode e;
  e.run_dir = dir;
  e.scenario = load_scenario(dir + "/scenario.yaml");
  const std::string path = dir + "/trace.csv", summary = dir + "/summary.json";
  // A gripper's folder has the two fingers' columns, which a single finger's replay does not read.
  if (e.scenario.gripper.enabled)
    throw InputError(dir, "", "is a gripper run's folder, which knuckle render does not redraw; expected a single "
                              "finger's (a gripper episode is drawn as it runs: knuckle episode S.yaml --video V.mp4 "
                              "--still P.png)");
  e.trace_source = path;
  e.steps = parse_recorded_trace(read_text_file(path, kMaxTableBytes, "a trace written by 'knuckle episode --dir'"), path,
                                 e.scenario);
  const long long steps = summary_steps(summary);
  const RecordedStep& last = e.steps.back();
  if (last.step != steps)
    throw InputError(path, "line " + std::to_string(last.line) + ", column 'step'",
                     "the trace ends at step " + std::to_string(last.step) + " but " + summary + " says the episode took " +
                         std::to_string(steps) + " steps; expected a row for every step");
  return e;
}

void check_state_size(const RecordedEpisode& e, size_t size, const std::string& model) {
  for (const RecordedStep& st : e.steps)
    if (st.state_size != 0 && st.state_size != size)
      throw InputError(e.trace_source, "line " + std::to_string(st.line) + ", column 'mj_state'",
                       "expected the MuJoCo state of " + model + ": " + std::to_string(size) +
                           " numbers (time, qpos, qvel, act), got " + std::to_string(st.state_size));
}

std::string mj_state_field(const std::vector<double>& state) {
  std::string f;
  char b[32];
  for (size_t i = 0; i < state.size(); ++i) {
    std::snprintf(b, sizeof b, "%s%.17g", i ? " " : "", state[i]);
    f += b;
  }
  return f;
}

std::string episode_csv(const EpisodeResult& r) {
  std::ostringstream o;
  const int n = r.trace.empty() ? 3 : static_cast<int>(r.trace.front().p_psi.size());
  o << "step,action," << knuckle_columns("p", "_psi", n) << ",t_n," << knuckle_columns("theta", "_deg", n) << ','
    << knuckle_columns("pred", "_deg", n) << ',' << knuckle_columns("eq1_", "_deg", n)
    << ",cost_eq2_nmm,cost_positive_work_nmm,cum_eq2_nmm,cum_positive_work_nmm,plan_s,sim_time_s,settled,"
    << knuckle_columns("offset", "_deg", n) << ',' << knuckle_columns("kfactor", "", n) << ",mj_state\n";
  char b[256];
  auto d3 = [&](const Joints& v) { return joined_deg(v.size() ? v : Joints::Zero(n), "%.6f", ","); };
  for (const EpisodeRow& w : r.trace) {
    o << w.step << ',' << action_name(w.action, n);
    o << ',' << joined(w.p_psi, "%.4f", 1, ",");
    std::snprintf(b, sizeof b, ",%.4f,", w.t_n);
    o << b << d3(w.theta_rad) << ',' << d3(w.theta_pred_rad) << ',' << d3(w.theta_eq1_rad);
    std::snprintf(b, sizeof b, ",%.9g,%.9g,%.9g,%.9g,%.6f,%.4f,%d,", w.cost.eq2, w.cost.positive_work,
                  w.cumulative.eq2, w.cumulative.positive_work, w.plan_s, w.sim_time_s, w.settled ? 1 : 0);
    o << b << d3(w.offset_rad);
    o << ',' << joined(w.stiffness_factor.size() ? w.stiffness_factor : Joints::Ones(n), "%.6f", 1, ",") << ',';
    o << mj_state_field(w.mj_state) << '\n';
  }
  return o.str();
}

std::string episode_summary_json(const Scenario& s, const EpisodeResult& r) {
  const EpisodeRow& f = r.trace.back();
  const double d = 180 / M_PI;
  const Json j = {
      {"goal", s.goal.name}, {"status", to_string(r.status)}, {"reason", r.reason}, {"seed", s.planner.seed},
      {"sigma", s.finger.sigma}, {"plant_noise", to_string(s.plant.noise)}, {"gravity", s.plant.gravity},
      {"estimator", r.estimator}, {"steps", r.steps()}, {"cost_eq2_nmm", r.total().eq2},
      {"cost_positive_work_nmm", r.total().positive_work}, {"planning_s", r.planning_s}, {"wall_s", r.wall_s},
      {"sim_s", r.sim_s}, {"iterations", r.iterations}, {"reversals", r.reversals},
      {"pressure_reversals", r.pressure_reversals}, {"free_reversals", r.free_reversals}, {"probe_steps", r.probe_steps}, {"final_p_psi", json_vector(f.p_psi)}, {"final_t_n", f.t_n},
      {"final_theta_deg", json_vector(f.theta_rad * d)}, {"goal_deg", json_vector(s.goal.angles_rad * d)},
      {"neutral_deg", json_vector(s.finger.neutral_rad * d)}, {"plant_stiffness_factor", json_vector(r.plant_factor)},
      {"estimated_stiffness_factor", json_vector(f.stiffness_factor)}};
  return json_text(j);
}

void write_run_folder(const std::string& dir, const Scenario& s, const EpisodeResult& r) {
  write_run_folder_files(dir, s, episode_csv(r), episode_summary_json(s, r));
}

void write_run_folder_files(const std::string& dir, const Scenario& s, const std::string& trace_csv,
                            const std::string& summary_json) {
  write_folder_atomic(dir, {{"trace.csv", trace_csv}, {"summary.json", summary_json}, {"scenario.yaml", to_yaml(s)}},
                      kRunFolderKind);
}

}  // namespace knuckle
