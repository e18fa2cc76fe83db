// A design study's file (docs/design.md), as `knuckle design` reads it: the base scenario, the
// design variables (scenario keys, or one knuckle's entry of a per-knuckle key), the goals with their
// weights, the search (a grid or a Latin hypercube) and the robustness settings; and the scenario
// each design and goal make. Evaluating the designs is experiments/design_study.h's.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

constexpr size_t kMaxDesigns = 1000000;

struct DesignVariable {
  std::string key;               // a scenario key, "section.name"; finger.knuckles: the knuckle count
  int knuckle = 0;               // 1 … N: that knuckle's entry of a per-knuckle key; 0: the whole key
  // With a knuckle: each base's N entries of the key, as YAML, by the base's knuckle count.
  std::map<int, std::vector<std::string>> base_entries;
  std::vector<double> values;    // a list; or empty and a range:
  double lo = 0, hi = 0;
  int steps = 0;                 // the grid's points over the range (≥ 2)
  bool is_range() const { return values.empty(); }
  std::string name() const;      // "finger.neutral_deg[1]" or "finger.alpha_per_psi"
};

struct DesignGoal {
  std::string name;
  Joints angles_rad;             // for the base's knuckle count
  std::map<int, Joints> angles_by_count;  // for every knuckle count the study has (the base's among them)
  double weight = 1;
  double tolerance_deg = -1;  // < 0: the base scenario's
};

struct DesignStudy {
  std::string source;            // the study file, for errors
  std::string base_path;         // the base scenario, as resolved (relative to the study file)
  std::string base_text;         // its YAML
  Scenario base;                 // as loaded
  // The knuckle count as a design variable (finger.knuckles): the finger of each other count is a
  // scenario of its own (`bases:`, by count), since every per-knuckle key follows the count.
  struct CountBase {
    std::string path, text;
    Scenario scenario;
  };
  std::map<int, CountBase> bases;  // every count of the study, the base's own among them
  int count_variable = -1;       // the index of the finger.knuckles variable, or -1
  std::vector<DesignVariable> variables;
  std::vector<DesignGoal> goals;
  std::string method = "grid";   // grid | lhs | nlopt
  int samples = 100;             // lhs
  uint64_t seed = 1;             // lhs sampling, the optimiser's draws and the robustness draws
  // nlopt: a global first pass (NLopt's ISRES, which takes the goals' reachability as inequality
  // constraints), then a local refinement from its best feasible design (COBYLA, constraints too),
  // each with its budget of evaluations; "none" skips a pass.
  std::string global = "isres";  // isres | none
  int global_evaluations = 200;
  int population = 0;            // ISRES's population (0: NLopt's own, 20 × (variables + 1))
  std::string local = "cobyla";  // cobyla | none
  int local_evaluations = 100;
  // The best k distinct feasible designs looked at closer (confirm:): each goal closed loop in
  // MuJoCo at σ = 0, and, with mdp_sigma > 0, the lattice MDP's expected cost under per-action
  // noise of that σ (seconds a goal: affordable for a few designs, not for every one).
  int confirm_designs = 0;
  bool confirm_mujoco = true;
  double confirm_mdp_sigma = 0;
  // Each goal is judged at its tolerance less this margin (deg), so that a design's optimum does not
  // rest on a joint at the tolerance's edge, where the plant's small differences from Eq. 1 decide
  // whether a step more is needed; the MuJoCo confirmation runs at the full tolerance.
  double margin_deg = 0;
  double sigma = 0.10;           // per-episode stiffness error, fraction of K
  int draws = 8;                 // oracle draws per design and goal (0: no robustness figures)
};

// Reads and checks a study: exits 2 (InputError / ScenarioError) naming the key for an unknown
// design variable, an empty or inverted range, a goal with the wrong number of angles, …
DesignStudy load_design_study(const std::string& path);

// One design: a value per variable (in the study's order).
struct Design {
  std::vector<double> values;
};
// The designs the study's method gives, in a fixed order (the grid's last variable fastest; the
// hypercube's samples as drawn from the seed). nlopt: none (the optimiser chooses them as it goes).
std::vector<Design> study_designs(const DesignStudy& st);

// The knuckle count of design `d`: the base's, unless the count is a variable.
int design_count(const DesignStudy& st, const Design& d);

// The scenario of `d` for goal g (the base with the design's settings and the goal), at the goal's
// tolerance less the study's margin, or with `full_tolerance` at the goal's own.
Scenario design_scenario(const DesignStudy& st, const Design& d, size_t goal, bool full_tolerance = false);


}  // namespace knuckle
