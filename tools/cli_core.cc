// The command line's shared parts and the commands that need no MuJoCo (tools/cli.h).
#include "cli.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/records/trace.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle::cli {

Joints parse_triple(const std::string& text, const std::string& flag) {
  // One number per knuckle (the scenario's validation checks the count against finger.knuckles).
  const std::string expected = "expected one number per knuckle like 50,0,0, got '" + text + "'";
  std::stringstream ss(text);
  std::string part;
  Joints v(kMaxKnuckles);
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n >= kMaxKnuckles) throw ScenarioError("command line", flag, expected);
    try {
      size_t used = 0;
      v[n] = std::stod(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw ScenarioError("command line", flag, expected);
    }
    ++n;
  }
  if (n == 0 || (!text.empty() && text.back() == ',')) throw ScenarioError("command line", flag, expected);
  v.conservativeResize(n);
  return v;
}

uint64_t parse_seed(const std::string& text, const std::string& flag) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = text.empty() || text[0] == '-' || text[0] == '+' ? 0 : std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || !end || *end != '\0' || errno == ERANGE || v > static_cast<unsigned long long>(kMaxSeed))
    throw ScenarioError("command line", flag,
                        "expected a whole number in [0, " + std::to_string(kMaxSeed) + "], got '" + text + "'");
  return v;
}

Setting parse_setting(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || text.find('.') > eq)
    throw ScenarioError("command line", "--set",
                        "expected section.key=value, like planner.iterations=200 or finger.neutral_deg=[50,0,0], got '" +
                            text + "'");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void CommonFlags::add(CLI::App* app, bool planner_flags) {
  app->add_option("scenario", scenario, "scenario file, e.g. models/pinch.yaml")->required();
  app->add_option("--out", out, "per-step trace: .csv or .json");
  app->add_option("--summary-json", summary_json, "write the summary as JSON here");
  app->add_option("--neutral", neutral, "neutral angles in degrees, e.g. 50,0,0");
  app->add_option("--plant-noise", plant_noise,
                  "the world's stiffness error: per_action (redrawn every step) | per_episode (one bias a run)");
  app->add_option("--set", settings, "any scenario key, section.key=value (YAML), e.g. planner.iterations=200")
      ->allow_extra_args(false);
  app->add_option("--seed", seed, "seed of the planner and of the world's draws");
  app->add_option("--sigma", sigma, "stiffness uncertainty, fraction of ideal K");
  if (planner_flags) {
    app->add_option("--iters", iters, "MCTS iterations per step");
    app->add_option("--cost", cost, "cost the planner minimises: positive_work | eq2");
  }
}

Scenario CommonFlags::load(IoPaths more) const {
  if (!out.empty()) check_output_file(out);
  if (!summary_json.empty()) check_output_file(summary_json);
  std::vector<Setting> set;
  for (const std::string& t : settings) set.push_back(parse_setting(t));
  Scenario s = load_scenario(scenario, set);
  Overrides o;
  if (!seed.empty()) o.seed = parse_seed(seed, "--seed");
  o.sigma = sigma;
  o.iterations = iters;
  if (!neutral.empty()) o.neutral_deg = parse_triple(neutral, "--neutral");
  if (!cost.empty()) o.cost = cost;
  apply_overrides(s, o);
  if (!plant_noise.empty()) {
    if (plant_noise == "per_action") s.plant.noise = PlantNoise::per_action;
    else if (plant_noise == "per_episode") s.plant.noise = PlantNoise::per_episode;
    else throw ScenarioError("command line", "--plant-noise", "expected 'per_action' or 'per_episode', got '" + plant_noise + "'");
  }
  more.input(scenario, "the scenario")
      .input(s.plant.model_path, "the scenario's MJCF model (plant.model)")
      .output_file(out, "--out")
      .output_file(summary_json, "--summary-json")
      .check();
  return s;
}

int exit_code(PlanStatus st) {
  switch (st) {
    case PlanStatus::reached: return kExitOk;
    case PlanStatus::unreachable: return kExitUnreachable;
    case PlanStatus::cut_off: return kExitCutOff;
  }
  return kExitOk;
}

int report(const Scenario& s, const PlanResult& r, const CommonFlags& f) {
  std::cout << summary_text(s, r);
  if (!f.out.empty()) write_trace(f.out, r);
  if (!f.summary_json.empty()) write_file_atomic(f.summary_json, summary_json(s, r));
  return exit_code(r.status);
}

const std::vector<CommandInfo> kSimCommands = {
    {"episode", "closed loop: plan on Eq. 1, execute in MuJoCo, observe, replan"},
    {"render", "draw a recorded episode (no re-simulation), headless"},
    {"replay", "execute a planned trace open loop in MuJoCo beside Eq. 1"},
    {"sweep", "the paper's Table I and Figs. 4-8 on the closed loop (or --world quasi_static), with plots"},
    {"bench", "planner benchmark: reach rate, cost vs optimum, time"},
    {"calibrate", "fit each knuckle's stiffness map K0 (1 + alpha P) from readings at rest (a CSV, or --from-plant)"},
    {"design", "a design study: which finger serves the goals for the least energy, and stays cheap under error"},
};

const CommandInfo& sim_command(const char* name) {
  for (const CommandInfo& c : kSimCommands)
    if (std::string(c.name) == name) return c;
  throw std::logic_error(std::string("no command ") + name);
}

namespace {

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
  const char* help() const override {
    return "the exact reference: at sigma 0 the lattice optimum (Dijkstra, positive_work); with noise per action the "
           "lattice MDP's best angle-blind policy (policy iteration), run on the seed's draws; per episode the oracle";
  }
  void add_flags(CLI::App& app) override { f.add(&app, false); }
  int run() override {
    const Scenario s = f.load();
    Joints factors;
    const PlanResult r = plan_reference(s, &factors);
    const int code = report(s, r, f);
    if (r.method == "oracle")  // the reference for one stiffness error a run: the optimum knowing it
      std::printf("stiffness        the world's error for seed %llu: K x %s (known to the oracle only)\n",
                  static_cast<unsigned long long>(s.planner.seed), joined(factors, "%.4f").c_str());
    return code;
  }
};

}  // namespace

std::vector<std::unique_ptr<Command>> core_commands() {
  std::vector<std::unique_ptr<Command>> v;
  v.push_back(std::make_unique<PlanCommand>());
  v.push_back(std::make_unique<OptimalCommand>());
  return v;
}

}  // namespace knuckle::cli
