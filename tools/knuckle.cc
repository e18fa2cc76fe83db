// knuckle: the command line. One struct per subcommand (its flags, its run), registered in
// all_commands(); main() parses, runs the chosen one, and maps errors to the exit codes of
// errors.h in one place.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <memory>
#include <optional>

#include "bench.h"
#include "knuckle/child_process.h"
#include "knuckle/cleanup.h"
#include "knuckle/errors.h"
#include "knuckle/files.h"
#include "knuckle/episode.h"
#include "knuckle/grasp.h"
#include "knuckle/lattice_search.h"
#include "knuckle/planner.h"
#include "knuckle/plant.h"
#include "knuckle/render_episode.h"
#include "knuckle/replay.h"
#include "knuckle/video.h"
#include "knuckle/scenario.h"
#include "knuckle/sweep.h"
#include "knuckle/trace.h"

using namespace knuckle;

namespace {

Eigen::Vector3d parse_triple(const std::string& text, const std::string& flag) {
  std::stringstream ss(text);
  std::string part;
  Eigen::Vector3d v;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n >= 3) throw ScenarioError("command line", flag, "expected three numbers like 50,0,0, got '" + text + "'");
    try {
      size_t used = 0;
      v[n] = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw ScenarioError("command line", flag, "expected three numbers like 50,0,0, got '" + text + "'");
    }
    ++n;
  }
  if (n != 3 || (!text.empty() && text.back() == ','))
    throw ScenarioError("command line", flag, "expected three numbers like 50,0,0, got '" + text + "'");
  return v;
}

// A seed as the scenario file takes it: a whole number in [0, 2^53] ("-1" must not wrap around).
uint64_t parse_seed(const std::string& text, const std::string& flag) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = text.empty() || text[0] == '-' || text[0] == '+' ? 0 : std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || !end || *end != '\0' || errno == ERANGE || v > (1ull << 53))
    throw ScenarioError("command line", flag, "expected a whole number in [0, 2^53], got '" + text + "'");
  return v;
}

struct CommonFlags {
  std::string scenario;
  std::string out;
  std::string summary_json;
  std::string seed;
  std::optional<double> sigma;
  std::string neutral;
  std::optional<int> iters;
  std::string cost;

  void add(CLI::App* app, bool planner_flags) {
    app->add_option("scenario", scenario, "scenario file, e.g. models/pinch.yaml")->required();
    app->add_option("--out", out, "per-step trace: .csv or .json");
    app->add_option("--summary-json", summary_json, "write the summary as JSON here");
    app->add_option("--neutral", neutral, "neutral angles in degrees, e.g. 50,0,0");
    if (planner_flags) {
      app->add_option("--seed", seed, "planner seed");
      app->add_option("--sigma", sigma, "stiffness uncertainty, fraction of ideal K");
      app->add_option("--iters", iters, "MCTS iterations per step");
      app->add_option("--cost", cost, "cost the planner minimises: positive_work | eq2");
    }
  }

  // The outputs are checked before any work, so a bad path costs nothing.
  Scenario load() const {
    if (!out.empty()) check_output_file(out);
    if (!summary_json.empty()) check_output_file(summary_json);
    Scenario s = load_scenario(scenario);
    Overrides o;
    if (!seed.empty()) o.seed = parse_seed(seed, "--seed");
    o.sigma = sigma;
    o.iterations = iters;
    if (!neutral.empty()) o.neutral_deg = parse_triple(neutral, "--neutral");
    if (!cost.empty()) o.cost = cost;
    apply_overrides(s, o);
    return s;
  }
};

int exit_code(PlanStatus st) {
  switch (st) {
    case PlanStatus::reached: return kExitOk;
    case PlanStatus::unreachable: return kExitUnreachable;
    case PlanStatus::cut_off: return kExitCutOff;
  }
  return kExitOk;
}

// The plot script: beside the executable in a build of the source tree (build/knuckle →
// tools/plot_sweep.py), in an install (bin/knuckle → share/knuckle/), or the source tree this
// was built from. Never looked up in the working folder.
std::string default_plot_script() {
  const std::string exe = executable_folder();
  for (const std::string& p : {exe + "/../tools/plot_sweep.py", exe + "/../share/knuckle/plot_sweep.py",
                               std::string(KNUCKLE_SOURCE_DIR "/tools/plot_sweep.py")})
    if (!exe.empty() && ::access(p.c_str(), R_OK) == 0) return p;
  return "";
}

int report(const Scenario& s, const PlanResult& r, const CommonFlags& f) {
  std::cout << summary_text(s, r);
  if (!f.out.empty()) write_trace(f.out, r);
  if (!f.summary_json.empty()) write_file_atomic(f.summary_json, summary_json(s, r));
  return exit_code(r.status);
}

// A subcommand: its flags and what it runs. main() registers every one of them, parses, runs the
// chosen one and maps errors to exit codes in one place.
struct Command {
  virtual ~Command() = default;
  virtual const char* name() const = 0;
  virtual const char* help() const = 0;
  virtual void add_flags(CLI::App& app) = 0;
  virtual int run() = 0;
};

struct PlanCommand : Command {
  CommonFlags f;
  const char* name() const override { return "plan"; }
  const char* help() const override { return "plan a trajectory with MCTS (receding horizon)"; }
  void add_flags(CLI::App& app) override { f.add(&app, true); }
  int run() override {
    const Scenario s = f.load();
    return report(s, plan_mcts(s), f);
  }
};

struct OptimalCommand : Command {
  CommonFlags f;
  const char* name() const override { return "optimal"; }
  const char* help() const override { return "the exact lattice optimum (Dijkstra, positive_work)"; }
  void add_flags(CLI::App& app) override { f.add(&app, false); }
  int run() override {
    const Scenario s = f.load();
    return report(s, plan_optimal(s), f);
  }
};

struct EpisodeCommand : Command {
  CommonFlags f;
  std::string dir, plant_noise;
  bool adapt = false;
  RenderOptions render;  // only the outputs are set by flags
  const char* name() const override { return "episode"; }
  const char* help() const override { return "closed loop: plan on Eq. 1, execute in MuJoCo, observe, replan"; }
  void add_flags(CLI::App& app) override {
    f.add(&app, true);
    app.add_option("--dir", dir, "run folder for trace.csv, summary.json, scenario.yaml");
    app.add_flag("--adapt-stiffness", adapt, "estimate each knuckle's stiffness from what was observed");
    app.add_option("--plant-noise", plant_noise, "per_action | per_episode");
    app.add_option("--video", render.mp4, "also render the episode to this MP4");
    app.add_option("--still", render.still, "and its final pose to this PNG");
  }
  int run() override {
    Scenario s = f.load();
    if (adapt) s.planner.adapt_stiffness = true;
    if (!plant_noise.empty()) {
      if (plant_noise == "per_action") s.plant.noise = PlantNoise::per_action;
      else if (plant_noise == "per_episode") s.plant.noise = PlantNoise::per_episode;
      else throw ScenarioError("command line", "--plant-noise", "expected 'per_action' or 'per_episode', got '" + plant_noise + "'");
    }
    RenderOptions ro = render_options(s);  // the scenario's render section, with the outputs from the flags
    ro.mp4 = render.mp4, ro.still = render.still;
    // Every output is checked before simulating.
    if (!ro.mp4.empty()) check_output_file(ro.mp4);
    if (!ro.still.empty()) check_output_file(ro.still);
    if (!dir.empty()) check_output_folder(dir, kRunFolderKind);
    auto print_rendered = [&](const RenderStats& st) {
      if (!ro.mp4.empty()) std::cout << "video            " << ro.mp4 << " (" << st.frames << " frames)\n";
      if (!ro.still.empty()) std::cout << "still            " << ro.still << "\n";
    };
    const bool draw = !ro.mp4.empty() || !ro.still.empty();
    if (s.gripper.enabled) {
      const GraspResult g = run_grasp(s);
      std::cout << grasp_summary_text(s, g);
      if (!dir.empty()) {
        write_grasp_folder(dir, s, g);
        std::cout << "run folder       " << dir << "\n";
      }
      if (draw) print_rendered(render_grasp(s, g, ro));
      return g.plan_status == PlanStatus::unreachable ? kExitUnreachable : kExitOk;
    }
    const EpisodeResult r = run_episode(s);
    std::cout << episode_summary_text(s, r);
    if (!dir.empty()) {
      write_run_folder(dir, s, r);
      std::cout << "run folder       " << dir << "\n";
    }
    if (draw) print_rendered(render_episode(record(s, r), ro));
    return exit_code(r.status);
  }
};

struct RenderCommand : Command {
  std::string run_dir;
  RenderOptions outputs;
  std::optional<int> width, height, frames_per_step;
  std::optional<double> fps;
  const char* name() const override { return "render"; }
  const char* help() const override { return "draw a recorded episode (no re-simulation), headless"; }
  void add_flags(CLI::App& app) override {
    app.add_option("run_dir", run_dir, "run folder written by 'knuckle episode --dir'")->required();
    app.add_option("--out", outputs.mp4, "H.264 MP4 (default renders/<goal>.mp4 unless --gif/--frames/--still)");
    app.add_option("--gif", outputs.gif, "animated GIF");
    app.add_option("--frames", outputs.frames_dir, "PNG stills, one per frame, into this folder (needs no ffmpeg)");
    app.add_option("--still", outputs.still, "PNG of the final pose");
    app.add_option("--width", width, "pixels (default: the scenario's render.width)")->check(CLI::Range(kMinPixels, kMaxPixels));
    app.add_option("--height", height, "pixels (default: render.height)")->check(CLI::Range(kMinPixels, kMaxPixels));
    app.add_option("--fps", fps, "frames per second, in (0, 240] (default: render.fps)");  // checked where it is used
    app.add_option("--frames-per-step", frames_per_step, "frames per executed step")->check(CLI::Range(1, kMaxFramesPerStep));
  }
  int run() override {
    const RecordedEpisode e = read_run_folder(run_dir);
    RenderOptions ro = render_options(e.scenario);  // the scenario's render section, then the flags
    ro.mp4 = outputs.mp4, ro.gif = outputs.gif, ro.frames_dir = outputs.frames_dir, ro.still = outputs.still;
    if (width) ro.width = *width;
    if (height) ro.height = *height;
    if (fps) ro.fps = *fps;
    if (frames_per_step) ro.frames_per_step = *frames_per_step;
    if (ro.mp4.empty() && ro.gif.empty() && ro.frames_dir.empty() && ro.still.empty())
      ro.mp4 = "renders/" + (e.scenario.goal.name.empty() ? std::string("episode") : e.scenario.goal.name) + ".mp4";
    const RenderStats st = render_episode(e, ro);
    std::cout << "rendered " << st.frames << " frames at " << ro.width << "x" << ro.height << " in " << st.render_s
              << " s (" << st.frames / st.render_s << " frames/s)\n";
    for (const std::string* p : {&ro.mp4, &ro.gif, &ro.still, &ro.frames_dir})
      if (!p->empty()) std::cout << "wrote " << *p << "\n";
    return kExitOk;
  }
};

struct ReplayCommand : Command {
  std::string trace, scenario, out, model;
  std::optional<bool> gravity;
  const char* name() const override { return "replay"; }
  const char* help() const override { return "execute a planned trace open loop in MuJoCo beside Eq. 1"; }
  void add_flags(CLI::App& app) override {
    app.add_option("trace", trace, "trace CSV written by 'knuckle plan --out'")->required();
    app.add_option("--scenario", scenario, "scenario the trace was planned for")->required();
    app.add_option("--model", model, "MJCF model instead of the scenario's (e.g. models/finger_spatial.xml)");
    app.add_option("--gravity", gravity, "override the scenario's plant.gravity (true/false)");
    app.add_option("--out", out, "write the comparison as CSV");
  }
  int run() override {
    if (!out.empty()) check_output_file(out);
    Scenario s = load_scenario(scenario);
    if (!model.empty()) s.plant.model_path = model;
    if (gravity) s.plant.gravity = *gravity;
    const std::vector<ControlRow> controls = read_trace_controls(trace, s);
    Plant plant(plant_world(s));
    const ReplayResult r = replay(plant, controls);
    std::cout << replay_table(r);
    if (!out.empty()) write_file_atomic(out, replay_csv(r));
    return kExitOk;
  }
};

struct SweepCommand : Command {
  SweepOptions sw;
  std::string shard, seed, plot_script;
  std::vector<std::string> merge;
  bool no_plot = false, grasp_test = false;
  const char* name() const override { return "sweep"; }
  const char* help() const override { return "the paper's Table I and Figs. 6-8 on the closed loop, with plots"; }
  void add_flags(CLI::App& app) override {
    app.add_option("--models", sw.models_dir, "folder holding pinch.yaml and wrap.yaml");
    app.add_option("--out", sw.out_dir, "output folder (CSV, Markdown, PNG)");
    app.add_option("--jobs", sw.jobs, "threads (default: the machine's cores); results do not depend on it")
        ->check(CLI::Range(1, kMaxJobs));
    app.add_option("--shard", shard, "run only slice i of N (i/N, 0-based), for array jobs; then --merge");
    app.add_option("--merge", merge, "join these shard folders into --out and aggregate")->expected(1, -1);
    app.add_option("--seed", seed, "base seed; each trial's seed derives from it and the trial's number");
    app.add_option("--table1-trials", sw.table1_trials, "trials per grasp for Table I")->check(CLI::Range(1, 1000));
    app.add_option("--fig7-trials", sw.fig7_trials, "trials per point of Fig. 7")->check(CLI::Range(1, 1000));
    app.add_option("--fig8-trials", sw.fig8_trials, "trials per point of Fig. 8")->check(CLI::Range(1, 1000));
    app.add_option("--plot-script", plot_script, "matplotlib script that draws the PNGs (default: tools/plot_sweep.py of this build)");
    app.add_flag("--no-plot", no_plot, "skip the PNG plots");
    app.add_flag("--quiet", sw.quiet, "no progress on stderr");
    app.add_flag("--grasp-test", grasp_test, "the gripper's hold rate over sigma and object size, with a plot");
  }
  int run() override {
    if (!shard.empty()) {
      int i = -1, n = -1;
      char tail = 0;
      if (std::sscanf(shard.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
        throw ScenarioError("command line", "--shard", "expected i/N with 0 <= i < N, got '" + shard + "'");
      sw.shard = i;
      sw.shards = n;
    }
    if (!seed.empty()) sw.seed = parse_seed(seed, "--seed");
    if (!no_plot && sw.shards == 1) {
      sw.plot_script = plot_script.empty() ? default_plot_script() : plot_script;
      if (sw.plot_script.empty())
        throw InputError("command line", "--plot-script",
                         "cannot find tools/plot_sweep.py beside this executable; give its path, or --no-plot");
      // Debian's interpreter, where python3-matplotlib installs (a python3 earlier on PATH, e.g.
      // a pyenv one, does not see it).
      sw.python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : find_program("python3");
      if (sw.python.empty())
        throw InputError("command line", "--plot-script", "no python3 to run it; install python3-matplotlib, or --no-plot");
    }
    if (grasp_test) {
      run_grasp_test(sw);
      std::cout << "Hold rate (" << sw.out_dir << "/grasp_test.md)\n" << std::ifstream(sw.out_dir + "/grasp_test.md").rdbuf();
    } else if (!merge.empty()) {
      merge_sweep(merge, sw);
    } else {
      run_sweep(sw);
    }
    if (sw.shards > 1) {
      std::cout << "shard " << sw.shard << "/" << sw.shards << " written to " << sw.out_dir
                << "; join the shards with: knuckle sweep --merge DIR... --out OUT\n";
      return kExitOk;
    }
    if (!grasp_test) {
      std::cout << "Table I (" << sw.out_dir << "/table1.md)\n" << std::ifstream(sw.out_dir + "/table1.md").rdbuf();
      std::cout << "Figures 7 and 8: " << sw.out_dir << "/fig7.md, " << sw.out_dir << "/fig8.md\n";
    }
    if (!sw.plot_script.empty()) std::cout << "Plots: " << sw.out_dir << "/*.png\n";
    return kExitOk;
  }
};

struct BenchCommand : Command {
  BenchOptions o;
  const char* name() const override { return "bench"; }
  const char* help() const override { return "planner benchmark: reach rate, cost vs optimum, time"; }
  void add_flags(CLI::App& app) override {
    app.add_option("--models", o.models_dir, "folder holding pinch.yaml and wrap.yaml");
    app.add_option("--seeds", o.seeds, "seeds per configuration")->check(CLI::Range(1, 1000));
    app.add_option("--json", o.json_path, "also write the figures as JSON");
    app.add_flag("--ablation", o.ablation, "add the paper-faithful and other-rollout variants");
  }
  int run() override { return run_bench(o); }
};

// Reports an error and returns its exit code (unless an interrupt is being handled: then it is
// the interrupt's exit, and the error is only what the interrupt caused).
int fail(int code, const std::string& message) {
  exit_status(code);
  std::cerr << "knuckle: " << message << "\n";
  return code;
}

// Every command, in the order --help lists them.
std::vector<std::unique_ptr<Command>> all_commands() {
  std::vector<std::unique_ptr<Command>> v;
  v.push_back(std::make_unique<PlanCommand>());
  v.push_back(std::make_unique<OptimalCommand>());
  v.push_back(std::make_unique<EpisodeCommand>());
  v.push_back(std::make_unique<RenderCommand>());
  v.push_back(std::make_unique<ReplayCommand>());
  v.push_back(std::make_unique<SweepCommand>());
  v.push_back(std::make_unique<BenchCommand>());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  install_interrupt_cleanup();  // Ctrl-C / SIGTERM remove the temporaries, exit 130 / 143
  CLI::App app{"knuckle: energy-optimal control of a variable-stiffness tendon-driven finger"};
  app.footer("Exit status: 0 reached, 1 run-time failure, 2 bad input, 3 goal unreachable, 4 cut off, "
             "130/143 interrupted.");
  app.set_version_flag("--version", std::string("knuckle ") + KNUCKLE_VERSION + " (MuJoCo " + mujoco_version() + ")");
  app.require_subcommand(1);
  const std::vector<std::unique_ptr<Command>> commands = all_commands();
  std::vector<std::pair<CLI::App*, Command*>> registered;
  for (const auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c->name(), c->help());
    c->add_flags(*sub);
    registered.push_back({sub, c.get()});
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "knuckle: " << e.what() << "\n" << "run 'knuckle --help' for usage\n";
    return kExitBadInput;
  }
  try {
    for (const auto& [sub, cmd] : registered)
      if (*sub) return exit_status(cmd->run());
  } catch (const InputError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitFailure, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitFailure, e.what());
  }
  return exit_status(kExitOk);
}
