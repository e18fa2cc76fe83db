// Headless rendering of the finger with OSMesa (no display, no GPU) and MuJoCo's renderer.
// Only this module and the plant include MuJoCo.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "knuckle/io/errors.h"
#include "knuckle/scenario/joints.h"
#include "knuckle/scenario/render_settings.h"

namespace knuckle {

// A render that cannot be made as asked (a missing model, a size above the offscreen buffer, a
// bad frame rate): bad input, exit 2.
class RenderError : public InputError {
 public:
  using InputError::InputError;
};

struct Frame {
  std::vector<double> qpos;                      // the model's qpos as simulated
  std::optional<Joints> goal_rad;       // every finger, a translucent green ghost
  std::optional<Joints> predicted_rad;  // the quasi-static prediction: a blue ghost
  std::string overlay_labels, overlay_values;    // two columns of text, top left
  std::string legend;                            // bottom left
};

class Renderer {
 public:
  // Loads the MJCF model for drawing and makes an OSMesa context of width × height. Throws
  // RenderError: a missing model, a size above the model's <visual><global offwidth offheight>,
  // no OSMesa context, no offscreen buffer.
  Renderer(const std::string& model_path, int width, int height, CameraSettings cam = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders one frame into `rgb` (width × height × 3, rows top-down).
  void render(const Frame& f, std::vector<unsigned char>& rgb);

  int width() const { return w_; }
  int nq() const;  // the model's qpos size
  // How many numbers the model's state holds as a trace records it: time, qpos, qvel, act.
  size_t state_size() const;
  int height() const { return h_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int w_, h_;
};

}  // namespace knuckle
