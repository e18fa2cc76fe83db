// The commands that simulate or render (MuJoCo, OSMesa): built only into knuckle-sim, which the
// `knuckle` front executes for them (tools/cli.h).
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <sys/stat.h>
#include <unistd.h>

#include "bench.h"
#include "cli.h"
#include "knuckle/io/child_process.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/episodes/grasp.h"
#include "knuckle/sim/plant.h"
#include "knuckle/io/progress.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/sim/replay.h"
#include "knuckle/experiments/grasp_test.h"
#include "knuckle/experiments/sweep.h"
#include "knuckle/records/trace.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle::cli {

// The folder of pinch.yaml and wrap.yaml when --models is not given: ./models where it exists (a
// clone of the repository), else the install's (bin/knuckle-sim → share/knuckle/models), else the
// source tree this was built from.
std::string default_models_dir() {
  if (::access("models/pinch.yaml", R_OK) == 0) return "models";
  const std::string exe = executable_folder();
  for (const std::string& p : {exe + "/../share/knuckle/models", std::string(KNUCKLE_SOURCE_DIR "/models")})
    if (!exe.empty() && ::access((p + "/pinch.yaml").c_str(), R_OK) == 0) return p;
  return "models";  // and the error names it
}

// A plot script: beside the executable in a build of the source tree (build/knuckle →
// tools/plot_sweep.py), in an install (bin/knuckle → share/knuckle/), or the source tree this
// was built from. Never looked up in the working folder.
std::string default_plot_script(const std::string& name) {
  const std::string exe = executable_folder();
  for (const std::string& p : {exe + "/../tools/" + name, exe + "/../share/knuckle/" + name,
                               std::string(KNUCKLE_SOURCE_DIR "/tools/") + name})
    if (!exe.empty() && ::access(p.c_str(), R_OK) == 0) return p;
  return "";
}

PlotScript find_plot_script(const std::string& given, const std::string& name) {
  PlotScript p{given.empty() ? default_plot_script(name) : given, ""};
  if (p.script.empty())
    throw InputError("command line", "--plot-script", "cannot find tools/" + name + " beside this executable; give its path, or --no-plot");
  p.python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : find_program("python3");
  if (p.python.empty()) throw InputError("command line", "--plot-script", "no python3 to run it; install python3-matplotlib, or --no-plot");
  return p;
}

bool parse_shard(const std::string& text, int& i, int& n) {
  char tail = 0;
  return std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) == 2 && n >= 1 && i >= 0 && i < n;
}

namespace {

// A goal's name as the name of a file in renders/: letters, digits, '-', '_' and '.' kept, any
// other character '_', never a leading '.' or '-' (a run folder from elsewhere names its goal, and
// "../x" must not leave renders/).
std::string file_name_of(const std::string& goal) {
  std::string f;
  for (const char c : goal) f += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  if (f.empty()) return "episode";
  if (f[0] == '.' || f[0] == '-') f[0] = '_';
  return f;
}

struct EpisodeCommand : Command {
  CommonFlags f;
  std::string dir;
  bool adapt = false, quiet = false;
  RenderOptions render;  // only the outputs are set by flags
  const char* name() const override { return "episode"; }
  const char* help() const override { return sim_command("episode").help; }
  void add_flags(CLI::App& app) override {
    f.add(&app, true);
    app.add_option("--dir", dir, "run folder for trace.csv, summary.json, scenario.yaml");
    app.add_flag("--adapt-stiffness", adapt, "estimate each knuckle's stiffness from what was observed (belief.estimator: fit)");
    app.add_option("--video", render.mp4, "also render the episode to this MP4");
    app.add_option("--still", render.still, "and its final pose to this PNG");
    app.add_flag("--quiet", quiet, "no progress on stderr");
  }
  int run() override {
    set_quiet(quiet);
    // Every output is checked before simulating.
    if (!render.mp4.empty()) check_output_file(render.mp4);
    if (!render.still.empty()) check_output_file(render.still);
    if (!dir.empty()) check_output_folder(dir, kRunFolderKind);
    Scenario s = f.load(IoPaths().output_folder(dir, "--dir").output_file(render.mp4, "--video").output_file(render.still, "--still"));
    if (adapt) s.belief.estimator = EstimatorKind::fit;
    RenderOptions ro = render_options(s);  // the scenario's render section, with the outputs from the flags
    ro.mp4 = render.mp4, ro.still = render.still;
    auto print_rendered = [&](const RenderStats& st) {
      if (!ro.mp4.empty()) std::cout << "video            " << ro.mp4 << " (" << st.frames << " frames)\n";
      if (!ro.still.empty()) std::cout << "still            " << ro.still << "\n";
    };
    const bool draw = !ro.mp4.empty() || !ro.still.empty();
    // An episode's trace is CSV (the run folder's columns); a gripper run writes only its folder.
    const bool csv = f.out.size() >= 4 && f.out.compare(f.out.size() - 4, 4, ".csv") == 0;
    if (!f.out.empty() && (s.gripper.enabled || !csv))
      throw InputError("command line", "--out", s.gripper.enabled ? "a gripper run writes its trace to --dir only"
                                                : "an episode's trace is CSV (the run folder's columns): expected a *.csv file, got '" + f.out + "'");
    if (!f.summary_json.empty() && s.gripper.enabled)
      throw InputError("command line", "--summary-json", "a gripper run writes its summary to --dir only");
    if (s.gripper.enabled) {
      const GraspResult g = run_grasp(s);
      std::cout << grasp_summary_text(s, g);
      if (!dir.empty()) {
        write_grasp_folder(dir, s, g);
        std::cout << "run folder       " << dir << "\n";
      }
      if (draw) print_rendered(render_grasp(s, g, ro));
      return g.cut_off ? kExitCutOff : g.plan_status == PlanStatus::unreachable ? kExitUnreachable : kExitOk;
    }
    const EpisodeResult r = run_episode(s);
    std::cout << episode_summary_text(s, r);
    if (!f.out.empty()) write_file_atomic(f.out, episode_csv(r));
    if (!f.summary_json.empty()) write_file_atomic(f.summary_json, episode_summary_json(s, r));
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
  bool quiet = false;
  const char* name() const override { return "render"; }
  const char* help() const override { return sim_command("render").help; }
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
    app.add_flag("--quiet", quiet, "no progress on stderr");
  }
  int run() override {
    set_quiet(quiet);
    const RecordedEpisode e = read_run_folder(run_dir);
    RenderOptions ro = render_options(e.scenario);  // the scenario's render section, then the flags
    ro.mp4 = outputs.mp4, ro.gif = outputs.gif, ro.frames_dir = outputs.frames_dir, ro.still = outputs.still;
    if (width) ro.width = *width;
    if (height) ro.height = *height;
    if (fps) ro.fps = *fps;
    if (frames_per_step) ro.frames_per_step = *frames_per_step;
    if (ro.mp4.empty() && ro.gif.empty() && ro.frames_dir.empty() && ro.still.empty())
    {
      ::mkdir("renders", 0777);  // the default's folder, made if missing (an existing one is used as it is)
      ro.mp4 = "renders/" + file_name_of(e.scenario.goal.name) + ".mp4";
    }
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
  const char* help() const override { return sim_command("replay").help; }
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
    if (!model.empty()) s.plant.model = s.plant.model_path = model;
    if (gravity) s.plant.gravity = *gravity;
    IoPaths()
        .input(trace, "the trace")
        .input(scenario, "--scenario")
        .input(s.plant.model_path, "the MJCF model")
        .output_file(out, "--out")
        .check();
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
  std::string shard, seed, plot_script, world = "mujoco";
  std::vector<std::string> merge;
  bool no_plot = false, grasp_test = false;
  const char* name() const override { return "sweep"; }
  const char* help() const override { return sim_command("sweep").help; }
  void add_flags(CLI::App& app) override {
    sw.models_dir.clear();  // default_models_dir() when not given
    app.add_option("--models", sw.models_dir,
                   "folder holding pinch.yaml and wrap.yaml (default: ./models, else the installed ones)");
    app.add_option("--out", sw.out_dir, "output folder (CSV, Markdown, PNG)");
    app.add_option("--world", world, "where the trials execute: mujoco (the closed loop, default) or quasi_static "
                                     "(Eq. 1, as knuckle plan)");
    app.add_option("--jobs", sw.jobs, "threads (default: the machine's cores); results do not depend on it")
        ->check(CLI::Range(1, kMaxJobs));
    app.add_option("--shard", shard, "run only slice i of N (i/N, 0-based), for array jobs; then --merge");
    app.add_option("--merge", merge, "join these shard folders into the folder --out and aggregate")->expected(1, -1);
    app.add_option("--seed", seed, "base seed; each trial's seed derives from it and the trial's number");
    app.add_option("--table1-trials", sw.table1_trials, "trials per grasp for Table I")->check(CLI::Range(1, 1000));
    app.add_option("--fig7-trials", sw.fig7_trials, "trials per point of Fig. 7")->check(CLI::Range(1, 1000));
    app.add_option("--fig8-trials", sw.fig8_trials, "trials per point of Fig. 8")->check(CLI::Range(1, 1000));
    app.add_option("--noise-trials", sw.noise_trials,
                   "trials per noise row (both grasps, per action and per episode, sigma 0.05/0.10/0.20, gravity on "
                   "and off; 0: none)")->check(CLI::Range(0, 1000));
    app.add_option("--plot-script", plot_script, "matplotlib script that draws the PNGs (default: tools/plot_sweep.py of this build)");
    app.add_flag("--no-plot", no_plot, "skip the PNG plots");
    app.add_flag("--quiet", sw.quiet, "no progress on stderr");
    app.add_option("--only", sw.only, "run only these parts (any list): table1 fig4 fig5 fig6 fig7 fig8 noise variants sensing; "
                   "trials keep the whole sweep's numbers and seeds")
        ->check(CLI::IsMember(kSweepParts))->delimiter(',')->expected(1, -1);
    app.add_flag("--grasp-test", grasp_test, "the gripper's hold rate over sigma and object size, with a plot, and "
                                             "the limits where held turns to dropped");
    app.add_option("--grasp-sigma-trials", sw.grasp_sigma_trials, "--grasp-test: seeds per sigma row (0: none)")
        ->check(CLI::Range(0, 1000));
    app.add_option("--grasp-size-trials", sw.grasp_size_trials, "--grasp-test: seeds per size and offset row (0: none)")
        ->check(CLI::Range(0, 1000));
    app.add_flag("!--no-grasp-limits", sw.grasp_limits, "--grasp-test: without the limits' ladders");
  }
  int run() override {
    set_quiet(sw.quiet);
    if (sw.models_dir.empty()) sw.models_dir = default_models_dir();
    if (!shard.empty()) {
      int i = -1, n = -1;
      if (!parse_shard(shard, i, n)) throw ScenarioError("command line", "--shard", "expected i/N with 0 <= i < N, got '" + shard + "'");
      sw.shard = i;
      sw.shards = n;
    }
    if (!seed.empty()) sw.seed = parse_seed(seed, "--seed");
    if (world != "mujoco" && world != "quasi_static")
      throw InputError("command line", "--world", "expected mujoco or quasi_static, got '" + world + "'");
    sw.world = world == "mujoco" ? SweepWorld::mujoco : SweepWorld::quasi_static;
    if (grasp_test && sw.world != SweepWorld::mujoco)
      throw InputError("command line", "--world", "the grasp test runs the gripper in MuJoCo only");
    if (!no_plot && sw.shards == 1) {
      const PlotScript p = find_plot_script(plot_script, "plot_sweep.py");
      sw.plot_script = p.script, sw.python = p.python;
    }
    if (!merge.empty() && !shard.empty())
      throw InputError("command line", "--shard", "--merge joins shards into one folder; it takes no --shard");
    if (grasp_test && !sw.only.empty())
      throw InputError("command line", "--only", "the grasp test is one part of its own; it takes no --only");
    if (grasp_test && !merge.empty())
      throw InputError("command line", "--merge", "the grasp test runs in one process; it takes no --merge");
    // None of the outputs is an input: the scenarios, the shards being merged, the plot script.
    IoPaths io;
    io.input(sw.models_dir, "the models folder (--models)");
    for (const char* g : {"pinch", "wrap", "gripper_pinch", "gripper_wrap"}) {
      const std::string f = sw.models_dir + "/" + g + ".yaml";
      io.input(f, "--models's " + std::string(g) + ".yaml");
      if ((grasp_test || g[0] != 'g') && ::access(f.c_str(), R_OK) == 0)  // the model each scenario names
        io.input(load_scenario(f).plant.model_path, "the MJCF model of " + f);
    }
    for (const std::string& d : merge) io.input(d, "a shard folder (--merge)").input(d + "/trials.csv", "a shard's trials.csv");
    io.input(sw.plot_script, "the plot script").output_folder(sw.out_dir, "--out").check();
    if (grasp_test) {
      run_grasp_test(sw);
      std::cout << "Hold rate (" << sw.out_dir << "/grasp_test.md)\n" << std::ifstream(sw.out_dir + "/grasp_test.md").rdbuf();
    } else if (!merge.empty()) {
      merge_sweep(merge, sw);
      std::cout << "merged " << merge.size() << " shard folder" << (merge.size() == 1 ? "" : "s") << " into the folder "
                << sw.out_dir << "/\n";
    } else {
      run_sweep(sw);
    }
    if (sw.shards > 1) {
      std::cout << "shard " << sw.shard << "/" << sw.shards << " written to " << sw.out_dir
                << "; join the shards with: knuckle sweep --merge DIR... --out OUT\n";
      return kExitOk;
    }
    if (!grasp_test) {
      if (sw.runs("table1"))
        std::cout << "Table I (" << sw.out_dir << "/table1.md)\n" << std::ifstream(sw.out_dir + "/table1.md").rdbuf();
      if (sw.runs("fig7") || sw.runs("fig8"))
        std::cout << "Figures 7 and 8: " << sw.out_dir << "/fig7.md, " << sw.out_dir << "/fig8.md\n";
      if (sw.noise_trials > 0 && sw.runs("noise"))
        std::cout << "Noise rows against their exact references (" << sw.out_dir << "/noise.md)\n"
                  << std::ifstream(sw.out_dir + "/noise.md").rdbuf();
    }
    if (!sw.plot_script.empty()) std::cout << "Plots: " << sw.out_dir << "/*.png\n";
    return kExitOk;
  }
};

struct BenchCommand : Command {
  BenchOptions o;
  const char* name() const override { return "bench"; }
  const char* help() const override { return sim_command("bench").help; }
  void add_flags(CLI::App& app) override {
    app.add_option("--models", o.models_dir,
                   "folder holding pinch.yaml and wrap.yaml (default: ./models, else the installed ones)");
    app.add_option("--seeds", o.seeds, "seeds per configuration")->check(CLI::Range(1, 1000));
    app.add_option("--json", o.json_path, "also write the figures as JSON");
    app.add_flag("--ablation", o.ablation, "add the paper-faithful and other-rollout variants");
    app.add_option("--only", o.only, "run only these blocks (comma-separated): start_up, optimum, mcts, per_action, "
                   "per_episode, sensor_noise, plant, episodes, gravity_off, gravity_on, render, vector")
        ->delimiter(',');
    app.add_option("--per-action-seeds", o.per_action_seeds, "seeds per row of the per-action block at sigma 0.05 and 0.10")
        ->check(CLI::Range(1, 10000));
    app.add_option("--aim-inside-sd", o.aim_inside_sd,
                   "the sensor_noise block: judge the goal on the estimate of the angles, this many deviations inside "
                   "(belief.aim_inside_sd; default: on the reading)")
        ->check(CLI::Range(0.0, 5.0));
    app.add_flag("--quiet", quiet, "no progress on stderr");
  }
  int run() override {
    set_quiet(quiet);
    if (o.models_dir.empty()) o.models_dir = default_models_dir();
    IoPaths io;
    for (const char* g : {"pinch", "wrap"}) {
      const std::string f = o.models_dir + "/" + g + ".yaml";
      io.input(f, "--models's " + std::string(g) + ".yaml").input(load_scenario(f).plant.model_path, "the MJCF model of " + f);
    }
    io.output_file(o.json_path, "--json").check();
    return run_bench(o);
  }
  bool quiet = false;
};

}  // namespace

std::vector<std::unique_ptr<Command>> sim_commands() {
  std::vector<std::unique_ptr<Command>> v;
  v.push_back(std::make_unique<EpisodeCommand>());
  v.push_back(std::make_unique<RenderCommand>());
  v.push_back(std::make_unique<ReplayCommand>());
  v.push_back(std::make_unique<SweepCommand>());
  v.push_back(std::make_unique<BenchCommand>());
  v.push_back(calibrate_command());
  v.push_back(design_command());
  return v;
}

}  // namespace knuckle::cli
