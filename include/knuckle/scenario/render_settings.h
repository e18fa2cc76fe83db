// How an episode is drawn: one struct, read from a scenario's `render:` section and overridden by
// the flags of `knuckle render` / `episode --video`; the camera defaults live here once.
// No MuJoCo or OSMesa here: the scenario holds these as they are.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace knuckle {

struct CameraSettings {
  // A side view of the finger's plane (x–z): looking along +y, x to the right, z up. The fixed
  // frame holds the finger's whole reach: the base is at z = 0.12 m and 0.11 m of links can point
  // anywhere from straight out (+x) to curled back (−x); 45° of field of view at 0.33 m shows
  // 0.27 m × 0.49 m around the base (tested at the joint limits).
  Eigen::Vector3d lookat{0.0, 0.0, 0.11};
  double distance_m = 0.33;
  double azimuth_deg = 90;
  double elevation_deg = -4;
};

// The gripper seen from the side: palm, both fingers, the object and the lift.
inline CameraSettings gripper_camera() {
  CameraSettings c;
  c.lookat = Eigen::Vector3d(0.0, 0.0, 0.195);
  c.distance_m = 0.36;
  c.elevation_deg = -6;
  return c;
}

// The ranges, checked where the settings are read (scenario keys, flags) and where they are used.
constexpr int kMinPixels = 16, kMaxPixels = 8192;
constexpr double kMaxFps = 240;
constexpr int kMaxFramesPerStep = 100;

struct RenderSettings {
  int width = 1280, height = 720;  // pixels (at most the model's offscreen buffer)
  double fps = 30;                 // in (0, kMaxFps]
  int frames_per_step = 3;         // per executed step, the pose interpolated between settled states
  double hold_end_s = 1.0;         // the final pose held this long
  // Unset: the model's default view (the finger's, or the gripper's). A scenario camera key sets
  // it, starting from the finger's default.
  std::optional<CameraSettings> camera;

  CameraSettings view(bool gripper) const { return camera ? *camera : gripper ? gripper_camera() : CameraSettings{}; }
};

}  // namespace knuckle
