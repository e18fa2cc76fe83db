// `knuckle bench`: the planner's figures (reach rate, both costs against the exact optimum,
// planning time, iterations per second). The only place speed is measured.
#pragma once

#include <string>

namespace knuckle {

struct BenchOptions {
  std::string models_dir;  // "": the CLI's default (./models, else the installed ones)
  int seeds = 10;
  std::string json_path;
  bool ablation = false;
};

int run_bench(const BenchOptions& o);

}  // namespace knuckle
