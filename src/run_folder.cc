#include "knuckle/run_folder.h"

#include <cmath>

#include "knuckle/csv.h"
#include "knuckle/files.h"

namespace knuckle {

std::vector<RecordedStep> parse_recorded_trace(const std::string& text, const std::string& source, const Scenario& s) {
  const CsvTable t(text, source);
  const std::string expected = "a trace written by 'knuckle episode --dir'";
  auto col = [&](const char* name) { return t.column(name, expected); };
  const size_t step = col("step"), action = col("action"), t_n = col("t_n"), state = col("mj_state");
  const size_t p[3] = {col("p1_psi"), col("p2_psi"), col("p3_psi")};
  const size_t pred[3] = {col("pred1_deg"), col("pred2_deg"), col("pred3_deg")};
  const size_t cum_eq2 = col("cum_eq2_nmm"), cum_pw = col("cum_positive_work_nmm"), sim = col("sim_time_s");
  std::vector<RecordedStep> steps;
  for (size_t i = 0; i < t.rows(); ++i) {
    RecordedStep st;
    st.step = static_cast<int>(t.integer(i, step, 0, 100000000));
    st.action = t.text(i, action);
    for (int j = 0; j < 3; ++j) {
      st.p_psi[j] = t.number_in(i, p[j], 0, s.finger.pressure_max_psi, "psi (finger.pressure_max_psi)");
      st.predicted_rad[j] = t.number_in(i, pred[j], -360, 360, "deg") * (M_PI / 180);
    }
    st.t_n = t.number_in(i, t_n, 0, s.finger.tension_max_n, "N (finger.tension_max_n)");
    st.cum_eq2 = t.number(i, cum_eq2);
    st.cum_positive_work = t.number(i, cum_pw);
    st.sim_time_s = t.number_in(i, sim, 0, 1e9, "s");
    const std::vector<double> mj = t.numbers(i, state);
    // time, then qpos: the finger's three hinges come first.
    if (mj.size() < 4) t.fail(i, state, "expected the MuJoCo state 'time qpos qvel act', got " + std::to_string(mj.size()) + " numbers");
    st.qpos.assign(mj.begin() + 1, mj.begin() + 4);  // the three hinges of the finger
    steps.push_back(std::move(st));
  }
  if (steps.empty()) throw InputError(source, "", "no rows; expected at least the start row");
  return steps;
}

RecordedEpisode read_run_folder(const std::string& dir) {
  RecordedEpisode e;
  e.run_dir = dir;
  e.scenario = load_scenario(dir + "/scenario.yaml");
  const std::string path = dir + "/trace.csv";
  e.steps = parse_recorded_trace(read_text_file(path, kMaxTableBytes, "a trace written by 'knuckle episode --dir'"), path,
                                 e.scenario);
  return e;
}

}  // namespace knuckle
