// An episode rendered (render_episode.h, video.h): videos and frames decoded by ffprobe/ffmpeg,
// the goal poses panel, the render command, and clean failures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fixture.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/render/renderer.h"
#include "knuckle/render/video.h"
#include "mujoco_fixture.h"
#include "render/render_fixture.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

namespace {

std::string run(const std::string& cmd) { return run_shell(cmd).output; }

// Two scenarios' goal poses drawn side by side at 160 × 120 each (render_goal_poses) into `png`,
// decoded by ffmpeg into the panel's halves.
bool goal_panels(const Scenario& a, const Scenario& b, const std::string& png, std::vector<unsigned char>& left,
                 std::vector<unsigned char>& right) {
  render_goal_poses({a, b}, png, 160, 120);
  const std::string raw = png + ".rgb";
  run("ffmpeg -v error -y -i " + png + " -f rawvideo -pix_fmt rgb24 " + raw);
  std::ifstream in(raw, std::ios::binary);
  const std::vector<unsigned char> rgb((std::istreambuf_iterator<char>(in)), {});
  if (rgb.size() != 320u * 120 * 3) return false;
  for (int y = 0; y < 120; ++y) {
    const auto row = rgb.begin() + y * 320 * 3;
    left.insert(left.end(), row, row + 160 * 3);
    right.insert(right.end(), row + 160 * 3, row + 320 * 3);
  }
  return true;
}

class RenderedEpisode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Scenario s = shipped("pinch.yaml");
    episode_ = new RecordedEpisode(record(s, run_episode(s)));
  }
  static void TearDownTestSuite() { delete episode_; }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("knuckle_render_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  RenderOptions small() const {
    RenderOptions o;
    o.width = 320;
    o.height = 180;
    o.fps = 24;
    o.frames_per_step = 1;
    o.hold_end_s = 0.5;
    return o;
  }
  bool only_finished_files() const {
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().string().find(".tmp.") != std::string::npos) return false;
    return true;
  }
  static RecordedEpisode* episode_;
  fs::path dir_;
};
RecordedEpisode* RenderedEpisode::episode_ = nullptr;

}  // namespace

TEST_F(RenderedEpisode, Mp4DecodesWithTheExpectedFramesSizeAndRate) {
  RenderOptions o = small();
  o.mp4 = (dir_ / "pinch.mp4").string();
  o.still = (dir_ / "pinch.png").string();
  const RenderStats st = render_episode(*episode_, o);
  const int expected = frame_count(episode_->steps.size() - 1, o);
  EXPECT_EQ(st.frames, expected);
  const std::string probe = run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_read_frames -of default=nw=1 " + o.mp4);
  EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
  EXPECT_NE(probe.find("pix_fmt=yuv420p"), std::string::npos) << probe;
  EXPECT_NE(probe.find("width=320"), std::string::npos) << probe;
  EXPECT_NE(probe.find("height=180"), std::string::npos) << probe;
  EXPECT_NE(probe.find("r_frame_rate=24/1"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=" + std::to_string(expected)), std::string::npos) << probe;
  const std::string still = run("ffprobe -v error -show_entries stream=width,height -of default=nw=1 " + o.still);
  EXPECT_NE(still.find("width=320"), std::string::npos) << still;
  EXPECT_TRUE(only_finished_files());
}

TEST_F(RenderedEpisode, FirstAndLastFramesDifferAndTheGoalGhostIsInTheLast) {
  RenderOptions o = small();
  o.frames_dir = (dir_ / "frames").string();
  const RenderStats st = render_episode(*episode_, o);
  ASSERT_EQ(st.frames, frame_count(episode_->steps.size() - 1, o));
  // Decode the PNGs with ffmpeg into raw RGB: what a user's tools would see.
  auto decode = [&](int k) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%05d.png", k);
    const std::string raw = (dir_ / ("f" + std::to_string(k) + ".rgb")).string();
    run("ffmpeg -v error -y -i " + o.frames_dir + name + " -f rawvideo -pix_fmt rgb24 " + raw);
    std::ifstream in(raw, std::ios::binary);
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
  };
  const std::vector<unsigned char> first = decode(0), last = decode(st.frames - 1);
  ASSERT_EQ(first.size(), 320u * 180 * 3);
  ASSERT_EQ(last.size(), first.size());
  EXPECT_GT(diff(first, last, 320, 180).count, 200);
  // The goal ghost in the last frame: the same pose without ghosts looks different, greener with.
  Renderer r(kModel, 320, 180);
  std::vector<unsigned char> bare;
  const RecordedStep& end = episode_->steps.back();
  Frame f;
  f.qpos = end.qpos;
  r.render(f, bare);
  f.goal_rad = episode_->scenario.goal.angles_rad;
  std::vector<unsigned char> with;
  r.render(f, with);
  EXPECT_GT(diff(bare, with, 320, 180, 4).count, 100);
}

TEST_F(RenderedEpisode, MissingFfmpegUnwritablePathAndBadSizeFailCleanly) {
  RenderOptions o = small();
  o.mp4 = (dir_ / "x.mp4").string();
  ::setenv("KNUCKLE_FFMPEG", "/nonexistent/ffmpeg", 1);
  try {
    render_episode(*episode_, o);
    ADD_FAILURE() << "expected an error";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("--frames"), std::string::npos) << e.what();
  }
  ::unsetenv("KNUCKLE_FFMPEG");
  EXPECT_FALSE(fs::exists(o.mp4));

  o.mp4 = (dir_ / "no_such_dir" / "x.mp4").string();
  EXPECT_THROW(render_episode(*episode_, o), InputError);
  o.mp4 = (dir_ / "y.mp4").string();
  o.width = 5000;
  EXPECT_THROW(render_episode(*episode_, o), RenderError);
  EXPECT_FALSE(fs::exists(o.mp4));
  EXPECT_TRUE(only_finished_files());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 0);
}

TEST_F(RenderedEpisode, RenderCommandDrawsARunFolderAndFailsWithTwoWithoutFfmpeg) {
  Scenario s = shipped("wrap.yaml");
  const std::string run_dir = (dir_ / "run").string();
  write_run_folder(run_dir, s, run_episode(s));
  const std::string gif = (dir_ / "wrap.gif").string();
  std::string out = run(std::string(KNUCKLE_CLI) + " render " + run_dir + " --gif " + gif +
                        " --width 160 --height 90 --frames-per-step 1");
  EXPECT_NE(out.find("wrote " + gif), std::string::npos) << out;
  EXPECT_NE(run("ffprobe -v error -show_entries stream=codec_name -of default=nw=1 " + gif).find("codec_name=gif"),
            std::string::npos);
  const CliRun r = run_cli({"render", run_dir, "--out", (dir_ / "z.mp4").string()}, {}, {"KNUCKLE_FFMPEG=/nonexistent"});
  const std::string& msg = r.output;
  EXPECT_EQ(r.status, 2) << msg;
  EXPECT_NE(msg.find("ffmpeg was not found"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir_ / "z.mp4"));
}

// The paper's Fig. 5: both goal poses side by side in one PNG, decoded by ffmpeg.
TEST_F(RenderedEpisode, GoalPosesPanelHoldsBothGraspsSideBySide) {
  const std::string png = (dir_ / "fig5.png").string();
  std::vector<unsigned char> left, right;
  ASSERT_TRUE(goal_panels(shipped("pinch.yaml"), shipped("wrap.yaml"), png, left, right));
  EXPECT_GT(variance(left), 100.0);
  EXPECT_GT(variance(right), 100.0);
  EXPECT_GT(diff(left, right, 160, 120).count, 100);  // two different poses
  // A gripper model is refused: the panel draws one finger.
  EXPECT_THROW(render_goal_poses({shipped("gripper_pinch.yaml")}, png, 160, 120), RenderError);
}

namespace {

// Fingers of other knuckle counts are drawn from their generated model: the 2- and the 4-knuckle
// finger's goal poses differ, and a 2-knuckle episode renders a still with its own HUD (P1 P2).
TEST_F(RenderedEpisode, FingersOfOtherKnuckleCountsAreDrawn) {
  std::vector<unsigned char> left, right;
  ASSERT_TRUE(goal_panels(shipped("finger2.yaml"), shipped("finger4.yaml"), (dir_ / "goals.png").string(), left, right));
  EXPECT_GT(variance(left), 100.0);
  EXPECT_GT(diff(left, right, 160, 120).count, 100);
  Scenario two = shipped("finger2.yaml");
  const RecordedEpisode e = record(two, run_episode(two));
  ASSERT_EQ(e.steps.back().p_psi.size(), 2);
  RenderOptions o = small();
  o.still = (dir_ / "two.png").string();
  EXPECT_EQ(render_episode(e, o).frames, 1);
  EXPECT_TRUE(fs::exists(o.still));
}

}  // namespace
