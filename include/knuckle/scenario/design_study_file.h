// A design study's file (docs/design.md), as `knuckle design` reads it: the base scenario, the
// design variables (scenario keys, or one knuckle's entry of a per-knuckle key), the goals with their
// weights, the search (a grid or a Latin hypercube) and the robustness settings; and the scenario
// each design and goal make. Evaluating the designs is experiments/design_study.h's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

constexpr size_t kMaxDesigns = 1000000;

struct DesignVariable {
  std::string key;               // a scenario key, "section.name"
  int knuckle = 0;               // 1 … N: that knuckle's entry of a per-knuckle key; 0: the whole key
  std::vector<std::string> base_entries;  // with a knuckle: the base's N entries of the key, as YAML
  std::vector<double> values;    // a list; or empty and a range:
  double lo = 0, hi = 0;
  int steps = 0;                 // the grid's points over the range (≥ 2)
  bool is_range() const { return values.empty(); }
  std::string name() const;      // "finger.neutral_deg[1]" or "finger.alpha_per_psi"
};

struct DesignGoal {
  std::string name;
  Joints angles_rad;
  double weight = 1;
  double tolerance_deg = -1;  // < 0: the base scenario's
};

struct DesignStudy {
  std::string source;            // the study file, for errors
  std::string base_path;         // the base scenario, as resolved (relative to the study file)
  std::string base_text;         // its YAML
  Scenario base;                 // as loaded
  std::vector<DesignVariable> variables;
  std::vector<DesignGoal> goals;
  std::string method = "grid";   // grid | lhs
  int samples = 100;             // lhs
  uint64_t seed = 1;             // lhs sampling and the robustness draws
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
// hypercube's samples as drawn from the seed).
std::vector<Design> study_designs(const DesignStudy& st);

// The scenario of `d` for goal g (the base with the design's settings and the goal).
Scenario design_scenario(const DesignStudy& st, const Design& d, size_t goal);


}  // namespace knuckle
