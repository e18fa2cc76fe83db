#include "knuckle/sim/model_file.h"
#include "knuckle/render/render_episode.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "knuckle/io/files.h"
#include "knuckle/episodes/grasp.h"
#include "knuckle/io/progress.h"
#include "knuckle/render/video.h"

namespace knuckle {

RecordedEpisode record(const Scenario& s, const EpisodeResult& r) {
  RecordedEpisode e;
  e.scenario = s;
  for (const EpisodeRow& w : r.trace) {
    RecordedStep st;
    st.step = w.step;
    st.action = action_name(w.action, s.finger.knuckles());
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

namespace {

// Where frames go: an MP4, a GIF, a folder of PNGs, and a still of the last one. Every output is
// checked before anything is rendered, so a bad path costs nothing and leaves nothing.
class FrameSink {
 public:
  explicit FrameSink(const RenderOptions& o) : o_(o) {
    check_render_settings(o);
    for (const std::string* p : {&o.mp4, &o.gif, &o.still})
      if (!p->empty()) check_output_file(*p);
    // A folder of frames replaces only an earlier folder of frames (files.h).
    if (!o.frames_dir.empty()) frames_ = std::make_unique<OutputFolder>(o.frames_dir, "frames of knuckle render");
  }
  // After the renderer exists (a bad resolution fails first and starts no ffmpeg).
  void open(int total_frames) {
    progress_ = std::make_unique<Progress>("rendering frames", static_cast<size_t>(total_frames));
    if (!o_.mp4.empty()) mp4_ = std::make_unique<VideoWriter>(o_.mp4, o_.width, o_.height, o_.fps, VideoWriter::Format::mp4);
    if (!o_.gif.empty()) gif_ = std::make_unique<VideoWriter>(o_.gif, o_.width, o_.height, o_.fps, VideoWriter::Format::gif);
  }
  bool still_only() const { return o_.mp4.empty() && o_.gif.empty() && o_.frames_dir.empty(); }

  void render(Renderer& r, const Frame& f) {
    const auto t0 = std::chrono::steady_clock::now();
    r.render(f, rgb_);
    stats.render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (mp4_) mp4_->add(rgb_);
    if (gif_) gif_->add(rgb_);
    if (!o_.frames_dir.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05d.png", stats.frames);
      write_png(frames_->path() + name, rgb_, o_.width, o_.height);
    }
    ++stats.frames;
    progress_->advance();
  }
  RenderStats finish() {
    if (!o_.still.empty() && stats.frames > 0) write_png(o_.still, rgb_, o_.width, o_.height);
    if (mp4_) mp4_->finish();
    if (gif_) gif_->finish();
    if (frames_) frames_->commit();
    return stats;
  }
  RenderStats stats;

 private:
  const RenderOptions& o_;
  std::unique_ptr<VideoWriter> mp4_, gif_;
  std::unique_ptr<OutputFolder> frames_;
  std::unique_ptr<Progress> progress_;
  std::vector<unsigned char> rgb_;
};

std::vector<double> lerp(const std::vector<double>& a, const std::vector<double>& b, double t) {
  std::vector<double> q(a.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = (1 - t) * a[i] + t * b[i];
  return q;
}

}  // namespace

void check_render_paths(const Scenario& s, const std::string& run_dir, const RenderOptions& o) {
  IoPaths io;
  if (!run_dir.empty()) {
    io.input(run_dir, "the run folder");
    for (const char* f : {"trace.csv", "summary.json", "scenario.yaml", kOutputMarker})
      io.input(run_dir + "/" + f, std::string("the run folder's ") + f);
  }
  if (s.source != "<defaults>") io.input(s.source, "the scenario");
  io.input(s.plant.model_path, "the MJCF model")
      .output_file(o.mp4, "the MP4 (--out, --video, mp4=)")
      .output_file(o.gif, "the GIF (--gif, gif=)")
      .output_file(o.still, "the still (--still)")
      .output_folder(o.frames_dir, "the frames' folder (--frames)")
      .check();
}

void check_render_settings(const RenderSettings& o) {
  // Written so that NaN fails them: a comparison with NaN is false.
  auto whole = [](int v, int lo, int hi, const char* option, const char* unit) {
    if (v >= lo && v <= hi) return;
    throw RenderError("render", option,
                      "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" + unit +
                          ", got " + std::to_string(v));
  };
  whole(o.width, kMinPixels, kMaxPixels, "width (--width, render.width)", " pixels");
  whole(o.height, kMinPixels, kMaxPixels, "height (--height, render.height)", " pixels");
  whole(o.frames_per_step, 1, kMaxFramesPerStep, "frames_per_step (--frames-per-step, render.frames_per_step)", "");
  char b[128];
  if (!(o.fps > 0 && o.fps <= kMaxFps)) {
    std::snprintf(b, sizeof b, "expected a frame rate in (0, %g] frames per second, got %g", kMaxFps, o.fps);
    throw RenderError("render", "fps (--fps, render.fps)", b);
  }
  if (!(o.hold_end_s >= 0 && o.hold_end_s <= kMaxHoldEndS)) {
    std::snprintf(b, sizeof b, "expected a time in [0, %g] s, got %g", kMaxHoldEndS, o.hold_end_s);
    throw RenderError("render", "hold_end_s", b);
  }
}

RenderOptions render_options(const Scenario& s) {
  RenderOptions o;
  static_cast<RenderSettings&>(o) = s.render;
  return o;
}

int frame_count(int n_steps, const RenderOptions& o) {
  return 1 + n_steps * o.frames_per_step + static_cast<int>(std::lround(o.hold_end_s * o.fps));
}

RenderStats render_episode(const RecordedEpisode& e, const RenderOptions& o) {
  FrameSink sink(o);  // checks each output alone (a folder of another kind is refused by name)
  check_render_paths(e.scenario, e.run_dir, o);
  Renderer renderer(scenario_model_file(e.scenario), o.width, o.height, o.view(e.scenario.gripper.enabled));
  check_state_size(e, renderer.state_size(), scenario_model_file(e.scenario));
  const Scenario& s = e.scenario;
  const int n = static_cast<int>(e.steps.size()) - 1;
  sink.open(sink.still_only() ? 1 : frame_count(n, o));
  auto frame = [&](const RecordedStep& st, const std::vector<double>& qpos) {
    Frame f;
    f.qpos = qpos;
    f.goal_rad = s.goal.angles_rad;
    f.predicted_rad = st.predicted_rad;
    char v[512];
    // (MuJoCo's fonts are ASCII: "N mm", not "N·mm".)
    std::snprintf(v, sizeof v, "%d / %d  %s\n%s psi\n%.1f N\n%.2f N mm\n%.2f N mm\n%.2f s", st.step, n,
                  st.action.c_str(), joined(st.p_psi, "%.2f", 1, "  ").c_str(), st.t_n, st.cum_positive_work,
                  st.cum_eq2, st.sim_time_s);
    f.overlay_labels = s.goal.name + " step\n" + knuckle_columns("P", "", s.finger.knuckles(), "  ") +
                       "\nT\ncost, positive work\ncost, Eq. 2\nsimulated time";
    f.overlay_values = v;
    f.legend = "green ghost: goal pose   blue ghost: Eq. 1's prediction for this step";
    sink.render(renderer, f);
  };
  if (sink.still_only()) {  // just the final pose
    frame(e.steps[n], e.steps[n].qpos);
    return sink.finish();
  }
  frame(e.steps[0], e.steps[0].qpos);
  // Between two settled states the pose is interpolated for display only.
  for (int k = 1; k <= n; ++k)
    for (int f = 1; f <= o.frames_per_step; ++f)
      frame(e.steps[k], lerp(e.steps[k - 1].qpos, e.steps[k].qpos, static_cast<double>(f) / o.frames_per_step));
  for (int k = 0, hold = static_cast<int>(std::lround(o.hold_end_s * o.fps)); k < hold; ++k)
    frame(e.steps[n], e.steps[n].qpos);
  return sink.finish();
}

void render_pose_panels(const std::vector<PosePanel>& panels, const std::string& png, int width, int height) {
  const size_t n = panels.size();
  std::vector<unsigned char> panel, all(static_cast<size_t>(width) * n * height * 3);
  for (size_t k = 0; k < n; ++k) {
    const PosePanel& p = panels[k];
    const Scenario& s = p.scenario;
    Renderer renderer(scenario_model_file(s), width, height, render_options(s).view(false));
    const int nk = s.finger.knuckles();
    if (renderer.nq() != nk)
      throw RenderError(s.plant.model_path, "", "expected the one-finger model (" + std::to_string(nk) + " joints)");
    Frame f;
    f.qpos.assign(p.angles_rad.data(), p.angles_rad.data() + nk);
    f.goal_rad = p.goal_rad;
    f.predicted_rad = p.ghost_rad;
    f.overlay_labels = p.labels;
    f.overlay_values = p.values;
    f.legend = p.legend;
    renderer.render(f, panel);
    for (int y = 0; y < height; ++y)
      std::copy(panel.begin() + static_cast<long>(y) * width * 3, panel.begin() + static_cast<long>(y + 1) * width * 3,
                all.begin() + (static_cast<long>(y) * width * n + k * width) * 3);
  }
  write_png(png, all, width * static_cast<int>(n), height);
}

void render_goal_poses(const std::vector<Scenario>& grasps, const std::string& png, int width, int height) {
  std::vector<PosePanel> panels;
  for (size_t k = 0; k < grasps.size(); ++k) {
    const Scenario& s = grasps[k];
    const int nk = s.finger.knuckles();
    PosePanel p{s, s.goal.angles_rad, std::nullopt, s.finger.neutral_rad, "", "", ""};
    std::string names;
    for (int j = 0; j < nk; ++j) names += (j ? " " : "") + knuckle_name(j, nk);
    p.values = s.goal.name + "\n" + joined_deg(s.goal.angles_rad, "%.0f", "  ") + " deg\n" + joined_deg(s.finger.neutral_rad, "%.0f", "  ") + " deg";
    p.labels = std::string("(") + static_cast<char>('a' + k) + ") goal\n" + names + "\nneutral (ghost)";
    p.legend = "Fig. 5: the goal pose; blue ghost: the neutral pose it starts from";
    panels.push_back(p);
  }
  render_pose_panels(panels, png, width, height);
}

RenderStats render_grasp(const Scenario& s, const GraspResult& g, const RenderOptions& o) {
  FrameSink sink(o);
  check_render_paths(s, "", o);
  Renderer renderer(scenario_model_file(s), o.width, o.height, o.view(s.gripper.enabled));
  const int nq = renderer.nq();
  auto qpos_of = [&](const std::vector<double>& st) { return std::vector<double>(st.begin() + 1, st.begin() + 1 + nq); };
  const int n = g.steps();
  sink.open(sink.still_only() ? 1 : frame_count(n, o) + static_cast<int>(g.lift_states.size()));
  auto frame = [&](const std::vector<double>& qpos, const std::string& phase, const GraspRow& row) {
    Frame f;
    f.qpos = qpos;
    f.goal_rad = s.goal.angles_rad;
    const int nk = s.finger.knuckles();
    std::string touching;
    for (int k = 0; k < 2 * nk; ++k)
      if (row.touching[k]) touching += std::string(touching.empty() ? "" : " ") + (k < nk ? "L" : "R") + std::to_string(k % nk + 1);
    char v[512];
    // The closed loop's fingers have controls of their own: left, then right.
    std::snprintf(v, sizeof v, "%s\n%d / %d\n%s psi\n%s psi\n%.1f / %.1f N\n%s", phase.c_str(), row.step, n,
                  joined(row.p_psi, "%.2f", 1, "  ").c_str(), joined(row.p_right_psi, "%.2f", 1, "  ").c_str(), row.t_n,
                  row.t_right_n, touching.empty() ? "-" : touching.c_str());
    const std::string p_labels = knuckle_columns("P", "", nk, " ");
    f.overlay_labels = s.goal.name + " grasp\nstep\nleft " + p_labels + "\nright " + p_labels + "\nT left / right\ncontact";
    f.overlay_values = v;
    f.legend = std::string("green ghost: the goal pose   verdict: ") + (g.held ? "held" : "dropped");
    sink.render(renderer, f);
  };
  const std::vector<double> last = g.lift_states.empty() ? qpos_of(g.rows.back().mj_state) : qpos_of(g.lift_states.back());
  const std::string verdict = g.held ? "held" : "dropped";
  if (sink.still_only()) {  // just the final pose
    frame(last, verdict, g.rows.back());
    return sink.finish();
  }
  frame(qpos_of(g.rows[0].mj_state), "closing", g.rows[0]);
  // The closing, one step at a time (poses interpolated for display), then the lift as sampled.
  for (int k = 1; k <= n; ++k)
    for (int f = 1; f <= o.frames_per_step; ++f)
      frame(lerp(qpos_of(g.rows[k - 1].mj_state), qpos_of(g.rows[k].mj_state), static_cast<double>(f) / o.frames_per_step),
            "closing", g.rows[k]);
  for (const auto& st : g.lift_states) frame(qpos_of(st), "lift", g.rows.back());
  for (int k = 0, hold = static_cast<int>(std::lround(o.hold_end_s * o.fps)); k < hold; ++k) frame(last, verdict, g.rows.back());
  return sink.finish();
}

}  // namespace knuckle
