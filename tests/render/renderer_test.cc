// The renderer (renderer.h), tested on real frames: OSMesa with no display, the goal ghost, camera
// framing, and a clear error for a resolution beyond the model's buffer.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "fixture.h"
#include "knuckle/render/renderer.h"
#include "mujoco_fixture.h"
#include "render/render_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(Renderer, RendersHeadlessAndTheFrameIsNotBlank) {
  ASSERT_EQ(std::getenv("DISPLAY"), nullptr);
  Renderer r(kModel, 320, 240);
  std::vector<unsigned char> rgb;
  r.render(at(Eigen::Vector3d(50, 10, 10)), rgb);
  ASSERT_EQ(rgb.size(), 320u * 240 * 3);
  EXPECT_GT(variance(rgb), 100.0);  // a sky, a floor and a finger, not one flat colour
  // Rows are top-down: the sky (top) is lighter than the floor's far edge is dark.
  EXPECT_GT(int(rgb[3 * 160]) + rgb[3 * 160 + 1] + rgb[3 * 160 + 2], 3 * 150);
}

TEST(Renderer, TheFingerMovesAndTheGoalGhostShowsInGreen) {
  Renderer r(kModel, 320, 240);
  std::vector<unsigned char> a, b, ghost;
  r.render(at(Eigen::Vector3d(50, 0, 0)), a);
  r.render(at(Eigen::Vector3d(85, 25, 20)), b);
  EXPECT_GT(diff(a, b, 320, 240).count, 500);
  Frame with = at(Eigen::Vector3d(50, 0, 0));
  with.goal_rad = Eigen::Vector3d(85, 25, 20) * (M_PI / 180);
  r.render(with, ghost);
  const Diff d = diff(a, ghost, 320, 240);
  EXPECT_GT(d.count, 300);
  EXPECT_GT(d.green_gain, 5.0) << "the goal ghost is green";
}

TEST(Renderer, TheCameraFramesTheFingerAtEveryPose) {
  const int w = 320, h = 180;
  Renderer r(kModel, w, h);
  std::vector<unsigned char> plain, marked;
  // Straight out, slightly extended, the goals, and fully curled (every joint at its limit).
  for (const Joints q : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-20, -20, -20), Eigen::Vector3d(85, 25, 20),
                                   Eigen::Vector3d(60, 40, 25), Eigen::Vector3d(120, 115, 100), Eigen::Vector3d(90, 0, 0)}) {
    // The silhouette of the finger at q: a ghost drawn over it changes exactly those pixels.
    Frame f = at(Eigen::Vector3d(50, 0, 0));
    r.render(f, plain);
    f.goal_rad = q * (M_PI / 180);
    r.render(f, marked);
    const Diff d = diff(plain, marked, w, h, 6);
    ASSERT_GT(d.count, 50) << q.transpose();
    EXPECT_GE(d.x0, 2) << q.transpose();
    EXPECT_GE(d.y0, 2) << q.transpose();
    EXPECT_LE(d.x1, w - 3) << q.transpose();
    EXPECT_LE(d.y1, h - 3) << q.transpose();
  }
}

TEST(Renderer, TooLargeAResolutionIsAClearError) {
  try {
    Renderer r(kModel, 4000, 3000);
    FAIL() << "expected an error";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("offwidth offheight"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4000x3000"), std::string::npos) << e.what();
  }
}
