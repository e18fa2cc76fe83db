// `knuckle bench`: the planner's figures (reach rate, both costs against the exact optimum,
// planning time, iterations per second). The only place speed is measured.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace knuckle {

struct BenchOptions {
  std::string models_dir;  // "": the CLI's default (./models, else the installed ones)
  int seeds = 10;
  // The per-action block against the lattice MDP: at σ = 0.10 one run's cost has a spread of about
  // 100 N·mm, so 10 seeds cannot tell 5 % apart; σ = 0.20's runs and the paper's variant take --seeds.
  int per_action_seeds = 100;
  std::string json_path;
  bool ablation = false;
  // The blocks to run (kBenchBlocks); empty: all. A block that needs another's figures runs it too.
  std::vector<std::string> only;
  // belief.aim_inside_sd for the sensor-noise block's rows (unset: the goal judged on the reading).
  std::optional<double> aim_inside_sd;
};

// The blocks, in the order they print.
inline const std::vector<std::string> kBenchBlocks = {"start_up", "optimum", "mcts", "per_action", "per_episode",
                                                      "sensor_noise", "plant", "episodes", "gravity_off", "gravity_on",
                                                      "render", "vector", "scaling"};

int run_bench(const BenchOptions& o);

}  // namespace knuckle
