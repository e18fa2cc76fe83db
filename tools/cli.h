// The command line's shared parts: the flags every planning command takes, the Command interface,
// and the two halves of the command set (docs/DESIGN.md §4, "Fast start"):
//   core_commands()  plan, optimal: Eq. 1 only, in the `knuckle` front, which loads no MuJoCo;
//   sim_commands()   episode, render, replay, sweep, bench, calibrate, design: in `knuckle-sim`, which the front
//                    executes in its place (same arguments, same exit status).
#pragma once

#include <CLI/CLI.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "knuckle/io/files.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle::cli {

Joints parse_triple(const std::string& text, const std::string& flag);
// A seed as the scenario file takes it: a whole number in [0, kMaxSeed] ("-1" must not wrap around).
uint64_t parse_seed(const std::string& text, const std::string& flag);
// --set KEY=VALUE, as a scenario Setting (scenario.h).
Setting parse_setting(const std::string& text);

struct CommonFlags {
  std::string scenario;
  std::string out;
  std::string summary_json;
  std::string seed;
  std::optional<double> sigma;
  std::string neutral;
  std::optional<int> iters;
  std::string cost;
  std::vector<std::string> settings;  // --set section.key=value
  std::string plant_noise;            // --plant-noise per_action | per_episode

  void add(CLI::App* app, bool planner_flags);
  // The outputs are checked before any work, so a bad path costs nothing. `more` adds a command's
  // own inputs and outputs to the check that none of the outputs is an input or another output.
  Scenario load(IoPaths more = {}) const;
};

int exit_code(PlanStatus st);
// Prints a plan's summary and writes the outputs the flags ask for; returns the exit status.
int report(const Scenario& s, const PlanResult& r, const CommonFlags& f);

// A subcommand: its flags and what it runs. main() registers every one of them, parses, runs the
// chosen one and maps errors to exit codes in one place.
struct Command {
  virtual ~Command() = default;
  virtual const char* name() const = 0;
  virtual const char* help() const = 0;
  virtual void add_flags(CLI::App& app) = 0;
  virtual int run() = 0;
};

// The commands that need MuJoCo or OSMesa, by name and help text (the front lists them in --help
// and hands them to knuckle-sim).
struct CommandInfo {
  const char* name;
  const char* help;
};
extern const std::vector<CommandInfo> kSimCommands;
const CommandInfo& sim_command(const char* name);

std::vector<std::unique_ptr<Command>> core_commands();
std::vector<std::unique_ptr<Command>> sim_commands();  // only in knuckle-sim (tools/cli_sim.cc)
std::unique_ptr<Command> calibrate_command();          // one of them (tools/cli_calibrate.cc)
std::unique_ptr<Command> design_command();             // and another (tools/cli_design.cc)

// knuckle-sim's defaults (tools/cli_sim.cc): the folder of the shipped scenarios, and the path of a
// script of tools/ ("plot_sweep.py") as this build or install has it ("" if there is none).
std::string default_models_dir();
std::string default_plot_script(const std::string& name);
// A command's plot script (`given`, else tools/NAME as default_plot_script finds it) and Debian's
// python3 to run it (python3-matplotlib installs there; a python3 earlier on PATH may not see it).
// Throws InputError naming --plot-script when either is missing.
struct PlotScript {
  std::string script, python;
};
PlotScript find_plot_script(const std::string& given, const std::string& name);
// --shard's "i/N" (0 <= i < N); false if the text is not that.
bool parse_shard(const std::string& text, int& i, int& n);

}  // namespace knuckle::cli
