// Drawing a recorded episode: from the MuJoCo states in its trace, with no re-simulation.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "knuckle/episodes/episode.h"
#include "knuckle/render/renderer.h"
#include "knuckle/records/run_folder.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

RecordedEpisode record(const Scenario& s, const EpisodeResult& r);

// The settings (the scenario's, then the flags') and the outputs; any output may be empty.
struct RenderOptions : RenderSettings {
  std::string mp4, gif, frames_dir, still;
};

// Refuses (InputError) outputs that are inputs of the render (the run folder's files, the
// scenario, the model) or one another (files.h IoPaths). render_episode and render_grasp call it.
void check_render_paths(const Scenario& s, const std::string& run_dir, const RenderOptions& o);

// The scenario's `render:` section as options, with no outputs.
RenderOptions render_options(const Scenario& s);
// Throws RenderError naming the option (its flag and scenario key) unless every setting is in its
// range: width and height in [kMinPixels, kMaxPixels], fps finite in (0, kMaxFps], frames_per_step
// in [1, kMaxFramesPerStep], hold_end_s finite in [0, kMaxHoldEndS]. Every render checks its options
// with it before drawing (the CLI's and the Python package's alike).
void check_render_settings(const RenderSettings& o);
constexpr double kMaxHoldEndS = 60;

struct RenderStats {
  int frames = 0;
  double render_s = 0;  // wall time spent rendering (not encoding)
};

// Expected number of frames for an episode of n steps.
int frame_count(int n_steps, const RenderOptions& o);
RenderStats render_episode(const RecordedEpisode& e, const RenderOptions& o);

// One panel of a still: a scenario's finger drawn at `angles_rad`, optionally with ghosts, and its text.
struct PosePanel {
  Scenario scenario;
  Joints angles_rad;
  std::optional<Joints> goal_rad, ghost_rad;  // green and blue ghosts
  std::string labels, values, legend;
};
// The panels side by side in one PNG of (width × n) × height. Throws RenderError / VideoError.
void render_pose_panels(const std::vector<PosePanel>& panels, const std::string& png, int width, int height);
// The paper's Fig. 5: each scenario's finger drawn in its goal pose (the neutral pose as a ghost),
// side by side in one PNG of (width × n) × height. Throws RenderError / VideoError.
void render_goal_poses(const std::vector<Scenario>& grasps, const std::string& png, int width, int height);
// A gripper episode: the closing (steps), then the lift as sampled, then the final hold.
RenderStats render_grasp(const Scenario& s, const struct GraspResult& g, const RenderOptions& o);

}  // namespace knuckle
