// `knuckle design STUDY.yaml --out DIR` (docs/design.md): a design study over finger descriptions,
// every design judged by exact references on Eq. 1; designs.csv and report.md in DIR, the report on
// stdout, progress on stderr.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli.h"
#include "knuckle/experiments/design_study.h"
#include "knuckle/experiments/sweep.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"

namespace knuckle::cli {
namespace {

struct DesignCommand : Command {
  std::string study, out = "out/design", shard, plot_script;
  bool no_plot = false;
  DesignOptions o;

  const char* name() const override { return "design"; }
  const char* help() const override { return sim_command("design").help; }
  void add_flags(CLI::App& app) override {
    app.add_option("study", study, "the study: base scenario, design variables, goals, search, robustness (docs/design.md)")
        ->required();
    app.add_option("--out", out, "folder for designs.csv, report.md, study.yaml, base.yaml (default out/design)");
    app.add_option("--jobs", o.jobs, "threads (default: the machine's cores); results do not depend on it")
        ->check(CLI::Range(0, kMaxJobs));
    app.add_flag("--quiet", o.quiet, "no progress on stderr");
    app.add_flag("--no-plot", no_plot, "no plots (tools/plot_design.py) and no still of the best and the base finger");
    app.add_option("--plot-script", plot_script, "the plot script (default: tools/plot_design.py beside this executable)");
    app.add_option("--shard", shard, "evaluate only slice i of N (i/N, 0-based; designs with index % N == i), for array jobs; then --merge");
    app.add_option("--merge", o.merge, "join these shard folders of the study into the folder --out (nothing evaluated again)")
        ->expected(1, -1);
  }
  int run() override {
    const DesignStudy st = load_design_study(study);
    o.out_dir = out;
    if (!shard.empty()) {
      int i = 0, n = 0;
      if (!parse_shard(shard, i, n)) throw InputError("command line", "--shard", "expected i/N with 0 <= i < N, got '" + shard + "'");
      if (!o.merge.empty()) throw InputError("command line", "--shard", "--merge joins shards into one folder; it takes no --shard");
      o.shard = i, o.shards = n;
    }
    if (!no_plot && o.shards == 1) {
      const PlotScript p = find_plot_script(plot_script, "plot_design.py");
      o.plot_script = p.script, o.python = p.python, o.still = true;
    }
    IoPaths io;
    io.input(study, "the study").input(st.base_path, "the study's base scenario").output_folder(out, "--out");
    for (const std::string& d : o.merge) io.input(d, "a shard folder (--merge)");
    if (!o.plot_script.empty()) io.input(o.plot_script, "the plot script");
    io.check();
    const auto t0 = std::chrono::steady_clock::now();
    const DesignStudyResult r = run_design_study(st, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o.quiet) {
      char rate[96] = "";
      if (r.evaluated > 0) std::snprintf(rate, sizeof rate, " (%.2f designs a second, %zu goals each)", r.evaluated / s, st.goals.size());
      std::cerr << "design: " << r.designs.size() << " designs in " << std::lround(s) << " s: " << r.evaluated << " evaluated now" << rate
                << ", " << r.resumed << (o.merge.empty() ? " taken from the journal" : " from the shard folders") << "\n";
    }
    std::cout << design_report_md(st, r) << "\nwrote " << out << "/: designs.csv, report.md, study.yaml, base.yaml, figures.journal\n";
    if (o.shards > 1)
      std::cout << "shard " << shard << " written; join the shards with: knuckle design " << study << " --merge DIR... --out OUT\n";
    return kExitOk;
  }
};

}  // namespace

std::unique_ptr<Command> design_command() { return std::make_unique<DesignCommand>(); }

}  // namespace knuckle::cli
