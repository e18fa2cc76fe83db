// Drawing a recorded episode: from the MuJoCo states in its trace, with no re-simulation.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/episode.h"
#include "knuckle/renderer.h"
#include "knuckle/run_folder.h"
#include "knuckle/scenario.h"

namespace knuckle {

RecordedEpisode record(const Scenario& s, const EpisodeResult& r);

struct RenderOptions {
  int width = 1280, height = 720;
  double fps = 30;
  int frames_per_step = 3;  // frames per executed step, the pose interpolated between settled states
  double hold_end_s = 1.0;  // the final pose held this long
  std::string mp4, gif, frames_dir, still;  // outputs; any may be empty
  CameraSettings camera;
};

// The scenario's `render:` section as options; `gripper` picks the gripper's default camera.
RenderOptions render_options(const Scenario& s);

struct RenderStats {
  int frames = 0;
  double render_s = 0;  // wall time spent rendering (not encoding)
};

// Expected number of frames for an episode of n steps.
int frame_count(int n_steps, const RenderOptions& o);
RenderStats render_episode(const RecordedEpisode& e, const RenderOptions& o);

// A gripper episode: the closing (steps), then the lift as sampled, then the final hold.
RenderStats render_grasp(const Scenario& s, const struct GraspResult& g, const RenderOptions& o);

}  // namespace knuckle
