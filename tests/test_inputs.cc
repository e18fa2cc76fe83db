// Inputs a user can give knuckle that it took badly: a cut-off a long search ignored, a trace cut
// off inside its last field, a frame rate that is not a number, a model whose sizes make MuJoCo
// allocate without bound, a model path that is missing or a FIFO. Each is now a clear exit, fast.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <functional>

#include "fixture.h"
#include "knuckle/finger_problem.h"
#include "knuckle/mcts.h"
#include "knuckle/planner.h"
#include "knuckle/render_episode.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A run that `args` make search for ever, timed; it must end as cut off (exit 4) soon after the
// 1 s cut-off, whatever the machine.
void expect_cut_off_soon(const std::vector<std::string>& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r = run_cli(args);
  const double took = seconds_since(t0);
  EXPECT_EQ(r.status, 4) << r.output;
  EXPECT_NE(r.output.find("cut-off of 1 s (planner.cutoff_s)"), std::string::npos) << r.output;
  EXPECT_LT(took, 5.0) << r.output;
}

class Inputs : public ScratchTest {
 protected:
  // A run folder of the shipped pinch episode.
  fs::path run_folder() {
    const fs::path d = dir_ / "run";
    const CliRun r = run_cli({"episode", model("pinch.yaml"), "--dir", d.string()});
    EXPECT_EQ(r.status, 0) << r.output;
    return d;
  }
};

// The cut-off was checked only between steps: one step's search of 10^8 iterations ran 40 s past
// a cut-off of 5 s. The search itself stops at the deadline now.
TEST(CutOff, APlanEndsAtTheCutOffInsideAStepsSearch) {
  for (const std::string cap : {"600", "1"})
    expect_cut_off_soon({"plan", model("pinch.yaml"), "--iters", "100000000", "--set", "planner.cutoff_s=1", "--set",
                         "planner.step_cap=" + cap});
}

TEST(CutOff, AnEpisodeAndTheGripperEndAtTheCutOff) {
  expect_cut_off_soon({"episode", model("pinch.yaml"), "--iters", "100000000", "--set", "planner.cutoff_s=1"});
  expect_cut_off_soon({"episode", model("gripper_pinch.yaml"), "--iters", "100000000", "--set", "planner.cutoff_s=1"});
}

// A deadline only ever ends a search: one that does not pass changes nothing of it, and a passed
// one ends it at once, saying so.
TEST(CutOff, ADeadlineThatDoesNotPassChangesNothing) {
  const Scenario s = shipped("pinch.yaml");
  const FingerProblem prob(nominal_belief(s));
  Mcts<FingerProblem> plain(prob, s.planner.mcts, 7), timed(prob, s.planner.mcts, 7), late(prob, s.planner.mcts, 7);
  const SearchStats a = plain.search(prob.start());
  const SearchStats b = timed.search(prob.start(), Deadline::after(3600));
  EXPECT_FALSE(a.cut_off);
  EXPECT_FALSE(b.cut_off);
  EXPECT_EQ(a.action, b.action);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.root_value, b.root_value);
  const SearchStats c = late.search(prob.start(), Deadline::after(0));
  EXPECT_TRUE(c.cut_off);
  EXPECT_EQ(c.iterations, 0);
  EXPECT_TRUE(Deadline().none());
  EXPECT_TRUE(Deadline::after(1e300).none());
  EXPECT_FALSE(Deadline::after(1e300).passed());
  // And the whole plan with a cut-off far away is the plan without one.
  Scenario far = s;
  far.planner.cutoff_s = 1e6;
  const PlanResult p = plan_mcts(s), q = plan_mcts(far);
  ASSERT_EQ(p.steps(), q.steps());
  for (int i = 1; i <= p.steps(); ++i) EXPECT_EQ(p.trace[i].action, q.trace[i].action) << i;
  EXPECT_EQ(p.total().positive_work, q.total().positive_work);
}

// The lines of a text, each without its newline.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  size_t from = 0;
  for (size_t nl; (nl = text.find('\n', from)) != std::string::npos; from = nl + 1) v.push_back(text.substr(from, nl - from));
  if (from < text.size()) v.push_back(text.substr(from));
  return v;
}
std::string joined(const std::vector<std::string>& lines) {
  std::string t;
  for (const std::string& l : lines) t += l + "\n";
  return t;
}

// A run folder whose trace was cut off or edited, rendered: exit 2 naming the trace (or the
// summary), the line and the column; nothing drawn.
void expect_refused(const fs::path& run, const std::string& named) {
  const CliRun r = run_cli({"render", run.string(), "--still", (run.parent_path() / "still.png").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << "expected '" << named << "' in: " << r.output;
  EXPECT_FALSE(fs::exists(run.parent_path() / "still.png"));
}

// A trace cut inside its last row's mj_state was accepted: `render` exited 0 and drew 37 of the
// 74 steps summary.json reports. Cut anywhere, it is refused now.
TEST_F(Inputs, ACutOffTraceIsRefusedNamingTheLineAndColumn) {
  const fs::path run = run_folder(), trace = run / "trace.csv";
  const std::string whole = read_file(trace);
  const std::vector<std::string> lines = lines_of(whole);
  ASSERT_GT(lines.size(), 10u);
  const std::string last = std::to_string(lines.size());
  // Halved inside the last row's MuJoCo state, no newline after it.
  const size_t state = whole.rfind(',') + 1, half = state + (whole.size() - state) / 2;
  write_file(trace, whole.substr(0, half));
  expect_refused(run, "trace.csv: line " + last + ", column 'mj_state': the file ends inside this line");
  // Cut inside another column.
  write_file(trace, whole.substr(0, whole.rfind(',', state - 2) - 3));
  expect_refused(run, "trace.csv: line " + last + ", column '");
  // The same cut with the newline put back: the state is shorter than the start row's.
  write_file(trace, whole.substr(0, half) + "\n");
  expect_refused(run, "trace.csv: line " + last + ", column 'mj_state': expected the MuJoCo state of");
  // Cut at the end of a line half way: fewer rows than the summary's steps.
  std::vector<std::string> head(lines.begin(), lines.begin() + static_cast<long>(lines.size() / 2));
  write_file(trace, joined(head));
  expect_refused(run, "trace.csv: line " + std::to_string(head.size()) + ", column 'step': the trace ends at step " +
                          std::to_string(head.size() - 2) + " but " + (run / "summary.json").string() + " says");
  // Rows out of order.
  std::vector<std::string> swapped = lines;
  std::swap(swapped[3], swapped[4]);
  write_file(trace, joined(swapped));
  expect_refused(run, "trace.csv: line 4, column 'step': expected step 2");
  // Every state one number short: the model's own size decides.
  std::vector<std::string> short_states = lines;
  for (size_t i = 1; i < short_states.size(); ++i) short_states[i] = short_states[i].substr(0, short_states[i].rfind(' '));
  write_file(trace, joined(short_states));
  expect_refused(run, "trace.csv: line 2, column 'mj_state': expected the MuJoCo state of " + model("finger.xml") +
                          ": 10 numbers (time, qpos, qvel, act), got 9");
  // And the summary must say how many steps there were.
  write_file(trace, whole);
  const std::string summary = read_file(run / "summary.json");
  write_file(run / "summary.json", summary.substr(0, summary.size() / 2));
  expect_refused(run, "summary.json: not JSON");
  write_file(run / "summary.json", "{\"steps\": -3}\n");
  expect_refused(run, "summary.json: key 'steps': expected a whole number of steps >= 0, got -3");
  // Whole again, it renders.
  write_file(run / "summary.json", summary);
  const CliRun r = run_cli({"render", run.string(), "--still", (dir_ / "still.png").string()});
  EXPECT_EQ(r.status, 0) << r.output;
}

// `--fps nan` passed the range check (NaN compares false) and failed in ffmpeg with exit 1.
TEST_F(Inputs, AFrameRateThatIsNoNumberIsBadInputNamingTheFlag) {
  const fs::path run = run_folder();
  for (const std::string fps : {"nan", "-nan", "inf", "0", "241"}) {
    const CliRun r = run_cli({"render", run.string(), "--out", (dir_ / "v.mp4").string(), "--fps", fps});
    EXPECT_EQ(r.status, 2) << fps << ": " << r.output;
    EXPECT_NE(r.output.find("fps (--fps, render.fps): expected a frame rate in (0, 240]"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

// The same check, on the options themselves: every one named, NaN and out-of-range alike.
TEST(RenderSettings, EveryOptionOutOfItsRangeIsNamed) {
  const std::vector<std::pair<std::function<void(RenderSettings&)>, std::string>> cases = {
      {[](RenderSettings& o) { o.fps = std::nan(""); }, "fps (--fps, render.fps)"},
      {[](RenderSettings& o) { o.fps = -1; }, "fps (--fps, render.fps)"},
      {[](RenderSettings& o) { o.width = -5; }, "width (--width, render.width)"},
      {[](RenderSettings& o) { o.height = kMaxPixels + 1; }, "height (--height, render.height)"},
      {[](RenderSettings& o) { o.frames_per_step = 0; }, "frames_per_step (--frames-per-step, render.frames_per_step)"},
      {[](RenderSettings& o) { o.hold_end_s = std::nan(""); }, "hold_end_s"}};
  for (const auto& [spoil, named] : cases) {
    RenderSettings o;
    check_render_settings(o);  // the defaults pass
    spoil(o);
    try {
      check_render_settings(o);
      ADD_FAILURE() << named << " passed";
    } catch (const RenderError& e) {
      EXPECT_NE(std::string(e.what()).find("render: " + named + ": expected"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
