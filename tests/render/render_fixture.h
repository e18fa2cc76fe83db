// What the rendering tests share: no display (OSMesa renders headless), the finger's model, a frame
// at a pose, and how two images differ.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "knuckle/render/renderer.h"

namespace knuckle::test {

inline const std::string kModel = KNUCKLE_MODELS "/finger.xml";

struct NoDisplay : ::testing::Environment {
  void SetUp() override { ::unsetenv("DISPLAY"); }
};
// Registered once per test binary that includes this header.
inline const auto* const no_display = ::testing::AddGlobalTestEnvironment(new NoDisplay);

inline double variance(const std::vector<unsigned char>& rgb) {
  double s = 0, q = 0;
  for (unsigned char c : rgb) s += c, q += double(c) * c;
  const double n = rgb.size();
  return q / n - (s / n) * (s / n);
}

// Pixels whose colour differs by more than `tol` in any channel, and their bounding box.
struct Diff {
  long count = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  double green_gain = 0;  // mean (G − R) change over the differing pixels
};
inline Diff diff(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b, int w, int h, int tol = 12) {
  Diff d;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = (static_cast<size_t>(y) * w + x) * 3;
      int m = 0;
      for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int(a[i + c]) - int(b[i + c])));
      if (m <= tol) continue;
      ++d.count;
      d.x0 = std::min(d.x0, x), d.y0 = std::min(d.y0, y), d.x1 = std::max(d.x1, x), d.y1 = std::max(d.y1, y);
      d.green_gain += (int(b[i + 1]) - int(b[i])) - (int(a[i + 1]) - int(a[i]));
    }
  if (d.count) d.green_gain /= d.count;
  return d;
}

inline Frame at(const Joints& q_deg) {
  Frame f;
  const Joints q = q_deg * (M_PI / 180);
  f.qpos = {q[0], q[1], q[2]};
  return f;
}

}  // namespace knuckle::test
