// knuckle: plan, compare with the exact optimum, benchmark.
//
// Exit status: 0 the goal was reached (or the command succeeded), 1 a run-time failure (e.g. an
// unwritable output), 2 bad input (scenario file, flags), 3 the goal is unreachable (the summary
// says why), 4 the plan was cut off (step cap or the overall cut-off).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include <cerrno>
#include <cstdlib>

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

}  // namespace

int main(int argc, char** argv) {
  install_interrupt_cleanup();  // Ctrl-C / SIGTERM remove the temporaries, exit 130 / 143
  CLI::App app{"knuckle: energy-optimal control of a variable-stiffness tendon-driven finger"};
  app.footer("Exit status: 0 reached, 1 run-time failure, 2 bad input, 3 goal unreachable, 4 cut off.");
  app.require_subcommand(1);

  CommonFlags plan_flags, opt_flags;
  CLI::App* plan = app.add_subcommand("plan", "plan a trajectory with MCTS (receding horizon)");
  plan_flags.add(plan, true);
  CLI::App* opt = app.add_subcommand("optimal", "the exact lattice optimum (Dijkstra, positive_work)");
  opt_flags.add(opt, false);

  CommonFlags ep_flags;
  std::string ep_dir;
  bool ep_adapt = false;
  std::string ep_noise;
  CLI::App* ep = app.add_subcommand("episode", "closed loop: plan on Eq. 1, execute in MuJoCo, observe, replan");
  ep_flags.add(ep, true);
  ep->add_option("--dir", ep_dir, "run folder for trace.csv, summary.json, scenario.yaml");
  ep->add_flag("--adapt-stiffness", ep_adapt, "estimate each knuckle's stiffness from what was observed");
  ep->add_option("--plant-noise", ep_noise, "per_action | per_episode");
  RenderOptions ep_render;
  ep->add_option("--video", ep_render.mp4, "also render the episode to this MP4");
  ep->add_option("--still", ep_render.still, "and its final pose to this PNG");

  std::string render_dir;
  RenderOptions ro;
  CLI::App* rend = app.add_subcommand("render", "draw a recorded episode (no re-simulation), headless");
  rend->add_option("run_dir", render_dir, "run folder written by 'knuckle episode --dir'")->required();
  rend->add_option("--out", ro.mp4, "H.264 MP4 (default renders/<goal>.mp4 unless --gif/--frames/--still)");
  rend->add_option("--gif", ro.gif, "animated GIF");
  rend->add_option("--frames", ro.frames_dir, "PNG stills, one per frame, into this folder (needs no ffmpeg)");
  rend->add_option("--still", ro.still, "PNG of the final pose");
  std::optional<int> r_width, r_height, r_fps_steps;
  std::optional<double> r_fps;
  rend->add_option("--width", r_width, "pixels (default: the scenario's render.width)")->check(CLI::Range(16, 8192));
  rend->add_option("--height", r_height, "pixels (default: render.height)")->check(CLI::Range(16, 8192));
  rend->add_option("--fps", r_fps, "frames per second (default: render.fps)")->check(CLI::Range(1.0, 240.0));
  rend->add_option("--frames-per-step", r_fps_steps, "frames per executed step")->check(CLI::Range(1, 100));

  std::string replay_trace, replay_scenario, replay_out, replay_model;
  std::optional<bool> replay_gravity;
  CLI::App* rep = app.add_subcommand("replay", "execute a planned trace open loop in MuJoCo beside Eq. 1");
  rep->add_option("trace", replay_trace, "trace CSV written by 'knuckle plan --out'")->required();
  rep->add_option("--scenario", replay_scenario, "scenario the trace was planned for")->required();
  rep->add_option("--model", replay_model, "MJCF model instead of the scenario's (e.g. models/finger_spatial.xml)");
  rep->add_option("--gravity", replay_gravity, "override the scenario's plant.gravity (true/false)");
  rep->add_option("--out", replay_out, "write the comparison as CSV");

  SweepOptions sw;
  std::string shard_text, plot_script;
  std::vector<std::string> merge_dirs;
  bool no_plot = false;
  CLI::App* sweep = app.add_subcommand("sweep", "the paper's Table I and Figs. 6-8 on the closed loop, with plots");
  sweep->add_option("--models", sw.models_dir, "folder holding pinch.yaml and wrap.yaml");
  sweep->add_option("--out", sw.out_dir, "output folder (CSV, Markdown, PNG)");
  sweep->add_option("--jobs", sw.jobs, "threads (default: the machine's cores); results do not depend on it")
      ->check(CLI::Range(1, kMaxJobs));
  sweep->add_option("--shard", shard_text, "run only slice i of N (i/N, 0-based), for array jobs; then --merge");
  sweep->add_option("--merge", merge_dirs, "join these shard folders into --out and aggregate")->expected(1, -1);
  std::string sweep_seed;
  sweep->add_option("--seed", sweep_seed, "base seed; each trial's seed derives from it and the trial's number");
  sweep->add_option("--table1-trials", sw.table1_trials, "trials per grasp for Table I")->check(CLI::Range(1, 1000));
  sweep->add_option("--fig7-trials", sw.fig7_trials, "trials per point of Fig. 7")->check(CLI::Range(1, 1000));
  sweep->add_option("--fig8-trials", sw.fig8_trials, "trials per point of Fig. 8")->check(CLI::Range(1, 1000));
  sweep->add_option("--plot-script", plot_script, "matplotlib script that draws the PNGs (default: tools/plot_sweep.py of this build)");
  sweep->add_flag("--no-plot", no_plot, "skip the PNG plots");
  sweep->add_flag("--quiet", sw.quiet, "no progress on stderr");
  bool grasp_test = false;
  sweep->add_flag("--grasp-test", grasp_test, "the gripper's hold rate over sigma and object size, with a plot");

  BenchOptions bench_opts;
  CLI::App* bench = app.add_subcommand("bench", "planner benchmark: reach rate, cost vs optimum, time");
  bench->add_option("--models", bench_opts.models_dir, "folder holding pinch.yaml and wrap.yaml");
  bench->add_option("--seeds", bench_opts.seeds, "seeds per configuration")->check(CLI::Range(1, 1000));
  bench->add_option("--json", bench_opts.json_path, "also write the figures as JSON");
  bench->add_flag("--ablation", bench_opts.ablation, "add the paper-faithful and other-rollout variants");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "knuckle: " << e.what() << "\n" << "run 'knuckle --help' for usage\n";
    return 2;
  }

  try {
    if (*plan) {
      const Scenario s = plan_flags.load();
      return report(s, plan_mcts(s), plan_flags);
    }
    if (*opt) {
      const Scenario s = opt_flags.load();
      return report(s, plan_optimal(s), opt_flags);
    }
    if (*ep) {
      Scenario s = ep_flags.load();
      if (ep_adapt) s.planner.adapt_stiffness = true;
      if (!ep_noise.empty()) {
        if (ep_noise == "per_action") s.plant.noise = PlantNoise::per_action;
        else if (ep_noise == "per_episode") s.plant.noise = PlantNoise::per_episode;
        else throw ScenarioError("command line", "--plant-noise", "expected 'per_action' or 'per_episode', got '" + ep_noise + "'");
      }
      {  // the scenario's render section, with the outputs from the flags
        RenderOptions from = render_options(s);
        from.mp4 = ep_render.mp4, from.still = ep_render.still;
        ep_render = from;
      }
      auto print_rendered = [&](const RenderStats& st) {
        if (!ep_render.mp4.empty()) std::cout << "video            " << ep_render.mp4 << " (" << st.frames << " frames)\n";
        if (!ep_render.still.empty()) std::cout << "still            " << ep_render.still << "\n";
      };
      const bool draw = !ep_render.mp4.empty() || !ep_render.still.empty();
      if (!ep_render.mp4.empty()) check_output_file(ep_render.mp4);  // fail before simulating
      if (!ep_render.still.empty()) check_output_file(ep_render.still);
      if (!ep_dir.empty()) check_output_folder(ep_dir);
      if (s.gripper.enabled) {
        const GraspResult g = run_grasp(s);
        std::cout << grasp_summary_text(s, g);
        if (!ep_dir.empty()) {
          write_grasp_folder(ep_dir, s, g);
          std::cout << "run folder       " << ep_dir << "\n";
        }
        if (draw) print_rendered(render_grasp(s, g, ep_render));
        return g.plan_status == PlanStatus::unreachable ? kExitUnreachable : kExitOk;
      }
      const EpisodeResult r = run_episode(s);
      std::cout << episode_summary_text(s, r);
      if (!ep_dir.empty()) {
        write_run_folder(ep_dir, s, r);
        std::cout << "run folder       " << ep_dir << "\n";
      }
      if (draw) print_rendered(render_episode(record(s, r), ep_render));
      return exit_code(r.status);
    }
    if (*rend) {
      const RecordedEpisode e = read_run_folder(render_dir);
      {  // the scenario's render section, then the flags
        RenderOptions from = render_options(e.scenario);
        from.mp4 = ro.mp4, from.gif = ro.gif, from.frames_dir = ro.frames_dir, from.still = ro.still;
        ro = from;
        if (r_width) ro.width = *r_width;
        if (r_height) ro.height = *r_height;
        if (r_fps) ro.fps = *r_fps;
        if (r_fps_steps) ro.frames_per_step = *r_fps_steps;
      }
      if (ro.mp4.empty() && ro.gif.empty() && ro.frames_dir.empty() && ro.still.empty())
        ro.mp4 = "renders/" + (e.scenario.goal.name.empty() ? std::string("episode") : e.scenario.goal.name) + ".mp4";
      const RenderStats st = render_episode(e, ro);
      std::cout << "rendered " << st.frames << " frames at " << ro.width << "x" << ro.height << " in " << st.render_s
                << " s (" << st.frames / st.render_s << " frames/s)\n";
      for (const std::string* p : {&ro.mp4, &ro.gif, &ro.still, &ro.frames_dir})
        if (!p->empty()) std::cout << "wrote " << *p << "\n";
      return 0;
    }
    if (*rep) {
      if (!replay_out.empty()) check_output_file(replay_out);
      Scenario s = load_scenario(replay_scenario);
      if (!replay_model.empty()) s.plant.model_path = replay_model;
      if (replay_gravity) s.plant.gravity = *replay_gravity;
      const std::vector<ControlRow> controls = read_trace_controls(replay_trace, s);
      Plant plant(s);
      const ReplayResult r = replay(plant, controls);
      std::cout << replay_table(r);
      if (!replay_out.empty()) write_file_atomic(replay_out, replay_csv(r));
      return 0;
    }
    if (*sweep) {
      if (!shard_text.empty()) {
        int i = -1, n = -1;
        char tail = 0;
        if (std::sscanf(shard_text.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
          throw ScenarioError("command line", "--shard", "expected i/N with 0 <= i < N, got '" + shard_text + "'");
        sw.shard = i;
        sw.shards = n;
      }
      if (!sweep_seed.empty()) sw.seed = parse_seed(sweep_seed, "--seed");
      if (!no_plot && sw.shards == 1) {
        sw.plot_script = plot_script.empty() ? default_plot_script() : plot_script;
        if (sw.plot_script.empty())
          throw InputError("command line", "--plot-script",
                           "cannot find tools/plot_sweep.py beside this executable; give its path, or --no-plot");
        // Debian's interpreter, where python3-matplotlib installs (a python3 earlier on PATH, e.g.
        // a pyenv one, does not see it).
        sw.python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : find_program("python3");
        if (sw.python.empty()) throw InputError("command line", "--plot-script", "no python3 to run it; install python3-matplotlib, or --no-plot");
      }
      if (grasp_test) {
        run_grasp_test(sw);
        std::cout << "Hold rate (" << sw.out_dir << "/grasp_test.md)\n" << std::ifstream(sw.out_dir + "/grasp_test.md").rdbuf();
      } else if (!merge_dirs.empty()) {
        merge_sweep(merge_dirs, sw);
      } else {
        run_sweep(sw);
      }
      if (sw.shards > 1) {
        std::cout << "shard " << sw.shard << "/" << sw.shards << " written to " << sw.out_dir
                  << "; join the shards with: knuckle sweep --merge DIR... --out OUT\n";
        return 0;
      }
      if (!grasp_test) {
        std::cout << "Table I (" << sw.out_dir << "/table1.md)\n" << std::ifstream(sw.out_dir + "/table1.md").rdbuf();
        std::cout << "Figures 7 and 8: " << sw.out_dir << "/fig7.md, " << sw.out_dir << "/fig8.md\n";
      }
      if (!sw.plot_script.empty()) std::cout << "Plots: " << sw.out_dir << "/*.png\n";
      return 0;
    }
    if (*bench) return run_bench(bench_opts);
  } catch (const InputError& e) {
    std::cerr << "knuckle: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "knuckle: out of memory\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "knuckle: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}
