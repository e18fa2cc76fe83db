#include "knuckle/render_episode.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "knuckle/grasp.h"
#include "knuckle/video.h"

namespace knuckle {

RecordedEpisode read_run_folder(const std::string& dir) {
  RecordedEpisode e;
  e.scenario = load_scenario(dir + "/scenario.yaml");
  const std::string path = dir + "/trace.csv";
  std::ifstream in(path);
  if (!in) throw ScenarioError(path, "", "cannot open the trace; expected a run folder written by 'knuckle episode --dir'");
  std::string line;
  std::getline(in, line);
  std::map<std::string, int> col;
  {
    std::stringstream ss(line);
    std::string c;
    for (int i = 0; std::getline(ss, c, ','); ++i) col[c] = i;
  }
  for (const char* need : {"step", "action", "p1_psi", "p2_psi", "p3_psi", "t_n", "pred1_deg", "pred2_deg", "pred3_deg",
                           "cum_eq2_nmm", "cum_positive_work_nmm", "sim_time_s", "mj_state"})
    if (!col.count(need)) throw ScenarioError(path, need, "missing column; expected a trace written by 'knuckle episode'");
  for (int n = 2; std::getline(in, line); ++n) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) f.push_back(c);
    if (f.size() < col.size()) throw ScenarioError(path, "line " + std::to_string(n), "too few fields");
    auto num = [&](const char* k) { return std::stod(f[col[k]]); };
    RecordedStep s;
    s.step = static_cast<int>(num("step"));
    s.action = f[col["action"]];
    s.p_psi = Eigen::Vector3d(num("p1_psi"), num("p2_psi"), num("p3_psi"));
    s.t_n = num("t_n");
    s.predicted_rad = Eigen::Vector3d(num("pred1_deg"), num("pred2_deg"), num("pred3_deg")) * (M_PI / 180);
    s.cum_eq2 = num("cum_eq2_nmm");
    s.cum_positive_work = num("cum_positive_work_nmm");
    s.sim_time_s = num("sim_time_s");
    std::stringstream st(f[col["mj_state"]]);
    std::vector<double> state;
    for (double v; st >> v;) state.push_back(v);
    if (state.size() < 4) throw ScenarioError(path, "mj_state (line " + std::to_string(n) + ")", "expected time and qpos");
    s.qpos.assign(state.begin() + 1, state.begin() + 4);  // time, then qpos of the three hinges
    e.steps.push_back(s);
  }
  if (e.steps.empty()) throw ScenarioError(path, "", "no rows");
  return e;
}

RecordedEpisode record(const Scenario& s, const EpisodeResult& r) {
  RecordedEpisode e;
  e.scenario = s;
  e.status = to_string(r.status);
  for (const EpisodeRow& w : r.rows) {
    RecordedStep st;
    st.step = w.step;
    st.action = action_name(w.action);
    st.p_psi = w.p_psi;
    st.t_n = w.t_n;
    st.predicted_rad = w.theta_pred_rad;
    st.cum_eq2 = w.cumulative.eq2;
    st.cum_positive_work = w.cumulative.positive_work;
    st.sim_time_s = w.sim_time_s;
    st.qpos.assign(w.mj_state.begin() + 1, w.mj_state.begin() + 4);
    e.steps.push_back(st);
  }
  return e;
}

int frame_count(int n_steps, const RenderOptions& o) {
  return 1 + n_steps * o.frames_per_step + static_cast<int>(std::lround(o.hold_end_s * o.fps));
}

RenderStats render_episode(const RecordedEpisode& e, const RenderOptions& o) {
  if (o.fps <= 0 || o.fps > 240) throw RenderError("frame rate " + std::to_string(o.fps) + " is outside (0, 240] fps");
  if (o.frames_per_step < 1) throw RenderError("frames per step must be at least 1");
  // Check every output before rendering anything, so that a bad path costs nothing and leaves nothing.
  for (const std::string* p : {&o.mp4, &o.gif, &o.still})
    if (!p->empty()) check_writable(*p);
  if (!o.frames_dir.empty()) std::filesystem::create_directories(o.frames_dir);
  Renderer renderer(e.scenario.plant.model_path, o.width, o.height, o.camera);
  std::unique_ptr<VideoWriter> mp4, gif;
  if (!o.mp4.empty()) mp4 = std::make_unique<VideoWriter>(o.mp4, o.width, o.height, o.fps, VideoWriter::Format::mp4);
  if (!o.gif.empty()) gif = std::make_unique<VideoWriter>(o.gif, o.width, o.height, o.fps, VideoWriter::Format::gif);

  RenderStats stats;
  std::vector<unsigned char> rgb;
  const Scenario& s = e.scenario;
  const int n = static_cast<int>(e.steps.size()) - 1;
  auto emit = [&](const RecordedStep& st, const std::vector<double>& qpos) {
    Frame f;
    f.qpos = qpos;
    f.goal_rad = s.goal.angles_rad;
    f.predicted_rad = st.predicted_rad;
    char v[512];
    // (MuJoCo's fonts are ASCII: "N mm", not "N·mm".)
    std::snprintf(v, sizeof v, "%d / %d  %s\n%.2f  %.2f  %.2f psi\n%.1f N\n%.2f N mm\n%.2f N mm\n%.2f s", st.step, n,
                  st.action.c_str(), st.p_psi[0], st.p_psi[1], st.p_psi[2], st.t_n, st.cum_positive_work, st.cum_eq2,
                  st.sim_time_s);
    f.overlay_labels = s.goal.name + " step\nP1  P2  P3\nT\ncost, positive work\ncost, Eq. 2\nsimulated time";
    f.overlay_values = v;
    f.legend = "green ghost: goal pose   blue ghost: Eq. 1's prediction for this step";
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(f, rgb);
    stats.render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (mp4) mp4->add(rgb);
    if (gif) gif->add(rgb);
    if (!o.frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05d.png", stats.frames);
      write_png(o.frames_dir + name, rgb, o.width, o.height);
    }
    ++stats.frames;
  };
  emit(e.steps[0], e.steps[0].qpos);
  for (int k = 1; k <= n; ++k)
    for (int f = 1; f <= o.frames_per_step; ++f) {
      // Between two settled states the pose is interpolated for display only.
      const double a = static_cast<double>(f) / o.frames_per_step;
      std::vector<double> q(e.steps[k].qpos.size());
      for (size_t i = 0; i < q.size(); ++i) q[i] = (1 - a) * e.steps[k - 1].qpos[i] + a * e.steps[k].qpos[i];
      emit(e.steps[k], q);
    }
  const int hold = static_cast<int>(std::lround(o.hold_end_s * o.fps));
  for (int k = 0; k < hold; ++k) emit(e.steps[n], e.steps[n].qpos);
  if (!o.still.empty()) write_png(o.still, rgb, o.width, o.height);
  if (mp4) mp4->finish();
  if (gif) gif->finish();
  return stats;
}

RenderStats render_grasp(const Scenario& s, const GraspResult& g, const RenderOptions& o) {
  for (const std::string* p : {&o.mp4, &o.gif, &o.still})
    if (!p->empty()) check_writable(*p);
  if (!o.frames_dir.empty()) std::filesystem::create_directories(o.frames_dir);
  Renderer renderer(s.plant.model_path, o.width, o.height, gripper_camera());
  std::unique_ptr<VideoWriter> mp4, gif;
  if (!o.mp4.empty()) mp4 = std::make_unique<VideoWriter>(o.mp4, o.width, o.height, o.fps, VideoWriter::Format::mp4);
  if (!o.gif.empty()) gif = std::make_unique<VideoWriter>(o.gif, o.width, o.height, o.fps, VideoWriter::Format::gif);
  const int nq = renderer.nq();
  auto qpos_of = [&](const std::vector<double>& st) { return std::vector<double>(st.begin() + 1, st.begin() + 1 + nq); };
  RenderStats stats;
  std::vector<unsigned char> rgb;
  const int n = g.steps();
  auto emit = [&](const std::vector<double>& qpos, const std::string& phase, const GraspRow& row) {
    Frame f;
    f.qpos = qpos;
    f.goal_rad = s.goal.angles_rad;
    std::string touching;
    for (int k = 0; k < 6; ++k)
      if (row.touching[k]) touching += std::string(touching.empty() ? "" : " ") + (k < 3 ? "L" : "R") + std::to_string(k % 3 + 1);
    char v[512];
    std::snprintf(v, sizeof v, "%s\n%d / %d\n%.2f  %.2f  %.2f psi\n%.1f N\n%s", phase.c_str(), row.step, n, row.p_psi[0],
                  row.p_psi[1], row.p_psi[2], row.t_n, touching.empty() ? "-" : touching.c_str());
    f.overlay_labels = s.goal.name + " grasp\nstep\nP1  P2  P3\nT\ncontact";
    f.overlay_values = v;
    f.legend = std::string("green ghost: the goal pose   verdict: ") + (g.held ? "held" : "dropped");
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(f, rgb);
    stats.render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (mp4) mp4->add(rgb);
    if (gif) gif->add(rgb);
    if (!o.frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05d.png", stats.frames);
      write_png(o.frames_dir + name, rgb, o.width, o.height);
    }
    ++stats.frames;
  };
  const bool still_only = !mp4 && !gif && o.frames_dir.empty();
  if (still_only) {  // just the final pose
    const std::vector<double> q = g.lift_states.empty() ? qpos_of(g.rows.back().mj_state) : qpos_of(g.lift_states.back());
    emit(q, g.held ? "held" : "dropped", g.rows.back());
    if (!o.still.empty()) write_png(o.still, rgb, o.width, o.height);
    return stats;
  }
  emit(qpos_of(g.rows[0].mj_state), "closing", g.rows[0]);
  for (int k = 1; k <= n; ++k)
    for (int f = 1; f <= o.frames_per_step; ++f) {
      const double a = static_cast<double>(f) / o.frames_per_step;
      const std::vector<double> qa = qpos_of(g.rows[k - 1].mj_state), qb = qpos_of(g.rows[k].mj_state);
      std::vector<double> q(qa.size());
      // Hinges and positions interpolate; the objects' quaternions are nearly still while closing.
      for (size_t i = 0; i < q.size(); ++i) q[i] = (1 - a) * qa[i] + a * qb[i];
      emit(q, "closing", g.rows[k]);
    }
  for (const auto& st : g.lift_states) emit(qpos_of(st), "lift", g.rows.back());
  const std::vector<double> last = g.lift_states.empty() ? qpos_of(g.rows.back().mj_state) : qpos_of(g.lift_states.back());
  for (int k = 0, hold = static_cast<int>(std::lround(o.hold_end_s * o.fps)); k < hold; ++k)
    emit(last, g.held ? "held" : "dropped", g.rows.back());
  if (!o.still.empty()) write_png(o.still, rgb, o.width, o.height);
  if (mp4) mp4->finish();
  if (gif) gif->finish();
  return stats;
}

}  // namespace knuckle
