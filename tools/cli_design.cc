// `knuckle design STUDY.yaml --out DIR` (docs/design.md): a design study over finger descriptions,
// every design judged by exact references on Eq. 1; designs.csv and report.md in DIR, the report on
// stdout, progress on stderr.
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
  std::string study, out = "out/design";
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
  }
  int run() override {
    const DesignStudy st = load_design_study(study);
    o.out_dir = out;
    IoPaths io;
    io.input(study, "the study").input(st.base_path, "the study's base scenario").output_folder(out, "--out").check();
    const DesignStudyResult r = run_design_study(st, o);
    std::cout << design_report_md(st, r) << "\nwrote " << out << "/: designs.csv, report.md, study.yaml, base.yaml\n";
    return kExitOk;
  }
};

}  // namespace

std::unique_ptr<Command> design_command() { return std::make_unique<DesignCommand>(); }

}  // namespace knuckle::cli
