// Inputs a user can give knuckle that it took badly: a cut-off a long search ignored, a trace cut
// off inside its last field, a frame rate that is not a number, a model whose sizes make MuJoCo
// allocate without bound, a model path that is missing or a FIFO. Each is now a clear exit, fast.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <functional>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/loop/loop.h"
#include "knuckle/mcts/mcts.h"
#include "knuckle/sim/model_file.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/sim/plant.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/worlds/quasi_static_world.h"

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

// The plant's simulation of one step reads the deadline too (a small timestep and a long dwell make
// a step take seconds); the loop ends the run as cut off, before the step it was in.
TEST(CutOff, ThePlantsWaitsEndAtTheDeadlineAndTheLoopCutsTheRunThere) {
  Scenario s = shipped("pinch.yaml");
  Plant plant(plant_world(s));
  plant.set_deadline(Deadline::after(0));
  EXPECT_THROW(plant.execute(Eigen::Vector3d(1, 1, 1), 5.0), DeadlinePassed);
  EXPECT_THROW(plant.lift(0.01, 1, 1), SimulationError);  // no palm: the finger cannot lift at all
  plant.set_deadline(Deadline());
  EXPECT_GT(plant.execute(Eigen::Vector3d(1, 1, 1), 5.0).step_s, 0);

  struct Slow final : World {
    explicit Slow(World& w) : inner(w) {}
    Sensed start() override { return inner.start(); }
    Sensed execute(const Controls& c) override {
      if (++steps > 3) throw DeadlinePassed();
      return inner.execute(c);
    }
    const FingerParams& finger() const override { return inner.finger(); }
    const char* name() const override { return "slow"; }
    World& inner;
    int steps = 0;
  };
  const Belief b = nominal_belief(s);
  QuasiStaticWorld eq1(b, 1);
  Slow world(eq1);
  NominalModel estimator(3);
  MctsPlanner planner(s.planner, estimator, /*noisy_readings=*/false, /*redrawn_per_action=*/false);
  Stop stop;
  stop.cutoff_s = 7;
  const LoopResult r = run_loop(world, b, estimator, planner, stop);
  EXPECT_EQ(r.status, PlanStatus::cut_off);
  EXPECT_EQ(r.reason, "the overall cut-off of 7 s (planner.cutoff_s) was reached");
  EXPECT_EQ(r.steps.size(), 4u);  // the start and the three steps that executed
}

class Inputs : public ScratchTest {
 protected:
  // A run folder of the shipped pinch episode.
  fs::path run_folder() { return pinch_run_folder(dir_ / "run"); }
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
  // (the model: the generated finger, written where scenario_model_file puts it)
  expect_refused(run, "trace.csv: line 2, column 'mj_state': expected the MuJoCo state of ");
  expect_refused(run, "finger-");
  expect_refused(run, ".xml: 10 numbers (time, qpos, qvel, act), got 9");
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

// The shipped finger with `from` replaced by `to` (each must be there once), written into `dir`.
class Models : public ScratchTest {
 protected:
  std::string finger_with(const std::string& name, const std::string& from, const std::string& to) {
    std::string t = read_file(model("finger.xml"));
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    const fs::path p = dir_ / name;
    write_file(p, t);
    return p.string();
  }
  // An asset before the shipped ones.
  std::string with_asset(const std::string& name, const std::string& xml) {
    return finger_with(name, "<asset>", "<asset>\n    " + xml);
  }
  // The check's message for a model, "" if it passes.
  static std::string refusal(const std::string& path) {
    try {
      check_model_file(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  // An episode on that model: exit 2 within a few seconds, the message naming `named`.
  void expect_episode_refused(const std::string& path, const std::string& named) {
    const auto t0 = std::chrono::steady_clock::now();
    const CliRun r = run_shell("timeout 60 " + std::string(KNUCKLE_CLI) + " episode " + model("pinch.yaml") +
                               " --set plant.model=" + path);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << "expected '" << named << "' in: " << r.output;
    EXPECT_LT(seconds_since(t0), 10.0) << r.output;
  }
  // A PNG's first 24 bytes (signature, IHDR) claiming w × h pixels: all MuJoCo reads to size it.
  void png_header(const fs::path& p, uint32_t w, uint32_t h) {
    std::string b = "\x89PNG\r\n\x1a\n";
    b += std::string("\0\0\0\x0d", 4) + "IHDR";
    for (uint32_t v : {w, h})
      for (int k = 3; k >= 0; --k) b += static_cast<char>((v >> (8 * k)) & 0xff);
    b += std::string("\x08\x02\0\0\0", 5);
    write_file(p, b);
  }
};

TEST_F(Models, TheShippedModelsPass) {
  for (const char* m : {"finger.xml", "finger_spatial.xml", "gripper.xml"}) EXPECT_EQ(refusal(model(m)), "") << m;
}

// offwidth="100000" reached `render` as "MuJoCo error: Offscreen framebuffer is not complete,
// error 0x8cd6" (exit 1), naming neither the file nor the attribute.
TEST_F(Models, AnOffscreenBufferBeyondTheRenderersLimitIsRefusedNamingIt) {
  const std::string off = finger_with("off.xml", "offwidth=\"1920\" offheight=\"1080\"", "offwidth=\"100000\" offheight=\"1080\"");
  const std::string named = "off.xml: line 16, <global offwidth>: expected at most 8192";
  EXPECT_NE(refusal(off).find(named), std::string::npos) << refusal(off);
  // Through `render` of a run folder whose scenario names that model.
  const fs::path run = dir_ / "run";
  ASSERT_EQ(run_cli({"episode", model("pinch.yaml"), "--set", "plant.model=finger.xml", "--dir", run.string()}).status, 0);
  std::string yaml = read_file(run / "scenario.yaml");
  const size_t at = yaml.find(model("finger.xml"));
  ASSERT_NE(at, std::string::npos) << yaml;
  write_file(run / "scenario.yaml", yaml.replace(at, model("finger.xml").size(), off));
  const CliRun r = run_cli({"render", run.string(), "--still", (dir_ / "s.png").string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "s.png"));
}

// A 100000 × 100000 height field took 5.5 GB and 24 s before MuJoCo's own exit 2.
TEST_F(Models, SizesThatMakeMuJoCoAllocateWithoutBoundAreRefusedBeforeItLoads) {
  expect_episode_refused(with_asset("hf.xml", "<hfield name=\"h\" nrow=\"100000\" ncol=\"100000\" size=\"1 1 1 1\"/>"),
                         "hf.xml: line 35, <hfield nrow ncol>: nrow × ncol = 100000 × 100000 = 10000000000 heights; "
                         "expected at most 16777216 heights");
  // A character reference is the number MuJoCo's parser reads.
  EXPECT_NE(refusal(with_asset("ent.xml", "<hfield name=\"h\" nrow=\"&#49;00000\" ncol=\"100000\" size=\"1 1 1 1\"/>"))
                .find("<hfield nrow ncol>"),
            std::string::npos);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"<texture name=\"t\" type=\"2d\" builtin=\"checker\" width=\"100000\" height=\"100000\"/>",
       "<texture width height>: 100000 × 100000 = 10000000000 texels; expected at most 67108864 texels"},
      {"<texture name=\"t\" type=\"skybox\" builtin=\"gradient\" width=\"4096\" height=\"4096\"/>",
       "<texture width height>: 6 faces × 4096 × 4096"}};
  int k = 0;
  for (const auto& [xml, named] : cases) {
    const std::string e = refusal(with_asset("t" + std::to_string(k++) + ".xml", xml));
    EXPECT_NE(e.find(named), std::string::npos) << e;
  }
  const std::vector<std::pair<std::string, std::string>> elsewhere = {
      {"<quality shadowsize=\"2048\"/>", "<quality shadowsize=\"100000\"/>"},
      {"<quality shadowsize=\"2048\"/>", "<quality shadowsize=\"2048\" offsamples=\"100000\"/>"},
      {"<compiler angle=\"degree\"/>", "<compiler angle=\"degree\"/><size njmax=\"1000000\"/>"},
      {"<compiler angle=\"degree\"/>", "<compiler angle=\"degree\"/><size nstack=\"1e12\"/>"},
      {"<compiler angle=\"degree\"/>", "<compiler angle=\"degree\"/><size nuser_body=\"100000000\"/>"},
      {"<worldbody>", "<worldbody><body><composite type=\"grid\" count=\"1000 1000 1\" spacing=\"0.01\"><geom size=\"0.001\"/></composite></body>"}};
  const std::vector<std::string> attrs = {"<quality shadowsize>", "<quality offsamples>", "<size njmax>", "<size nstack>",
                                          "<size nuser_body>", "<composite count>"};
  for (size_t i = 0; i < elsewhere.size(); ++i) {
    const std::string e = refusal(finger_with("e" + std::to_string(i) + ".xml", elsewhere[i].first, elsewhere[i].second));
    EXPECT_NE(e.find(attrs[i] + ": expected at most"), std::string::npos) << e;
  }
}

// An image or height field file's header gives its size: a small file can claim a huge image.
TEST_F(Models, AssetFilesAreHeldToTheSameLimitsAndMustBeRegularFiles) {
  png_header(dir_ / "huge.png", 100000, 100000);
  std::string e = refusal(with_asset("tex.xml", "<texture name=\"t\" type=\"2d\" file=\"huge.png\"/>"));
  EXPECT_NE(e.find("tex.xml: line 35, <texture file>: " + (dir_ / "huge.png").string() +
                   " is an image of 100000 × 100000 texels; expected at most 67108864 texels"),
            std::string::npos)
      << e;
  std::string bin(8, '\0');
  for (int k = 0; k < 2; ++k) bin[static_cast<size_t>(4 * k)] = '\xa0', bin[static_cast<size_t>(4 * k + 1)] = '\x86', bin[static_cast<size_t>(4 * k + 2)] = '\x01';
  write_file(dir_ / "huge.bin", bin);  // int32 nrow, ncol = 100000 (little-endian)
  e = refusal(with_asset("hfile.xml", "<hfield name=\"h\" file=\"huge.bin\" size=\"1 1 1 1\"/>"));
  EXPECT_NE(e.find("<hfield file>: " + (dir_ / "huge.bin").string() + " holds 100000 × 100000 heights"), std::string::npos) << e;
  // An included file is scanned too, and named.
  write_file(dir_ / "part.xml", "<mujoco><asset><hfield name=\"h\" nrow=\"100000\" ncol=\"100000\" size=\"1 1 1 1\"/></asset></mujoco>\n");
  e = refusal(finger_with("inc.xml", "<asset>", "<include file=\"part.xml\"/>\n  <asset>"));
  EXPECT_NE(e.find((dir_ / "part.xml").string() + ": line 1, <hfield nrow ncol>"), std::string::npos) << e;
  // A mesh file that is a FIFO would block MuJoCo as the model itself would.
  ASSERT_EQ(::mkfifo((dir_ / "mesh.stl").c_str(), 0600), 0);
  e = refusal(with_asset("mesh.xml", "<mesh name=\"m\" file=\"mesh.stl\"/>"));
  EXPECT_NE(e.find("mesh.stl: is not a regular file (a FIFO"), std::string::npos) << e;
}

// A FIFO as the model blocked `episode` for ever; a missing model and a cut one gave "XML parse
// error 3:" with MuJoCo's own message dropped.
TEST_F(Models, AMissingACutAndAFifoModelAreNamedForWhatTheyAre) {
  const fs::path fifo = dir_ / "fifo.xml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_episode_refused(fifo.string(), "fifo.xml: is not a regular file (a FIFO, a socket or a device); expected an MJCF model file");
  expect_episode_refused((dir_ / "none.xml").string(), "none.xml: missing: no such file; expected an MJCF model file");
  const std::string whole = read_file(model("finger.xml"));
  write_file(dir_ / "cut.xml", whole.substr(0, whole.size() / 2));
  expect_episode_refused((dir_ / "cut.xml").string(), "cut.xml: cannot load the MJCF model: XML parse error");
  const CliRun r = run_shell("timeout 60 " + std::string(KNUCKLE_CLI) + " episode " + model("pinch.yaml") +
                             " --set plant.model=" + (dir_ / "cut.xml").string());
  EXPECT_NE(r.output.find("Error=XML_ERROR"), std::string::npos) << "MuJoCo's own words: " << r.output;
  EXPECT_EQ(r.output.find("\n", r.output.find("XML parse error")), r.output.size() - 1) << "one line: " << r.output;
  EXPECT_EQ(one_line("XML parse error 3:\nError=XML_ERROR_EMPTY_DOCUMENT\n"), "XML parse error 3: Error=XML_ERROR_EMPTY_DOCUMENT");
}

}  // namespace

// A retired key through the command line, in a file and as --set: exit 2, the key that replaces it
// named (scenario.cc kRetiredKeys).
TEST(RetiredKeys, TheCommandLineNamesTheReplacement) {
  const fs::path dir = fs::temp_directory_path() / ("knuckle_retired_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string text = read_file(model("pinch.yaml"));
  text.replace(text.find("planner:\n"), 9, "planner:\n  adapt_stiffness: false\n");
  const std::string old = (dir / "old.yaml").string();
  std::ofstream(old) << text;
  CliRun r = run_cli({"plan", old});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("key 'planner.adapt_stiffness': removed (line 25); use belief.estimator: fit"), std::string::npos)
      << r.output;
  for (const auto& [set, replacement] : std::vector<std::pair<std::string, std::string>>{
           {"planner.adapt_stiffness=true", "removed; use belief.estimator: fit"},
           {"planner.stiffness_posterior=true", "removed; use belief.estimator: posterior"},
           {"planner.posterior_under_episode_noise=false", "removed; use belief.estimator: auto"},
           {"planner.offset_under_action_noise=true", "removed; use belief.estimator: offset"},
           {"planner.noise_aware_target=true", "moved; use experimental.noise_aware_target"},
           {"planner.root_particles=16", "moved; use experimental.root_particles"}}) {
    for (const char* command : {"plan", "episode"}) {
      r = run_cli({command, model("pinch.yaml"), "--set", set});
      EXPECT_EQ(r.status, 2) << command << " " << set << ": " << r.output;
      const std::string key = set.substr(0, set.find('='));
      EXPECT_NE(r.output.find("key '" + key + "': " + replacement), std::string::npos) << r.output;
    }
  }
  fs::remove_all(dir);
}
