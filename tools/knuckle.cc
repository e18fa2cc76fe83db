// knuckle: the command line (tools/cli.h). Built twice from this file:
//   knuckle      the front (KNUCKLE_FRONT): plan and optimal run here, with no MuJoCo or OSMesa
//                loaded, so a script that plans a thousand times does not pay for them; every
//                other command (and --version, which names MuJoCo's version) is handed to
//                knuckle-sim by exec, with the same arguments;
//   knuckle-sim  every command.
// main() parses, runs the chosen command, and maps errors to the exit codes of errors.h in one place.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>

#include <unistd.h>

#include "cli.h"
#include "knuckle/io/child_process.h"
#include "knuckle/io/cleanup.h"
#include "knuckle/io/errors.h"
#ifndef KNUCKLE_FRONT
#include "knuckle/sim/plant.h"  // mujoco_version()
#endif

using namespace knuckle;
using namespace knuckle::cli;

namespace {

#ifdef KNUCKLE_FRONT
// Replaces this process by knuckle-sim, beside this executable (in a build folder and in an
// install's bin/), with the same arguments. Returns only if that fails.
int run_sim(char** argv) {
  const std::string exe = executable_folder();
  const std::string sim = exe + "/knuckle-sim";
  if (!exe.empty()) ::execv(sim.c_str(), argv);
  std::cerr << "knuckle: cannot start " << sim << ", which runs the commands that simulate or render: "
            << std::strerror(errno) << "\n";
  return kExitFailure;
}

// Whether these arguments are for knuckle-sim: their first word (not a flag) names one of its
// commands, or --version asks for the versions (MuJoCo's is knuckle-sim's).
bool for_sim(int argc, char** argv) {
  bool command_seen = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") break;
    if (a == "--version") return true;  // wherever it stands, as knuckle-sim takes it
    if (a.empty() || a[0] == '-' || command_seen) continue;
    command_seen = true;
    for (const CommandInfo& c : kSimCommands)
      if (a == c.name) return true;
  }
  return false;
}

// A command knuckle-sim runs: listed in --help here, handed over when chosen.
struct SimCommand : Command {
  explicit SimCommand(const CommandInfo& info, char** argv) : info_(info), argv_(argv) {}
  const char* name() const override { return info_.name; }
  const char* help() const override { return info_.help; }
  void add_flags(CLI::App& app) override { app.allow_extras()->prefix_command(); }
  int run() override { return run_sim(argv_); }
  const CommandInfo& info_;
  char** argv_;
};
#endif

// Reports an error and returns its exit code (unless an interrupt is being handled: then it is
// the interrupt's exit, and the error is only what the interrupt caused).
int fail(int code, const std::string& message) {
  exit_status(code);
  std::cerr << "knuckle: " << message << "\n";
  return code;
}

// What a command printed must have reached standard output: a write that failed there (a full
// disk, a file-size limit) is a run-time failure, as for any output file.
int printed(int code) {
  std::cout.flush();
  const bool ok = std::cout && std::fflush(stdout) == 0 && !std::ferror(stdout);
  if (!ok) return fail(kExitFailure, std::string("standard output: write failed (") + std::strerror(errno) + ")");
  return exit_status(code);
}

// Every command, in the order --help lists them.
std::vector<std::unique_ptr<Command>> all_commands([[maybe_unused]] char** argv) {
  std::vector<std::unique_ptr<Command>> v = core_commands();
#ifdef KNUCKLE_FRONT
  for (const CommandInfo& c : kSimCommands) v.push_back(std::make_unique<SimCommand>(c, argv));
#else
  for (auto& c : sim_commands()) v.push_back(std::move(c));
#endif
  return v;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef KNUCKLE_FRONT
  // Before anything else (the interrupt handling below blocks signals, and exec keeps the mask).
  if (for_sim(argc, argv)) return run_sim(argv);
#endif
  install_interrupt_cleanup();  // Ctrl-C / SIGTERM remove the temporaries, exit 130 / 143
  CLI::App app{"knuckle: energy-optimal control of a variable-stiffness tendon-driven finger"};
  app.footer("Exit status: 0 reached, 1 run-time failure, 2 bad input, 3 goal unreachable, 4 cut off, "
             "130/143 interrupted.");
  app.name("knuckle");  // also when run as knuckle-sim
#ifndef KNUCKLE_FRONT
  app.set_version_flag("--version", std::string("knuckle ") + KNUCKLE_VERSION + " (MuJoCo " + mujoco_version() + ")");
#else
  bool version = false;  // handled by knuckle-sim (for_sim); listed here for --help
  app.add_flag("--version", version, "Display program version information and exit");
#endif
  app.require_subcommand(1);
  const std::vector<std::unique_ptr<Command>> commands = all_commands(argv);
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
  // An option given an empty value ("--out ''") would read as not given at all: refused.
  for (const auto& [sub, cmd] : registered) {
    if (!*sub) continue;
    for (const CLI::Option* opt : sub->get_options())
      for (const std::string& v : opt->results())
        if (v.empty() && opt->get_expected_min() > 0) {
          std::cerr << "knuckle: command line: " << opt->get_name() << ": an empty value; expected a value ("
                    << opt->get_description() << ")\n";
          return kExitBadInput;
        }
  }
  try {
    for (const auto& [sub, cmd] : registered)
      if (*sub) return printed(cmd->run());
  } catch (const InputError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitFailure, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitFailure, e.what());
  }
  return exit_status(kExitOk);
}
